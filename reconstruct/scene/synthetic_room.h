#pragma once
// Synthetic rooms with known geometry, for tests and benchmarks only (no user-facing code uses
// them; COLMAP keeps its synthetic dataset generator in the library the same way): a room of
// walls, a ceiling, boxes (one snapped to a wall, one stacked on another) and rectangles (a door,
// a picture), seen from a probe with a known rotation. Every edge and corner is projected to a
// probe-frame direction and perturbed by Gaussian angular noise, stated in pixels of a
// 1000-pixel-wide 60-degree view (1 px = 0.06 deg standard deviation per tangent axis).
//
// Truth is held in the solution's world frame (origin on the floor below the probe centre).
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/model/room_model.h"
#include "reconstruct/scene/project.h"

namespace relume::synthetic {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline constexpr double kPixelDeg = 60.0 / 1000.0;

inline glm::dmat3 rotationX(double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return glm::dmat3(1, 0, 0, 0, c, s, 0, -s, c);  // columns
}
inline glm::dmat3 rotationY(double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return glm::dmat3(c, 0, -s, 0, 1, 0, s, 0, c);
}
inline glm::dmat3 rotationZ(double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return glm::dmat3(c, s, 0, -s, c, 0, 0, 0, 1);
}

// Angle of the rotation a^T b, degrees (from the skew part too: acos loses digits near 0).
double rotationErrorDeg(const glm::dmat3& a, const glm::dmat3& b);

// Probe-frame directions from a probe centre to world points, with Gaussian angular noise on two
// tangent axes (noise_px in pixels of the 1000-pixel 60-degree view). One seeded stream: the same
// calls in the same order give the same directions.
class NoisyProbe {
 public:
  NoisyProbe(const glm::dmat3& world_from_probe, const glm::dvec3& centre, double noise_px,
             unsigned seed);
  // The exact direction to a world point, in the probe frame.
  glm::dvec3 exact(const glm::dvec3& point_in_world) const;
  // The direction with noise (two draws from the stream unless noise_px is 0).
  glm::dvec3 direction(const glm::dvec3& point_in_world) { return perturb(exact(point_in_world)); }
  // A unit direction with noise added.
  glm::dvec3 perturb(const glm::dvec3& d);

 private:
  glm::dmat3 world_from_probe_;
  glm::dvec3 centre_;
  double noise_rad_;
  std::mt19937 rng_;
};

// The floor (floor_id) and the ceiling (floor_id + 1, material 1) of a room model, pushed to
// project->primitives.
void addFloorAndCeiling(Project* project, int floor_id);
// A wall primitive (material 2) without picks.
Primitive wallPrimitive(int id, Axis axis);

// The room: 4.2 x 3.6 x 2.6 m, the probe 1.3 m up at (0.3, -0.4) from the room's centre.
struct RoomTruth {
  double probe_height = 1.3;
  double x_lo = -2.4, x_hi = 1.8, y_lo = -1.4, y_hi = 2.2, height = 2.6;
  glm::dmat3 world_from_probe = rotationZ(20.0) * rotationX(6.0) * rotationY(-4.0);
  struct Box {
    int id;
    glm::dvec3 min, max;
    int support_id;    // -1: the floor
    int snap_wall_id;  // -1: none
  };
  std::vector<Box> boxes{
      {10, {-1.5, 0.2, 0.0}, {0.1, 2.2, 0.55}, -1, 5},     // a bed against the wall y = y_hi
      {11, {0.6, -1.2, 0.0}, {1.5, -0.5, 0.75}, -1, -1},   // a table
      {12, {0.8, -1.0, 0.75}, {1.2, -0.7, 1.05}, 11, -1},  // a crate on the table
  };
  struct Rect {
    int id;
    int wall_id;            // on this wall
    double u0, u1, v0, v1;  // in the wall's (u, v) (room_model.h)
  };
  std::vector<Rect> rects{
      {20, 2, -0.8, 0.1, 0.0, 2.0},  // a door on the wall x = x_lo (u = y, v = z)
      {21, 4, -1.0, 0.0, 1.2, 1.9},  // a picture on the wall y = y_lo (u = x, v = z)
  };
  // The same room with the probe moved by (-dx, -dy) (everything else moves by (dx, dy)).
  RoomTruth shifted(double dx, double dy) const {
    RoomTruth out = *this;
    out.x_lo += dx;
    out.x_hi += dx;
    out.y_lo += dy;
    out.y_hi += dy;
    for (Box& b : out.boxes) {
      b.min += glm::dvec3(dx, dy, 0.0);
      b.max += glm::dvec3(dx, dy, 0.0);
    }
    for (Rect& r : out.rects) {
      const double du = r.wall_id <= 3 ? dy : dx;  // u is y on an X wall, x on a Y wall
      r.u0 += du;
      r.u1 += du;
    }
    return out;
  }
  // A room of this shape seen from a seeded pose: yaw within +-40 degrees, pitch and roll within
  // +-10, the probe moved by up to 0.4 m along x and 0.15 m along y.
  static RoomTruth randomPose(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double yaw = 40.0 * unit(rng), pitch = 10.0 * unit(rng), roll = 10.0 * unit(rng);
    const double dx = 0.4 * unit(rng), dy = 0.15 * unit(rng);
    RoomTruth out = RoomTruth{}.shifted(dx, dy);
    out.world_from_probe = rotationZ(yaw) * rotationX(pitch) * rotationY(roll);
    return out;
  }
  // Wall ids: 2 (x = x_lo), 3 (x = x_hi), 4 (y = y_lo), 5 (y = y_hi); ceiling 1.
  double wallOffset(int id) const {
    switch (id) {
      case 2:
        return x_lo;
      case 3:
        return x_hi;
      case 4:
        return y_lo;
      default:
        return y_hi;
    }
  }
};

struct SyntheticOptions {
  double noise_px = 0.0;
  int lines_per_axis = 4;
  unsigned seed = 1;
  bool z_lines = true;  // false: only X and Y lines (two axes)
  enum class Scale { kProbeHeight, kFloorToCeiling, kTwoPoints, kNone } scale = Scale::kProbeHeight;
};

// Picks and lines of a RoomTruth, each a NoisyProbe direction in a fixed order (so a seed gives
// the same project every time).
class SyntheticRoom {
 public:
  SyntheticRoom(const RoomTruth& truth, const SyntheticOptions& options);

  // The direction from the probe centre to a world point, in the probe frame, with noise.
  glm::dvec3 direction(const glm::dvec3& point) { return probe_.direction(point); }
  // Lines of one axis: room edges and other edges parallel to it on the walls.
  void addLines(Project* project, Axis axis);
  PrimitivePick pick(const glm::dvec3& point, PickRole role, int corner = 0) {
    return {direction(point), role, corner};
  }
  Project project();

 private:
  RoomTruth truth_;
  SyntheticOptions options_;
  NoisyProbe probe_;
};

Project syntheticProject(const SyntheticOptions& options, const RoomTruth& truth = {});

}  // namespace relume::synthetic
