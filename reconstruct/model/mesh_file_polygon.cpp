// Polygons for both importers (mesh_file_internal.h): repeated corners, area, planarity and
// convexity, and triangulation (a fan, or ear clipping in the polygon's plane).
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "reconstruct/model/mesh_file_internal.h"

namespace relume::mesh_file {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A polygon is planar when no vertex is further than this from its plane, relative to its size.
constexpr double kPlanarRelative = 1e-9;

// Ear clipping in the polygon's plane (projected along `unit`); returns triangles as corner
// indices. A polygon with no ear (self-intersecting) falls back to a fan of what is left.
std::vector<std::array<int, 3>> earClip(const std::vector<glm::dvec3>& p, const glm::dvec3& unit,
                                        bool* fell_back) {
  // A 2D frame in the plane.
  const glm::dvec3 helper = std::abs(unit.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(helper, unit));
  const glm::dvec3 v = glm::cross(unit, u);
  std::vector<std::array<double, 2>> q;
  for (const glm::dvec3& x : p) q.push_back({glm::dot(x, u), glm::dot(x, v)});
  const auto cross2 = [&](int a, int b, int c) {
    return (q[b][0] - q[a][0]) * (q[c][1] - q[a][1]) - (q[b][1] - q[a][1]) * (q[c][0] - q[a][0]);
  };
  std::vector<int> left(p.size());
  for (size_t i = 0; i < p.size(); ++i) left[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> triangles;
  while (left.size() > 3) {
    bool clipped = false;
    const size_t n = left.size();
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int a = left[(i + n - 1) % n], b = left[i], c = left[(i + 1) % n];
      if (cross2(a, b, c) <= 0.0) continue;  // reflex or flat: not an ear
      bool empty = true;
      for (const int d : left) {
        if (d == a || d == b || d == c) continue;
        if (cross2(a, b, d) >= 0.0 && cross2(b, c, d) >= 0.0 && cross2(c, a, d) >= 0.0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      triangles.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) {
      *fell_back = true;
      for (size_t i = 1; i + 1 < left.size(); ++i)
        triangles.push_back({left[0], left[i], left[i + 1]});
      return triangles;
    }
  }
  triangles.push_back({left[0], left[1], left[2]});
  return triangles;
}

}  // namespace

glm::dvec3 newellNormal(const std::vector<glm::dvec3>& p) {
  glm::dvec3 n(0.0);
  for (size_t i = 0; i < p.size(); ++i) n += glm::cross(p[i], p[(i + 1) % p.size()]);
  return n;  // twice the area along the normal
}

double diameter(const std::vector<glm::dvec3>& p) {
  double d = 0.0;
  for (size_t i = 0; i < p.size(); ++i) d = std::max(d, glm::length(p[i] - p[0]));
  return d;
}

std::vector<int> distinctCorners(const std::vector<glm::dvec3>& p) {
  std::vector<int> kept;
  for (size_t i = 0; i < p.size(); ++i) {
    if (kept.empty() || p[static_cast<size_t>(kept.back())] != p[i]) {
      kept.push_back(static_cast<int>(i));
    }
  }
  while (kept.size() > 1 &&
         p[static_cast<size_t>(kept.back())] == p[static_cast<size_t>(kept[0])]) {
    kept.pop_back();
  }
  return kept;
}

bool hasArea(const std::vector<glm::dvec3>& p, glm::dvec3* unit) {
  if (p.size() < 3) return false;
  const double size = diameter(p);
  const glm::dvec3 normal = newellNormal(p);
  const double twice_area = glm::length(normal);
  if (!(twice_area > kDegenerateRelative * size * size) || !std::isfinite(twice_area)) {
    return false;
  }
  *unit = normal / twice_area;
  return true;
}

bool hasRepeatedPoint(const std::vector<glm::dvec3>& p) {
  std::vector<std::array<double, 3>> keys;
  keys.reserve(p.size());
  for (const glm::dvec3& c : p) keys.push_back({c.x, c.y, c.z});
  std::sort(keys.begin(), keys.end());
  return std::adjacent_find(keys.begin(), keys.end()) != keys.end();
}

// Every turn is to the same side of `unit` and the turns add up to one full turn (a star
// polygon's turns add up to more).
bool planarAndConvex(const std::vector<glm::dvec3>& p, const glm::dvec3& unit) {
  const double size = diameter(p);
  for (const glm::dvec3& q : p) {
    if (std::abs(glm::dot(q - p[0], unit)) > kPlanarRelative * size) return false;
  }
  double turning = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 a = p[(i + 1) % p.size()] - p[i];
    const glm::dvec3 b = p[(i + 2) % p.size()] - p[(i + 1) % p.size()];
    const double sine = glm::dot(glm::cross(a, b), unit);
    if (sine < -kDegenerateRelative * glm::length(a) * glm::length(b)) return false;
    turning += std::atan2(sine, glm::dot(a, b));
  }
  return std::abs(turning - 2.0 * kPi) < 1e-6;
}

std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<glm::dvec3>& p,
                                                   const glm::dvec3& unit, bool* fell_back) {
  std::vector<std::array<int, 3>> all;
  if (p.size() == 3) {
    all.push_back({0, 1, 2});
  } else if (!hasRepeatedPoint(p) && planarAndConvex(p, unit)) {
    for (int i = 1; i + 1 < static_cast<int>(p.size()); ++i) all.push_back({0, i, i + 1});
  } else {
    all = earClip(p, unit, fell_back);
  }
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : all) {
    const std::vector<glm::dvec3> tri = {p[static_cast<size_t>(t[0])], p[static_cast<size_t>(t[1])],
                                         p[static_cast<size_t>(t[2])]};
    const double s = diameter(tri);
    if (glm::length(newellNormal(tri)) > kDegenerateRelative * s * s) kept.push_back(t);
  }
  return kept;
}

}  // namespace relume::mesh_file
