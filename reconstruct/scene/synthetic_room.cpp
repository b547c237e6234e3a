#include "reconstruct/scene/synthetic_room.h"

#include <glm/geometric.hpp>

namespace relume::synthetic {

double rotationErrorDeg(const glm::dmat3& a, const glm::dmat3& b) {
  const glm::dmat3 d = glm::transpose(a) * b;
  const double cosine = (d[0][0] + d[1][1] + d[2][2] - 1.0) / 2.0;
  const glm::dvec3 skew(d[1][2] - d[2][1], d[2][0] - d[0][2], d[0][1] - d[1][0]);
  return std::atan2(glm::length(skew) / 2.0, cosine) / kDeg;
}

NoisyProbe::NoisyProbe(const glm::dmat3& world_from_probe, const glm::dvec3& centre,
                       double noise_px, unsigned seed)
    : world_from_probe_(world_from_probe),
      centre_(centre),
      noise_rad_(noise_px * kPixelDeg * kDeg),
      rng_(seed) {}

glm::dvec3 NoisyProbe::exact(const glm::dvec3& point_in_world) const {
  return glm::normalize(glm::transpose(world_from_probe_) * (point_in_world - centre_));
}

glm::dvec3 NoisyProbe::perturb(const glm::dvec3& d) {
  if (noise_rad_ == 0.0) return d;
  const glm::dvec3 helper = std::abs(d.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 t1 = glm::normalize(glm::cross(d, helper));
  const glm::dvec3 t2 = glm::cross(d, t1);
  std::normal_distribution<double> gauss(0.0, noise_rad_);
  // One draw per statement: the order in which operands are evaluated differs between compilers
  // (gcc and clang drew these two the other way round), and a seed must give the same room.
  const double along_t1 = gauss(rng_);
  const double along_t2 = gauss(rng_);
  return glm::normalize(d + along_t1 * t1 + along_t2 * t2);
}

void addFloorAndCeiling(Project* project, int floor_id) {
  Primitive floor;
  floor.id = floor_id;
  floor.kind = PrimitiveKind::kFloor;
  project->primitives.push_back(floor);
  Primitive ceiling;
  ceiling.id = floor_id + 1;
  ceiling.kind = PrimitiveKind::kCeiling;
  ceiling.material = 1;
  project->primitives.push_back(ceiling);
}

Primitive wallPrimitive(int id, Axis axis) {
  Primitive wall;
  wall.id = id;
  wall.kind = PrimitiveKind::kWall;
  wall.material = 2;
  wall.wall_axis = axis;
  return wall;
}

SyntheticRoom::SyntheticRoom(const RoomTruth& truth, const SyntheticOptions& options)
    : truth_(truth),
      options_(options),
      probe_(truth.world_from_probe, glm::dvec3(0.0, 0.0, truth.probe_height), options.noise_px,
             options.seed) {}

void SyntheticRoom::addLines(Project* project, Axis axis) {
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
    ModelLine line;
    line.id = static_cast<int>(project->lines.size());
    line.axis = axis;
    line.a = direction(p);
    line.b = direction(q);
    project->lines.push_back(line);
  }
}

Project SyntheticRoom::project() {
  const RoomTruth& t = truth_;
  Project project;
  addLines(&project, Axis::kX);
  addLines(&project, Axis::kY);
  if (options_.z_lines) addLines(&project, Axis::kZ);

  addFloorAndCeiling(&project, 0);
  for (int id = 2; id <= 5; ++id) {
    Primitive wall = wallPrimitive(id, id <= 3 ? Axis::kX : Axis::kY);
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
      return glm::dvec3(k == 0 || k == 2 ? b.min.x : b.max.x, k == 0 || k == 3 ? b.min.y : b.max.y,
                        z);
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

Project syntheticProject(const SyntheticOptions& options, const RoomTruth& truth) {
  SyntheticRoom room(truth, options);
  return room.project();
}

}  // namespace relume::synthetic
