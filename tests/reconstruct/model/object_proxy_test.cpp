// The shadow proxy (reconstruct/model/object_mesh.h, makeShadowProxy): a sphere decimated within
// its tolerance (every proxy vertex and triangle centre near the sphere, its silhouette kept);
// a box and a single triangle kept whole; a flat open grid reduced to a few triangles with its
// boundary and area kept; faces on a non-manifold edge kept as they are; the triangle cap
// reached beyond the tolerance with the error reported.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "reconstruct/model/object_mesh.h"

namespace relume {
namespace {

double areaOf(const std::vector<glm::vec3>& positions, const std::vector<glm::uvec3>& triangles) {
  double area = 0.0;
  for (const glm::uvec3& t : triangles) {
    area += 0.5 * glm::length(
                      glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x]));
  }
  return area;
}

ObjectMesh meshOf(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles) {
  ObjectMesh mesh;
  mesh.positions = std::move(positions);
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
  mesh.triangles = std::move(triangles);
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.materials.resize(1);
  updateObjectBounds(mesh);
  return mesh;
}

TEST(ShadowProxy, ASphereIsDecimatedWithinItsTolerance) {
  const double r = 0.3;
  const ObjectMesh sphere = makeSphereObject(r, glm::vec3(0.5f), 64);
  const ShadowProxy proxy = makeShadowProxy(sphere);
  const double tolerance = ShadowProxyOptions{}.tolerance_fraction *
                           glm::length(glm::dvec3(sphere.bounds_max - sphere.bounds_min));
  EXPECT_DOUBLE_EQ(proxy.error_m, tolerance);
  EXPECT_LT(proxy.triangles.size(), sphere.triangles.size() / 2)
      << "from " << sphere.triangles.size();
  EXPECT_GT(proxy.triangles.size(), 100u);
  const glm::dvec3 centre(0.0, 0.0, r);
  for (const glm::vec3& p : proxy.positions) {
    EXPECT_NEAR(glm::distance(glm::dvec3(p), centre), r, 1e-5);  // collapses keep vertices
  }
  // The bound holds at the original's points; between them, the triangles' centres sag a little
  // more.
  double sag = 0.0;
  for (const glm::uvec3& t : proxy.triangles) {
    const glm::dvec3 c = (glm::dvec3(proxy.positions[t.x]) + glm::dvec3(proxy.positions[t.y]) +
                          glm::dvec3(proxy.positions[t.z])) /
                         3.0;
    sag = std::max(sag, r - glm::distance(c, centre));
  }
  EXPECT_LE(sag, 1.5 * tolerance);
  // Closed and the same size: its area within twice the tolerance's share of the sphere's.
  const double sphere_area = areaOf(sphere.positions, sphere.triangles);
  EXPECT_NEAR(areaOf(proxy.positions, proxy.triangles), sphere_area,
              sphere_area * 4.0 * tolerance / r);
}

TEST(ShadowProxy, ABoxAndASingleTriangleStayWhole) {
  const ObjectMesh box = makeBoxObject(glm::dvec3(0.5, 0.4, 0.3), glm::vec3(0.5f));
  const ShadowProxy proxy = makeShadowProxy(box);
  EXPECT_EQ(proxy.triangles.size(), 12u);
  EXPECT_EQ(proxy.positions.size(), 8u);  // its 24 corners welded
  EXPECT_NEAR(areaOf(proxy.positions, proxy.triangles), areaOf(box.positions, box.triangles), 1e-6);

  const ObjectMesh one = meshOf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  const ShadowProxy single = makeShadowProxy(one);
  ASSERT_EQ(single.triangles.size(), 1u);
  EXPECT_NEAR(areaOf(single.positions, single.triangles), 0.5, 1e-9);
}

TEST(ShadowProxy, AFlatOpenGridKeepsItsBoundaryAndArea) {
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> triangles;
  const int n = 20;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) positions.emplace_back(0.05f * x, 0.05f * y, 0.0f);
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const uint32_t a = static_cast<uint32_t>(y * (n + 1) + x), b = a + 1, c = a + n + 1,
                     d = c + 1;
      triangles.emplace_back(a, b, d);
      triangles.emplace_back(a, d, c);
    }
  }
  const ObjectMesh grid = meshOf(positions, triangles);
  const ShadowProxy proxy = makeShadowProxy(grid);
  EXPECT_LT(proxy.triangles.size(), triangles.size() / 4);
  EXPECT_NEAR(areaOf(proxy.positions, proxy.triangles), 1.0, 1e-5);
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const glm::vec3& p : proxy.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    EXPECT_EQ(p.z, 0.0f);
  }
  EXPECT_EQ(lo, glm::vec3(0.0f));
  EXPECT_EQ(hi, glm::vec3(1.0f, 1.0f, 0.0f));
}

TEST(ShadowProxy, FacesOnANonManifoldEdgeAreKept) {
  // Three triangles on the edge (0, 1), and a zero-area one that the welding removes.
  const ObjectMesh fan = meshOf(
      {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0}, {0.5f, 0, 1}, {2, 2, 2}, {2, 2, 2}},
      {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {5, 6, 1}});
  const ShadowProxy proxy = makeShadowProxy(fan);
  EXPECT_EQ(proxy.triangles.size(), 3u);
  EXPECT_NEAR(areaOf(proxy.positions, proxy.triangles), 0.5 + 0.5 + 0.5, 1e-6);
}

TEST(ShadowProxy, TheTriangleCapIsReachedBeyondTheToleranceWithItsError) {
  const ObjectMesh sphere = makeSphereObject(0.3, glm::vec3(0.5f), 64);
  ShadowProxyOptions options;
  options.max_triangles = 100;
  const ShadowProxy proxy = makeShadowProxy(sphere, options);
  const double tolerance = ShadowProxyOptions{}.tolerance_fraction *
                           glm::length(glm::dvec3(sphere.bounds_max - sphere.bounds_min));
  EXPECT_LE(proxy.triangles.size(), 100u);
  EXPECT_GT(proxy.triangles.size(), 50u);
  EXPECT_GT(proxy.error_m, tolerance);
  EXPECT_LT(proxy.error_m, 0.3);  // still the sphere's shape, roughly
}

// Closed and turned outward (render mode culls such a proxy's back faces in its shadow maps): a
// sphere's and a box's proxies, two boxes apart; not a single triangle, a box without its top, the
// box turned inside out, a box with one face flipped, a smaller box turned inward beside one turned
// outward, nor a fin on a box's edge (three faces on it).
TEST(ShadowProxy, OnlyAClosedOutwardSurfaceIsClosedOutward) {
  EXPECT_TRUE(isClosedOutward(makeShadowProxy(makeSphereObject(0.3, glm::vec3(0.5f)))));
  const ShadowProxy box =
      makeShadowProxy(makeBoxObject(glm::dvec3(0.5, 0.4, 0.3), glm::vec3(0.5f)));
  ASSERT_EQ(box.triangles.size(), 12u);
  EXPECT_TRUE(isClosedOutward(box));

  EXPECT_FALSE(isClosedOutward(ShadowProxy{}));
  EXPECT_FALSE(
      isClosedOutward(makeShadowProxy(meshOf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}))));
  ShadowProxy open = box;
  open.triangles.pop_back();
  EXPECT_FALSE(isClosedOutward(open)) << "a face missing";
  ShadowProxy inside_out = box;
  for (glm::uvec3& t : inside_out.triangles) std::swap(t.y, t.z);
  EXPECT_FALSE(isClosedOutward(inside_out)) << "turned inward";
  ShadowProxy flipped = box;
  std::swap(flipped.triangles[3].y, flipped.triangles[3].z);
  EXPECT_FALSE(isClosedOutward(flipped)) << "one face flipped";
  ShadowProxy fin = box;
  fin.positions.emplace_back(5.0f, 5.0f, 5.0f);
  const glm::uvec3 e = box.triangles[0];
  fin.triangles.emplace_back(e.x, e.y, static_cast<uint32_t>(fin.positions.size() - 1));
  fin.triangles.emplace_back(e.y, e.x, static_cast<uint32_t>(fin.positions.size() - 1));
  EXPECT_FALSE(isClosedOutward(fin)) << "a fin on an edge";
  ShadowProxy two = box;  // a second box beside the first, turned inward: the sum is positive
  const uint32_t offset = static_cast<uint32_t>(box.positions.size());
  for (const glm::vec3& p : box.positions) two.positions.push_back(0.5f * p + glm::vec3(3.0f));
  for (glm::uvec3 t : box.triangles)
    two.triangles.emplace_back(t.x + offset, t.z + offset, t.y + offset);
  EXPECT_FALSE(isClosedOutward(two)) << "a smaller piece turned inward";
  for (size_t k = box.triangles.size(); k < two.triangles.size(); ++k) {
    std::swap(two.triangles[k].y, two.triangles[k].z);
  }
  EXPECT_TRUE(isClosedOutward(two)) << "two pieces turned outward";
  ShadowProxy bad_index = box;
  bad_index.triangles[0].x = 99;
  EXPECT_FALSE(isClosedOutward(bad_index));
}

}  // namespace
}  // namespace relume
