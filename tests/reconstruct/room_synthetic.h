#pragma once
// Synthetic rooms with known geometry for the room solve's tests (COLMAP-style ground truth): a
// room of walls, a ceiling, boxes (one snapped to a wall, one stacked on another) and rectangles
// (a door, a picture), seen from a probe with a known rotation. Every edge and corner is projected
// to a probe-frame direction and perturbed by Gaussian angular noise, stated in pixels of a
// 1000-pixel-wide 60-degree view (1 px = 0.06 deg standard deviation per tangent axis).
//
// Truth is held in the solution's world frame (origin on the floor below the probe centre).
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/project.h"
#include "reconstruct/room_model.h"

namespace relume::test {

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
inline double rotationErrorDeg(const glm::dmat3& a, const glm::dmat3& b) {
  const glm::dmat3 d = glm::transpose(a) * b;
  const double cosine = (d[0][0] + d[1][1] + d[2][2] - 1.0) / 2.0;
  const glm::dvec3 skew(d[1][2] - d[2][1], d[2][0] - d[0][2], d[0][1] - d[1][0]);
  return std::atan2(glm::length(skew) / 2.0, cosine) / kDeg;
}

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

class SyntheticRoom {
 public:
  SyntheticRoom(const RoomTruth& truth, const SyntheticOptions& options)
      : truth_(truth),
        options_(options),
        noise_rad_(options.noise_px * kPixelDeg * kDeg),
        rng_(options.seed) {}

  // The direction from the probe centre to a world point, in the probe frame, with noise.
  glm::dvec3 direction(const glm::dvec3& point) {
    const glm::dvec3 rel = point - glm::dvec3(0.0, 0.0, truth_.probe_height);
    const glm::dvec3 d = glm::normalize(glm::transpose(truth_.world_from_probe) * rel);
    if (noise_rad_ == 0.0) return d;
    const glm::dvec3 helper = std::abs(d.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
    const glm::dvec3 t1 = glm::normalize(glm::cross(d, helper));
    const glm::dvec3 t2 = glm::cross(d, t1);
    std::normal_distribution<double> gauss(0.0, noise_rad_);
    return glm::normalize(d + gauss(rng_) * t1 + gauss(rng_) * t2);
  }

  // Lines of one axis: room edges and other edges parallel to it on the walls.
  void addLines(Project* project, Axis axis) {
    const RoomTruth& t = truth_;
    const double h = t.height;
    std::vector<glm::dvec3> starts, ends;
    const int n = options_.lines_per_axis;
    for (int i = 0; i < n; ++i) {
      // Positions across the two other axes: the room's edges first, then lines on the walls.
      static constexpr double kFractions[] = {0.0, 1.0,  1.0,  0.0, 0.35, 0.8,
                                              0.6, 0.15, 0.45, 0.7, 0.25, 0.9};
      const double f = kFractions[i % 12];
      const bool side = (i % 2) == 1;
      const bool across = (i / 2) % 2 == 1;
      glm::dvec3 p, q;
      switch (axis) {
        case Axis::kX: {
          const double y = side ? t.y_hi : t.y_lo;
          const double z = i < 4 ? (across ? h : 0.0) : f * h;
          p = {t.x_lo + 0.15 * (t.x_hi - t.x_lo), y, z};
          q = {t.x_lo + 0.85 * (t.x_hi - t.x_lo), y, z};
          break;
        }
        case Axis::kY: {
          const double x = side ? t.x_hi : t.x_lo;
          const double z = i < 4 ? (across ? h : 0.0) : f * h;
          p = {x, t.y_lo + 0.15 * (t.y_hi - t.y_lo), z};
          q = {x, t.y_lo + 0.85 * (t.y_hi - t.y_lo), z};
          break;
        }
        case Axis::kZ: {
          double x = side ? t.x_hi : t.x_lo, y = across ? t.y_hi : t.y_lo;
          if (i >= 4) {  // on the walls between the corners
            if (i % 4 < 2) {
              y = t.y_lo + f * (t.y_hi - t.y_lo);
            } else {
              x = t.x_lo + f * (t.x_hi - t.x_lo);
            }
          }
          p = {x, y, 0.05 * h};
          q = {x, y, 0.95 * h};
          break;
        }
      }
      ProjectLine line;
      line.id = static_cast<int>(project->lines.size());
      line.axis = axis;
      line.a = direction(p);
      line.b = direction(q);
      project->lines.push_back(line);
    }
  }

  PrimitivePick pick(const glm::dvec3& point, PickRole role, int corner = 0) {
    return {direction(point), role, corner};
  }

  Project project() {
    const RoomTruth& t = truth_;
    Project project;
    addLines(&project, Axis::kX);
    addLines(&project, Axis::kY);
    if (options_.z_lines) addLines(&project, Axis::kZ);

    Primitive floor;
    floor.id = 0;
    floor.kind = PrimitiveKind::kFloor;
    project.primitives.push_back(floor);
    Primitive ceiling;
    ceiling.id = 1;
    ceiling.kind = PrimitiveKind::kCeiling;
    ceiling.material = 1;
    project.primitives.push_back(ceiling);
    for (int id = 2; id <= 5; ++id) {
      Primitive wall;
      wall.id = id;
      wall.kind = PrimitiveKind::kWall;
      wall.material = 2;
      wall.wall_axis = id <= 3 ? Axis::kX : Axis::kY;
      const double d = t.wallOffset(id);
      const auto at = [&](double f, double z) {
        return id <= 3 ? glm::dvec3(d, t.y_lo + f * (t.y_hi - t.y_lo), z)
                       : glm::dvec3(t.x_lo + f * (t.x_hi - t.x_lo), d, z);
      };
      wall.picks.push_back(pick(at(0.3, 0.0), PickRole::kFloorEdge));
      wall.picks.push_back(pick(at(0.7, 0.0), PickRole::kFloorEdge));
      wall.picks.push_back(pick(at(0.5, t.height), PickRole::kCeilingEdge));
      project.primitives.push_back(wall);
    }
    for (const RoomTruth::Box& b : t.boxes) {
      Primitive box;
      box.id = b.id;
      box.kind = PrimitiveKind::kBox;
      box.material = 4;
      if (b.support_id >= 0) box.support = {SupportRef::Kind::kBoxTop, b.support_id};
      if (b.snap_wall_id >= 0) box.snaps.push_back({b.snap_wall_id});
      // corner 0 = (min.x, min.y), 1 = (max.x, max.y), 2 = (min.x, max.y), 3 = (max.x, min.y).
      const auto corner = [&](int k, double z) {
        return glm::dvec3(k == 0 || k == 2 ? b.min.x : b.max.x,
                          k == 0 || k == 3 ? b.min.y : b.max.y, z);
      };
      box.picks.push_back(pick(corner(0, b.min.z), PickRole::kCorner, 0));
      box.picks.push_back(pick(corner(1, b.min.z), PickRole::kCorner, 1));
      box.picks.push_back(pick(corner(3, b.min.z), PickRole::kCorner, 3));
      box.picks.push_back(pick(corner(0, b.max.z), PickRole::kTop, 0));
      box.picks.push_back(pick(corner(2, b.max.z), PickRole::kTop, 2));
      project.primitives.push_back(box);
    }
    for (const RoomTruth::Rect& r : t.rects) {
      Primitive rect;
      rect.id = r.id;
      rect.kind = PrimitiveKind::kRectangle;
      rect.material = 3;
      rect.support = {SupportRef::Kind::kWall, r.wall_id};
      const double d = t.wallOffset(r.wall_id);
      const bool x_wall = r.wall_id <= 3;
      const auto corner = [&](int k) {
        const double u = k == 0 || k == 2 ? r.u0 : r.u1, v = k == 0 || k == 3 ? r.v0 : r.v1;
        return x_wall ? glm::dvec3(d, u, v) : glm::dvec3(u, d, v);
      };
      for (int k = 0; k < 4; ++k) rect.picks.push_back(pick(corner(k), PickRole::kCorner, k));
      project.primitives.push_back(rect);
    }
    switch (options_.scale) {
      case SyntheticOptions::Scale::kProbeHeight:
        project.scale = KnownDistance{ScaleKind::kProbeHeight, t.probe_height};
        break;
      case SyntheticOptions::Scale::kFloorToCeiling:
        project.scale = KnownDistance{ScaleKind::kFloorToCeiling, t.height};
        break;
      case SyntheticOptions::Scale::kTwoPoints: {
        const glm::dvec3 a(1.0, 0.5, 0.0), b(-1.2, -0.6, 0.0);
        KnownDistance k{ScaleKind::kTwoPoints, glm::length(a - b)};
        k.pick_a = direction(a);
        k.pick_b = direction(b);
        project.scale = k;
        break;
      }
      case SyntheticOptions::Scale::kNone:
        break;
    }
    return project;
  }

 private:
  RoomTruth truth_;
  SyntheticOptions options_;
  double noise_rad_;
  std::mt19937 rng_;
};

inline Project syntheticProject(const SyntheticOptions& options, const RoomTruth& truth = {}) {
  SyntheticRoom room(truth, options);
  return room.project();
}

}  // namespace relume::test
