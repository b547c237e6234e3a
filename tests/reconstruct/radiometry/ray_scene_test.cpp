// RayScene (reconstruct/radiometry/ray_scene.h): hits, misses, sides, ids, the robust shared edge,
// shadow rays and bad input, on a unit square of two triangles.
#include "reconstruct/radiometry/ray_scene.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace relume {
namespace {

// The unit square [0,1]^2 at z = 0, normal +Z, split along its (0,0)-(1,1) diagonal.
RayScene unitSquare() {
  const std::vector<glm::vec3> v = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0},   // triangle 0, id 7
                                    {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // triangle 1, id 9
  Expected<RayScene> scene = RayScene::build(v, {7, 9});
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return std::move(scene).value();
}

TEST(RaySceneTest, HitsInsideWithIdSideAndDistance) {
  const RayScene scene = unitSquare();
  EXPECT_EQ(scene.triangleCount(), 2);
  EXPECT_FALSE(scene.empty());
  // From above, straight down onto triangle 0 (below the diagonal: x > y).
  RayHit hit = scene.intersect({0.7f, 0.2f, 2.0f}, {0.0f, 0.0f, -1.0f});
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.id, 7);
  EXPECT_EQ(hit.triangle, 0);
  EXPECT_TRUE(hit.front);
  EXPECT_NEAR(hit.t, 2.0f, 1e-5f);
  // t is in units of |dir|.
  hit = scene.intersect({0.2f, 0.7f, 2.0f}, {0.0f, 0.0f, -4.0f});
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.id, 9);
  EXPECT_EQ(hit.triangle, 1);
  EXPECT_NEAR(hit.t, 0.5f, 1e-6f);
  // From below: the back side.
  hit = scene.intersect({0.2f, 0.7f, -1.0f}, {0.0f, 0.0f, 1.0f});
  ASSERT_TRUE(hit.hit());
  EXPECT_FALSE(hit.front);
  EXPECT_NEAR(hit.t, 1.0f, 1e-5f);
  // The barycentric coordinates reproduce the point: p = (1-u-v) v0 + u v1 + v v2.
  hit = scene.intersect({0.7f, 0.2f, 1.0f}, {0.0f, 0.0f, -1.0f});
  const glm::vec3 p = (1.0f - hit.u - hit.v) * glm::vec3(0, 0, 0) + hit.u * glm::vec3(1, 0, 0) +
                      hit.v * glm::vec3(1, 1, 0);
  EXPECT_NEAR(p.x, 0.7f, 1e-5f);
  EXPECT_NEAR(p.y, 0.2f, 1e-5f);
}

TEST(RaySceneTest, MissesOutsideAndBeyondTheInterval) {
  const RayScene scene = unitSquare();
  EXPECT_FALSE(scene.intersect({1.2f, 0.5f, 1.0f}, {0.0f, 0.0f, -1.0f}).hit());
  EXPECT_FALSE(scene.intersect({0.5f, -0.01f, 1.0f}, {0.0f, 0.0f, -1.0f}).hit());
  EXPECT_FALSE(scene.intersect({0.5f, 0.5f, 1.0f}, {0.0f, 0.0f, 1.0f}).hit());  // away
  // The plane is at t = 1: [0, 0.9] misses, [1.1, inf] misses, [0.9, 1.1] hits.
  EXPECT_FALSE(scene.intersect({0.5f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, 0.9f).hit());
  EXPECT_FALSE(scene.intersect({0.5f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, 1.1f).hit());
  EXPECT_TRUE(scene.intersect({0.5f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0.9f, 1.1f).hit());
  const RayHit miss = scene.intersect({3.0f, 3.0f, 1.0f}, {0.0f, 0.0f, -1.0f});
  EXPECT_EQ(miss.id, -1);
  EXPECT_EQ(miss.triangle, -1);
  EXPECT_TRUE(std::isinf(miss.t));
}

TEST(RaySceneTest, RaysThroughTheSharedDiagonalDoNotSlipThrough) {
  const RayScene scene = unitSquare();
  // Many rays aimed exactly at points of the shared edge x = y, from tilted directions.
  int misses = 0;
  for (int i = 1; i < 200; ++i) {
    const float s = static_cast<float>(i) / 200.0f;
    for (const glm::vec3 dir : {glm::vec3(0.0f, 0.0f, -1.0f), glm::vec3(0.3f, -0.3f, -1.0f),
                                glm::vec3(-0.37f, 0.37f, -1.0f), glm::vec3(0.11f, 0.05f, -1.0f)}) {
      const glm::vec3 origin = glm::vec3(s, s, 0.0f) - 1.7f * dir;
      if (!scene.intersect(origin, dir).hit()) ++misses;
    }
  }
  EXPECT_EQ(misses, 0);
}

TEST(RaySceneTest, OccludedHonoursTheInterval) {
  const RayScene scene = unitSquare();
  // A shadow ray from below to above the square: blocked.
  EXPECT_TRUE(scene.occluded({0.5f, 0.3f, -1.0f}, {0.0f, 0.0f, 2.0f}, 0.0f, 1.0f));
  // Stopping short of the plane (t = 0.5 in units of dir): free.
  EXPECT_FALSE(scene.occluded({0.5f, 0.3f, -1.0f}, {0.0f, 0.0f, 2.0f}, 0.0f, 0.49f));
  // Starting past it: free.
  EXPECT_FALSE(scene.occluded({0.5f, 0.3f, -1.0f}, {0.0f, 0.0f, 2.0f}, 0.51f, 1.0f));
  // Beside the square: free; both sides block.
  EXPECT_FALSE(scene.occluded({1.5f, 0.3f, -1.0f}, {0.0f, 0.0f, 2.0f}, 0.0f, 1.0f));
  EXPECT_TRUE(scene.occluded({0.5f, 0.3f, 1.0f}, {0.0f, 0.0f, -2.0f}, 0.0f, 1.0f));
}

TEST(RaySceneTest, DegenerateTrianglesAreSkipped) {
  const std::vector<glm::vec3> v = {
      {0, 0, 0}, {1, 0, 0}, {2, 0, 0},  // collinear: degenerate, id 1
      {0, 0, 0}, {0, 0, 0}, {0, 0, 0},  // a point, id 2
      {0, 0, 0}, {1, 0, 0}, {0, 1, 0},  // a proper triangle, id 3
  };
  Expected<RayScene> scene = RayScene::build(v, {1, 2, 3});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(scene->triangleCount(), 3);  // counts what was given
  const RayHit hit = scene->intersect({0.2f, 0.2f, 1.0f}, {0.0f, 0.0f, -1.0f});
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.id, 3);
  EXPECT_EQ(hit.triangle, 2);  // the index as given, not the compacted one
  // A ray through the degenerate ones' line hits nothing.
  EXPECT_FALSE(scene->intersect({1.5f, 0.0f, 1.0f}, {0.0f, 0.0f, -1.0f}).hit());
  // Only degenerate triangles: an empty but valid scene.
  Expected<RayScene> none = RayScene::build({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {0});
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->intersect({1.0f, 1.0f, 5.0f}, {0.0f, 0.0f, -1.0f}).hit());
  EXPECT_FALSE(none->occluded({1.0f, 1.0f, 5.0f}, {0.0f, 0.0f, -1.0f}));
}

TEST(RaySceneTest, BadInputIsAnError) {
  Expected<RayScene> mismatch = RayScene::build({{0, 0, 0}, {1, 0, 0}}, {0});
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().message.find("2 vertices for 1 triangles"), std::string::npos)
      << mismatch.error().message;
  Expected<RayScene> negative = RayScene::build({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {-1});
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.error().message.find("negative id"), std::string::npos);
  // A default scene is empty and answers nothing.
  const RayScene empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_FALSE(empty.intersect({0, 0, 1}, {0, 0, -1}).hit());
  EXPECT_FALSE(empty.occluded({0, 0, 1}, {0, 0, -1}));
  // An empty triangle list builds.
  Expected<RayScene> nothing = RayScene::build({}, {});
  ASSERT_TRUE(nothing.ok());
  EXPECT_FALSE(nothing->intersect({0, 0, 1}, {0, 0, -1}).hit());
}

TEST(RaySceneTest, MovedSceneStillWorks) {
  RayScene a = unitSquare();
  RayScene b = std::move(a);
  EXPECT_TRUE(b.intersect({0.5f, 0.2f, 1.0f}, {0.0f, 0.0f, -1.0f}).hit());
  EXPECT_EQ(b.triangleId(1), 9);
}

}  // namespace
}  // namespace relume
