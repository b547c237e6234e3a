#include "ui/overlay_projection.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace relume {

namespace {

// Liang-Barsky: clips the segment p + t (q - p), t in [0, 1], to the box; false when outside.
bool clipToBox(glm::dvec2& p, glm::dvec2& q, const glm::dvec2& lo, const glm::dvec2& hi) {
  double t0 = 0.0, t1 = 1.0;
  const glm::dvec2 d = q - p;
  const double pk[4] = {-d.x, d.x, -d.y, d.y};
  const double qk[4] = {p.x - lo.x, hi.x - p.x, p.y - lo.y, hi.y - p.y};
  for (int i = 0; i < 4; ++i) {
    if (pk[i] == 0.0) {
      if (qk[i] < 0.0) return false;
      continue;
    }
    const double r = qk[i] / pk[i];
    if (pk[i] < 0.0) {
      t0 = std::max(t0, r);
    } else {
      t1 = std::min(t1, r);
    }
    if (t0 > t1) return false;
  }
  const glm::dvec2 start = p + t0 * d, end = p + t1 * d;
  p = start;
  q = end;
  return true;
}

}  // namespace

std::optional<ScreenSegment> projectEdge(const ViewCamera& camera, int width, int height,
                                         const glm::dvec3& a_in_probe, const glm::dvec3& b_in_probe,
                                         double near, float guard) {
  if (width <= 0 || height <= 0) return std::nullopt;
  const glm::dmat3 view_from_probe = glm::transpose(glm::dmat3(camera.probeFromView()));
  glm::dvec3 a = view_from_probe * a_in_probe;
  glm::dvec3 b = view_from_probe * b_in_probe;
  // View frame looks along -Z: depth is -z. Cut the edge at depth `near`.
  const double da = -a.z, db = -b.z;
  if (da < near && db < near) return std::nullopt;
  if (da < near) {
    a = a + (b - a) * ((near - da) / (db - da));
  } else if (db < near) {
    b = b + (a - b) * ((near - db) / (da - db));
  }
  const double f = camera.focalPixels(height);
  auto toPixel = [&](const glm::dvec3& v) {
    const double depth = std::max(-v.z, near);
    return glm::dvec2(0.5 * width + f * v.x / depth, 0.5 * height - f * v.y / depth);
  };
  glm::dvec2 p = toPixel(a), q = toPixel(b);
  const glm::dvec2 lo(-guard * width, -guard * height);
  const glm::dvec2 hi((1.0 + guard) * width, (1.0 + guard) * height);
  if (!std::isfinite(p.x + p.y + q.x + q.y) || !clipToBox(p, q, lo, hi)) return std::nullopt;
  return ScreenSegment{glm::vec2(p), glm::vec2(q)};
}

glm::dvec3 probeFromWorldPoint(const glm::dmat3& world_from_probe,
                               const glm::dvec3& probe_centre_in_world,
                               const glm::dvec3& point_in_world) {
  return glm::transpose(world_from_probe) * (point_in_world - probe_centre_in_world);
}

float distanceToSegment(glm::vec2 p, const ScreenSegment& s) {
  const glm::vec2 d = s.b - s.a;
  const float len2 = glm::dot(d, d);
  const float t = len2 > 0.0f ? std::clamp(glm::dot(p - s.a, d) / len2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (s.a + t * d));
}

glm::dvec3 vanishingEnd(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& vanishing) {
  // Heading from a to b: the end whose dot grows along the segment.
  return glm::dot(b - a, vanishing) >= 0.0 ? vanishing : -vanishing;
}

}  // namespace relume
