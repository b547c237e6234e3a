// The overlay's projection of 3D edges: clipped at the near plane so an edge passing behind the
// viewer is cut, not wrapped round; straight edges stay straight; edges across the lat-long seam
// project like any other.
#include "ui/overlay_projection.h"

#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

namespace relume {
namespace {

constexpr int kW = 1000, kH = 600;

// The camera looks along probe +Y (yaw 0, pitch 0); a point (x, y, z) with y > 0 is in front.
glm::vec2 expectedPixel(const ViewCamera& camera, glm::dvec3 p) {
  glm::vec2 pixel;
  EXPECT_TRUE(camera.project(glm::vec3(glm::normalize(p)), kW, kH, &pixel));
  return pixel;
}

TEST(OverlayProjection, EdgeInFrontMatchesProjectedEnds) {
  const ViewCamera camera;
  const glm::dvec3 a(-0.5, 2.0, -0.3), b(0.7, 3.0, 0.4);
  const std::optional<ScreenSegment> s = projectEdge(camera, kW, kH, a, b);
  ASSERT_TRUE(s.has_value());
  const glm::vec2 pa = expectedPixel(camera, a), pb = expectedPixel(camera, b);
  EXPECT_NEAR(s->a.x, pa.x, 1e-3);
  EXPECT_NEAR(s->a.y, pa.y, 1e-3);
  EXPECT_NEAR(s->b.x, pb.x, 1e-3);
  EXPECT_NEAR(s->b.y, pb.y, 1e-3);
  // Straight: the projection of the 3D midpoint lies on the screen segment.
  const glm::vec2 mid = expectedPixel(camera, 0.5 * (a + b));
  EXPECT_LT(distanceToSegment(mid, *s), 1e-3f);
}

TEST(OverlayProjection, EdgeEntirelyBehindIsDropped) {
  const ViewCamera camera;
  EXPECT_FALSE(projectEdge(camera, kW, kH, {-1.0, -2.0, 0.0}, {1.0, -0.5, 0.3}).has_value());
}

TEST(OverlayProjection, EdgeCrossingBehindIsCutAtTheNearPlane) {
  // From 2 m in front to 2 m behind, 1 m to the right and below: the visible part runs from the
  // front end outwards, off towards the lower right, and never wraps to the left side.
  const ViewCamera camera;
  const glm::dvec3 front(1.0, 2.0, -1.0), back(1.0, -2.0, -1.0);
  const std::optional<ScreenSegment> s = projectEdge(camera, kW, kH, front, back, 0.01, 2.0f);
  ASSERT_TRUE(s.has_value());
  const glm::vec2 pf = expectedPixel(camera, front);
  EXPECT_NEAR(s->a.x, pf.x, 1e-3);
  EXPECT_NEAR(s->a.y, pf.y, 1e-3);
  // Every point of the screen segment stays right of and below the centre, as every visible
  // point of the edge does (x > 0, z < 0 in front of the camera).
  for (float t = 0.0f; t <= 1.0f; t += 0.125f) {
    const glm::vec2 p = s->a + t * (s->b - s->a);
    EXPECT_GT(p.x, 0.5f * kW) << t;
    EXPECT_GT(p.y, 0.5f * kH) << t;
  }
  // Clipped to the guard band: finite and within two view sizes of the window.
  EXPECT_LE(s->b.x, 3.0f * kW + 1.0f);
  EXPECT_LE(s->b.y, 3.0f * kH + 1.0f);
  // The same edge given the other way round gives the same segment.
  const std::optional<ScreenSegment> r = projectEdge(camera, kW, kH, back, front, 0.01, 2.0f);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->b.x, s->a.x, 1e-3);
  EXPECT_NEAR(r->a.x, s->b.x, 1e-2);
}

TEST(OverlayProjection, EdgeAtTheSeamProjectsStraight) {
  // The lat-long seam looks along -Y; turn the camera round to face it. An edge whose ends lie
  // either side of the seam (longitudes near +-180 degrees) is one short straight segment.
  ViewCamera camera;
  camera.yaw_deg = 180.0f;
  const glm::dvec3 a(-0.3, -2.0, 0.1), b(0.3, -2.0, -0.2);
  const std::optional<ScreenSegment> s = projectEdge(camera, kW, kH, a, b);
  ASSERT_TRUE(s.has_value());
  const glm::vec2 pa = expectedPixel(camera, a), pb = expectedPixel(camera, b);
  EXPECT_NEAR(glm::length(s->a - pa), 0.0f, 1e-2f);
  EXPECT_NEAR(glm::length(s->b - pb), 0.0f, 1e-2f);
  EXPECT_LT(glm::length(s->b - s->a), 0.5f * kW);
  EXPECT_LT(distanceToSegment(expectedPixel(camera, 0.5 * (a + b)), *s), 1e-2f);
}

TEST(OverlayProjection, EdgeOutsideTheGuardBandIsDropped) {
  const ViewCamera camera;
  // Far to the right of the view, nearly 90 degrees off axis, but in front.
  EXPECT_FALSE(projectEdge(camera, kW, kH, {50.0, 0.1, 0.0}, {50.0, 0.1, 1.0}, 1e-3, 1.0f));
}

TEST(OverlayProjection, WorldToProbeUsesTheTransposedRotation) {
  // world_from_probe turns probe +Y onto world +X: a world point 2 m along +X from the centre is
  // 2 units along probe +Y.
  const glm::dmat3 world_from_probe(glm::dvec3(0, -1, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
  const glm::dvec3 p =
      probeFromWorldPoint(world_from_probe, {0.0, 0.0, 1.5}, glm::dvec3(2.0, 0.0, 1.5));
  EXPECT_NEAR(p.x, 0.0, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  EXPECT_NEAR(p.z, 0.0, 1e-12);
}

TEST(OverlayProjection, VanishingEndFollowsTheSegment) {
  const glm::dvec3 v(1.0, 0.0, 0.0);
  EXPECT_EQ(vanishingEnd({-0.1, 1.0, 0.0}, {0.1, 1.0, 0.0}, v), v);
  EXPECT_EQ(vanishingEnd({0.1, 1.0, 0.0}, {-0.1, 1.0, 0.0}, v), -v);
}

}  // namespace
}  // namespace relume
