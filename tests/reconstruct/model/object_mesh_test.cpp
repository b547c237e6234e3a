// The built-in objects and the normals of imported ones (reconstruct/model/object_mesh.h): a UV
// sphere's area and volume against the exact polyhedron it is (a stack of pyramid frusta) and
// against the sphere, converging as 1/segments^2; its normals unit and radial; a box of 24
// vertices, closed, outward and flat; the smooth normals an import computes for a sphere and a
// box written without normals; bounds and the options' check.
#include "reconstruct/model/object_mesh.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "support/object_meshes.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using std::numbers::pi;

// The UV sphere of `segments` around and segments / 2 rings, vertices on the sphere, in closed
// form: each band between two rings is the frustum of a regular pyramid (its two polygons are
// similar and aligned), each face of it a planar isosceles trapezoid.
struct Polyhedron {
  double area = 0.0, volume = 0.0;
};
Polyhedron uvSpherePolyhedron(double r, int segments) {
  const int rings = segments / 2;
  const double n = segments;
  Polyhedron out;
  for (int i = 0; i < rings; ++i) {
    const double t0 = pi * i / rings, t1 = pi * (i + 1) / rings;
    const double rho0 = r * std::sin(t0), rho1 = r * std::sin(t1);
    const double h = r * (std::cos(t0) - std::cos(t1));
    const double a0 = 0.5 * n * rho0 * rho0 * std::sin(2.0 * pi / n);
    const double a1 = 0.5 * n * rho1 * rho1 * std::sin(2.0 * pi / n);
    out.volume += h / 3.0 * (a0 + a1 + std::sqrt(a0 * a1));
    const double slant = std::hypot((rho0 - rho1) * std::cos(pi / n), h);
    out.area += n * (rho0 + rho1) * std::sin(pi / n) * slant;  // n * (side0 + side1) / 2 * slant
  }
  return out;
}

TEST(ObjectMesh, SphereIsItsPolyhedronAndConvergesToTheSphereAsOneOverSegmentsSquared) {
  const double r = 0.3;
  const double sphere_area = 4.0 * pi * r * r, sphere_volume = 4.0 / 3.0 * pi * r * r * r;
  double previous_area_error = 0.0, previous_volume_error = 0.0;
  for (const int segments : {16, 32, 64, 128}) {
    const ObjectMesh mesh = makeSphereObject(r, glm::vec3(0.5f), segments);
    const Polyhedron exact = uvSpherePolyhedron(r, segments);
    // The mesh is the polyhedron, to float precision.
    EXPECT_NEAR(test::surfaceArea(mesh) / exact.area, 1.0, 1e-6) << segments;
    // Volume about the centre (0, 0, r): the divergence theorem does not care where the origin is.
    EXPECT_NEAR(test::signedVolume(mesh) / exact.volume, 1.0, 1e-6) << segments;
    // The tessellation error: an inscribed polyhedron is smaller than the sphere.
    const double area_error = 1.0 - exact.area / sphere_area;
    const double volume_error = 1.0 - exact.volume / sphere_volume;
    EXPECT_GT(area_error, 0.0);
    EXPECT_GT(volume_error, 0.0);
    EXPECT_NEAR(test::surfaceArea(mesh) / sphere_area, 1.0 - area_error, 1e-6);
    EXPECT_NEAR(test::signedVolume(mesh) / sphere_volume, 1.0 - volume_error, 1e-6);
    // Second order: twice the segments, a quarter of the error.
    if (previous_area_error > 0.0) {
      EXPECT_NEAR(previous_area_error / area_error, 4.0, 0.1) << segments;
      EXPECT_NEAR(previous_volume_error / volume_error, 4.0, 0.1) << segments;
    }
    previous_area_error = area_error;
    previous_volume_error = volume_error;
    if (segments == 64) {
      test::reportMeasured("sphere64_area_error", area_error);
      test::reportMeasured("sphere64_volume_error", volume_error);
    }
  }
}

TEST(ObjectMesh, SphereRestsOnItsOriginWithUnitRadialNormalsAndIsClosed) {
  const double r = 0.25;
  const int segments = 24;
  const ObjectMesh mesh = makeSphereObject(r, glm::vec3(0.2f, 0.4f, 0.6f), segments);
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  ASSERT_EQ(mesh.triangle_material.size(), mesh.triangles.size());
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].diffuse, glm::vec3(0.2f, 0.4f, 0.6f));
  // Two triangles a quad, one at each pole.
  const int rings = segments / 2;
  EXPECT_EQ(mesh.triangleCount(), 2 * segments * (rings - 1));
  const glm::dvec3 centre(0.0, 0.0, r);
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::dvec3 p(mesh.positions[i]);
    const glm::dvec3 n(mesh.normals[i]);
    EXPECT_NEAR(glm::length(p - centre), r, 1e-7);
    EXPECT_NEAR(glm::length(n), 1.0, 1e-6);
    EXPECT_GT(glm::dot(n, glm::normalize(p - centre)), 1.0 - 1e-6);
  }
  // Outward and counter-clockwise: every face's normal points away from the centre.
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto p = test::trianglePoints(mesh, t);
    EXPECT_GT(glm::dot(test::triangleCross(mesh, t), (p[0] + p[1] + p[2]) / 3.0 - centre), 0.0);
  }
  EXPECT_FLOAT_EQ(mesh.bounds_min.z, 0.0f);
  EXPECT_FLOAT_EQ(mesh.bounds_max.z, static_cast<float>(2 * r));
  EXPECT_NEAR(mesh.bounds_max.x, r, 1e-7);
  EXPECT_NEAR(mesh.bounds_min.x, -r, 1e-7);
  // Welded by position (the poles and the seam are exact), a closed sphere.
  const test::WeldedTopology top = test::weldedTopology(mesh);
  EXPECT_EQ(top.vertices, (rings - 1) * segments + 2);
  EXPECT_EQ(top.boundary_edges, 0);
  EXPECT_EQ(top.non_manifold_edges, 0);
  EXPECT_EQ(top.misoriented_edges, 0);
  EXPECT_EQ(top.eulerCharacteristic(), 2);
}

TEST(ObjectMesh, BoxHas24VerticesFlatOutwardNormalsAndIsClosed) {
  const glm::dvec3 size(0.5, 1.25, 2.0);
  const ObjectMesh mesh = makeBoxObject(size, glm::vec3(0.7f));
  EXPECT_EQ(mesh.positions.size(), 24u);
  EXPECT_EQ(mesh.normals.size(), 24u);
  EXPECT_EQ(mesh.uvs.size(), 24u);
  EXPECT_EQ(mesh.triangleCount(), 12);
  EXPECT_EQ(mesh.bounds_min, glm::vec3(-0.25f, -0.625f, 0.0f));
  EXPECT_EQ(mesh.bounds_max, glm::vec3(0.25f, 0.625f, 2.0f));
  EXPECT_NEAR(test::signedVolume(mesh), size.x * size.y * size.z, 1e-6);
  EXPECT_NEAR(test::surfaceArea(mesh), 2 * (size.x * size.y + size.y * size.z + size.z * size.x),
              1e-6);
  const glm::dvec3 centre(0.0, 0.0, 0.5 * size.z);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::dvec3 unit = glm::normalize(test::triangleCross(mesh, t));
    const auto p = test::trianglePoints(mesh, t);
    EXPECT_GT(glm::dot(unit, (p[0] + p[1] + p[2]) / 3.0 - centre), 0.0) << t;
    // Flat: each corner's normal is its face's, an axis.
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 n(mesh.normals[mesh.triangles[t][k]]);
      EXPECT_NEAR(glm::dot(n, unit), 1.0, 1e-12) << t;
      EXPECT_NEAR(std::abs(n.x) + std::abs(n.y) + std::abs(n.z), 1.0, 1e-12);
    }
  }
  const test::WeldedTopology top = test::weldedTopology(mesh);
  EXPECT_EQ(top.vertices, 8);
  EXPECT_EQ(top.edges, 18);
  EXPECT_EQ(top.boundary_edges, 0);
  EXPECT_EQ(top.non_manifold_edges, 0);
  EXPECT_EQ(top.misoriented_edges, 0);
  EXPECT_EQ(top.eulerCharacteristic(), 2);
}

TEST(ObjectMesh, BuiltInShapesRefuseSizesThatAreNoObject) {
  const glm::vec3 grey(0.5f);
  EXPECT_THROW(makeSphereObject(0.0, grey), PreconditionError);
  EXPECT_THROW(makeSphereObject(-1.0, grey), PreconditionError);
  EXPECT_THROW(makeSphereObject(std::nan(""), grey), PreconditionError);
  EXPECT_THROW(makeSphereObject(1e9, grey), PreconditionError);
  EXPECT_THROW(makeSphereObject(0.5, grey, 7), PreconditionError);
  EXPECT_THROW(makeSphereObject(0.5, glm::vec3(1.5f, 0.5f, 0.5f)), PreconditionError);
  EXPECT_THROW(makeBoxObject({1.0, 0.0, 1.0}, grey), PreconditionError);
  EXPECT_THROW(makeBoxObject({1.0, 1.0, INFINITY}, grey), PreconditionError);
  EXPECT_THROW(makeBoxObject({1.0, 1.0, 1.0}, glm::vec3(-0.1f)), PreconditionError);
  EXPECT_NO_THROW(makeSphereObject(0.5, grey, 8));
}

TEST(ObjectMesh, BoundsFollowThePositions) {
  ObjectMesh mesh;
  updateObjectBounds(mesh);
  EXPECT_EQ(mesh.bounds_min, glm::vec3(0.0f));
  EXPECT_EQ(mesh.bounds_max, glm::vec3(0.0f));
  mesh.positions = {{1, -2, 3}, {-1, 5, 0.5f}, {0, 0, 7}};
  updateObjectBounds(mesh);
  EXPECT_EQ(mesh.bounds_min, glm::vec3(-1, -2, 0.5f));
  EXPECT_EQ(mesh.bounds_max, glm::vec3(1, 5, 7));
}

TEST(ObjectMesh, ImportOptionsCheckThemselves) {
  ObjectImportOptions options;
  EXPECT_TRUE(options.check());
  options.up = UpAxis::kY;
  options.metres_per_unit = 0.01;
  EXPECT_TRUE(options.check());
  for (const double bad : {0.0, -1.0, std::nan(""), double(INFINITY)}) {
    options.metres_per_unit = bad;
    EXPECT_FALSE(options.check()) << bad;
  }
  options.metres_per_unit = 1.0;
  options.up = static_cast<UpAxis>(7);
  EXPECT_FALSE(options.check());
  EXPECT_THROW((void)importObjectMesh("any.obj", options), PreconditionError);
}

// An import computes normals when the file has none: the sphere's are the area-weighted mean of
// the faces around each vertex (all edges smooth: 15 degrees apart), close to radial (not exactly:
// the faces around a vertex next to a pole differ in size).
TEST(ObjectMesh, ImportedSphereWithoutNormalsGetsSmoothNearlyRadialNormals) {
  const int segments = 24;
  const ObjectMesh sphere = makeSphereObject(0.5, glm::vec3(0.5f), segments);
  const fs::path file = test::outputDir() / "sphere.obj";
  test::writePlainObj(sphere, file);
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
  EXPECT_EQ(report.boundary_edges, 0);
  EXPECT_EQ(report.non_manifold_edges, 0);
  EXPECT_EQ(report.triangles, sphere.triangleCount());
  // The seam's and poles' copies are one vertex each: nothing to split at 15 degrees.
  const int rings = segments / 2;
  EXPECT_EQ(read->positions.size(), size_t((rings - 1) * segments + 2));
  EXPECT_TRUE(read->uvs.empty());
  double worst = 1.0;
  const glm::dvec3 centre(0.0, 0.0, 0.5);
  for (size_t i = 0; i < read->positions.size(); ++i) {
    const glm::dvec3 radial = glm::normalize(glm::dvec3(read->positions[i]) - centre);
    EXPECT_NEAR(glm::length(glm::dvec3(read->normals[i])), 1.0, 1e-6);
    worst = std::min(worst, glm::dot(glm::dvec3(read->normals[i]), radial));
  }
  const double worst_deg = std::acos(std::min(worst, 1.0)) * 180.0 / pi;
  test::reportMeasured("imported_sphere24_worst_normal_deg", worst_deg);
  // Each face's normal is within the face's angular size of the radial at its corners, and the
  // mean of them closer still: within half the grid step (7.5 degrees here).
  EXPECT_LT(worst_deg, 0.5 * 360.0 / segments);
  EXPECT_NEAR(test::signedVolume(*read), test::signedVolume(sphere), 1e-6);
}

// A box written as 8 corners and 6 quads: the faces meet at 90 degrees, so every corner splits
// into three, each with its face's normal (24 vertices, as makeBoxObject's).
TEST(ObjectMesh, ImportedBoxOfQuadsKeepsFlatFaces) {
  const fs::path file = test::outputDir() / "box.obj";
  test::writeBytes(file,
                   "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 0 0 3\nv 2 0 3\nv 2 1 3\nv 0 1 3\n"
                   "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->triangleCount(), 12);
  EXPECT_EQ(read->positions.size(), 24u);
  EXPECT_EQ(report.boundary_edges, 0);
  EXPECT_NEAR(test::signedVolume(*read), 6.0, 1e-6);
  for (size_t t = 0; t < read->triangles.size(); ++t) {
    const glm::dvec3 unit = glm::normalize(test::triangleCross(*read, t));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(glm::dot(glm::dvec3(read->normals[read->triangles[t][k]]), unit), 1.0, 1e-7);
    }
  }
  // The origin is the bottom centre.
  EXPECT_EQ(read->bounds_min, glm::vec3(-1.0f, -0.5f, 0.0f));
  EXPECT_EQ(read->bounds_max, glm::vec3(1.0f, 0.5f, 3.0f));
}

}  // namespace
}  // namespace relume
