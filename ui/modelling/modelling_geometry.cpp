#include "ui/modelling/modelling_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace relume {

namespace {

// The xy extent of the walls (and nothing else), for the floor and ceiling outlines.
bool wallExtent(const RoomSolution& solution, glm::dvec2* lo, glm::dvec2* hi) {
  bool any = false;
  for (const SolvedPrimitive& p : solution.primitives) {
    if (p.kind != PrimitiveKind::kWall) continue;
    const glm::dvec2 a(p.min), b(p.max);
    *lo = any ? glm::min(*lo, glm::min(a, b)) : glm::min(a, b);
    *hi = any ? glm::max(*hi, glm::max(a, b)) : glm::max(a, b);
    any = true;
  }
  return any && (hi->x - lo->x) > 1e-6 && (hi->y - lo->y) > 1e-6;
}

void addQuad(const std::vector<glm::dvec3>& c, std::vector<Edge3>& out) {
  // Corner labelling 0 (a), 3 (u_b, v_a), 1 (b), 2 (u_a, v_b) goes round the rectangle.
  out.push_back({c[0], c[3]});
  out.push_back({c[3], c[1]});
  out.push_back({c[1], c[2]});
  out.push_back({c[2], c[0]});
}

int flatAxisOfBounds(const SolvedPrimitive& p) {
  const glm::dvec3 size = glm::abs(p.max - p.min);
  int flat = 0;
  for (int i = 1; i < 3; ++i) {
    if (size[i] < size[flat]) flat = i;
  }
  return flat;
}

}  // namespace

std::vector<glm::dvec3> rectangleCorners(const glm::dvec3& a, const glm::dvec3& b, int flat_axis) {
  const int u = flat_axis == 0 ? 1 : 0;
  const int v = flat_axis == 2 ? 1 : 2;
  glm::dvec3 c2 = a, c3 = a;
  c2[v] = b[v];  // (u_a, v_b)
  c3[u] = b[u];  // (u_b, v_a)
  glm::dvec3 b_flat = b;
  b_flat[flat_axis] = a[flat_axis];
  c2[flat_axis] = c3[flat_axis] = a[flat_axis];
  return {a, b_flat, c2, c3};
}

std::vector<Edge3> primitiveEdges(const RoomSolution& solution, const SolvedPrimitive& p) {
  std::vector<Edge3> edges;
  switch (p.kind) {
    case PrimitiveKind::kBox:
      for (int i = 0; i < 8; ++i) {
        for (int bit = 0; bit < 3; ++bit) {
          const int j = i | (1 << bit);
          if (j != i) edges.push_back({boundsCorner(p, i), boundsCorner(p, j)});
        }
      }
      break;
    case PrimitiveKind::kRectangle:
    case PrimitiveKind::kWall:
      addQuad(rectangleCorners(p.min, p.max, flatAxisOfBounds(p)), edges);
      break;
    case PrimitiveKind::kFloor:
    case PrimitiveKind::kCeiling: {
      glm::dvec2 lo, hi;
      if (!wallExtent(solution, &lo, &hi)) break;
      const double z = p.kind == PrimitiveKind::kFloor ? 0.0 : p.offset.metres;
      addQuad(rectangleCorners({lo, z}, {hi, z}, 2), edges);
      break;
    }
  }
  return edges;
}

int supportFlatAxis(const RoomSolution& solution, const SupportRef& support) {
  if (support.kind != SupportRef::Kind::kWall) return 2;
  const SolvedPrimitive* wall = solvedPrimitive(solution, support.primitive_id);
  return wall && wall->wall_axis == Axis::kY ? 1 : 0;
}

const SolvedPrimitive* solvedPrimitive(const RoomSolution& solution, int id) {
  for (const SolvedPrimitive& p : solution.primitives) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

std::optional<SurfaceHit> firstSurfaceHit(const RoomSolution& solution,
                                          const glm::dvec3& dir_in_probe, bool rectangles) {
  const glm::dvec3 origin = probeCentre(solution);
  const glm::dvec3 dir = glm::normalize(solution.world_from_probe * dir_in_probe);
  std::optional<SurfaceHit> best;
  auto offer = [&](double t, int id, PrimitiveKind kind, std::optional<SupportRef> support) {
    if (!(t > 1e-6) || !std::isfinite(t)) return;
    if (best && best->distance <= t) return;
    best = SurfaceHit{t, origin + t * dir, id, kind, support};
  };
  // Planes of constant coordinate `axis` = value; the hit point must lie within [lo, hi] on the
  // other axes (with a small margin so a click on an edge still counts).
  constexpr double kMargin = 0.02;
  auto planeT = [&](int axis, double value) {
    return std::abs(dir[axis]) < 1e-9 ? -1.0 : (value - origin[axis]) / dir[axis];
  };
  auto within = [&](const glm::dvec3& point, const glm::dvec3& lo, const glm::dvec3& hi, int flat) {
    for (int i = 0; i < 3; ++i) {
      if (i == flat) continue;
      const double a = std::min(lo[i], hi[i]), b = std::max(lo[i], hi[i]);
      if (b - a < 1e-9) continue;  // no extent known: unbounded
      if (point[i] < a - kMargin || point[i] > b + kMargin) return false;
    }
    return true;
  };
  int floor_id = -1;
  for (const SolvedPrimitive& p : solution.primitives) {
    if (p.kind == PrimitiveKind::kFloor) floor_id = p.id;
  }
  offer(planeT(2, 0.0), floor_id, PrimitiveKind::kFloor, SupportRef{SupportRef::Kind::kFloor, -1});
  for (const SolvedPrimitive& p : solution.primitives) {
    switch (p.kind) {
      case PrimitiveKind::kFloor:
        break;
      case PrimitiveKind::kCeiling:
        offer(planeT(2, p.offset.metres), p.id, p.kind, SupportRef{SupportRef::Kind::kCeiling, -1});
        break;
      case PrimitiveKind::kWall: {
        const int axis = p.wall_axis == Axis::kY ? 1 : 0;
        const double t = planeT(axis, p.offset.metres);
        if (t > 0.0 && within(origin + t * dir, p.min, p.max, axis)) {
          offer(t, p.id, p.kind, SupportRef{SupportRef::Kind::kWall, p.id});
        }
        break;
      }
      case PrimitiveKind::kRectangle: {
        if (!rectangles) break;
        const int axis = flatAxisOfBounds(p);
        const double t = planeT(axis, p.min[axis]);
        // Wins a tie with the plane it lies on.
        if (t > 0.0 && within(origin + t * dir, p.min, p.max, axis)) {
          offer(t * (1.0 - 1e-9), p.id, p.kind, std::nullopt);
        }
        break;
      }
      case PrimitiveKind::kBox: {
        // Slab test; the face entered decides whether the hit is the top (a support).
        double t_in = -std::numeric_limits<double>::infinity();
        double t_out = std::numeric_limits<double>::infinity();
        int entered = -1;
        bool miss = false;
        for (int i = 0; i < 3 && !miss; ++i) {
          const double lo = std::min(p.min[i], p.max[i]), hi = std::max(p.min[i], p.max[i]);
          if (std::abs(dir[i]) < 1e-12) {
            miss = origin[i] < lo || origin[i] > hi;
            continue;
          }
          double t0 = (lo - origin[i]) / dir[i], t1 = (hi - origin[i]) / dir[i];
          if (t0 > t1) std::swap(t0, t1);
          if (t0 > t_in) t_in = t0, entered = i;
          t_out = std::min(t_out, t1);
        }
        if (miss || t_in > t_out || t_out <= 0.0) break;
        const bool top = entered == 2 && dir.z < 0.0;
        offer(t_in > 0.0 ? t_in * (1.0 - 1e-9) : t_out, p.id, p.kind,
              top ? std::optional<SupportRef>(SupportRef{SupportRef::Kind::kBoxTop, p.id})
                  : std::nullopt);
        break;
      }
    }
  }
  return best;
}

}  // namespace relume
