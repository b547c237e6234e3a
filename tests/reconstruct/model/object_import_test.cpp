// Importing virtual objects (reconstruct/model/object_mesh.h, importObjectMesh): the bundled
// furniture (samples/furniture/) in centimetres and Y up stands on z = 0 at its real size, faces
// outwards and gets its MTL's materials and texture; units and up axis map as stated; MTL values
// and textures (sRGB decoded to linear) are what the file says; PLY colours become materials;
// degenerate, open and non-manifold meshes are counted and warned about; and every malformed
// file (tests/fixtures/objects/) is an error naming the file and the line, never a crash.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reconstruct/base/tonemap.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/object_mesh.h"
#include "support/object_meshes.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

ObjectImportOptions centimetresYUp() {
  ObjectImportOptions options;
  options.metres_per_unit = 0.01;
  options.up = UpAxis::kY;
  return options;
}

fs::path fixture(const std::string& name) { return test::fixturePath("objects/" + name); }

bool anyWarningHas(const ObjectImportReport& report, const std::string& text) {
  for (const std::string& w : report.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

// The share of the surface whose faces point away from the mesh's centroid (area-weighted): a
// mesh whose faces point inwards has little.
double outwardShare(const ObjectMesh& mesh) {
  glm::dvec3 centroid(0.0);
  for (const glm::vec3& p : mesh.positions) centroid += glm::dvec3(p);
  centroid /= double(mesh.positions.size());
  double outward = 0.0, total = 0.0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto p = test::trianglePoints(mesh, t);
    const glm::dvec3 cross = test::triangleCross(mesh, t);
    total += glm::length(cross);
    if (glm::dot(cross, (p[0] + p[1] + p[2]) / 3.0 - centroid) > 0.0) outward += glm::length(cross);
  }
  return outward / total;
}

// Faces outwards: every closed part encloses a positive volume; returns how many parts are
// closed and reports the counts.
int expectClosedPartsOutwards(const ObjectMesh& mesh, const std::string& name) {
  int closed = 0, parts = 0;
  double closed_area = 0.0, area = 0.0;
  for (const test::MeshPart& part : test::connectedParts(mesh)) {
    ++parts;
    area += part.area;
    if (!part.closed()) continue;
    ++closed;
    closed_area += part.area;
    EXPECT_GT(part.volume, 0.0) << name << ": a closed part of " << part.triangles
                                << " triangles faces inwards";
  }
  test::reportMeasured(name + "_parts", parts);
  test::reportMeasured(name + "_closed_parts", closed);
  test::reportMeasured(name + "_closed_area_share", closed_area / area);
  return closed;
}

// What every imported mesh must be, whatever the file: consistent arrays, unit normals, valid
// indices, the origin at the bottom centre of the bounds.
void expectWellFormed(const ObjectMesh& mesh) {
  ASSERT_FALSE(mesh.positions.empty());
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  if (!mesh.uvs.empty()) {
    ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  }
  ASSERT_EQ(mesh.triangle_material.size(), mesh.triangles.size());
  ASSERT_FALSE(mesh.materials.empty());
  for (const glm::vec3& n : mesh.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) ASSERT_LT(mesh.triangles[t][k], mesh.positions.size());
    ASSERT_GE(mesh.triangle_material[t], 0);
    ASSERT_LT(mesh.triangle_material[t], static_cast<int>(mesh.materials.size()));
  }
  ObjectMesh copy = mesh;
  updateObjectBounds(copy);
  EXPECT_EQ(copy.bounds_min, mesh.bounds_min);
  EXPECT_EQ(copy.bounds_max, mesh.bounds_max);
  EXPECT_EQ(mesh.bounds_min.z, 0.0f);
  EXPECT_NEAR(mesh.bounds_min.x + mesh.bounds_max.x, 0.0f, 1e-6f);
  EXPECT_NEAR(mesh.bounds_min.y + mesh.bounds_max.y, 0.0f, 1e-6f);
}

TEST(ObjectImport, BundledArmchairStandsOnTheFloorAtItsRealSizeFacingOutwards) {
  ObjectImportReport report;
  const auto start = std::chrono::steady_clock::now();
  const Expected<ObjectMesh> chair = importObjectMesh(
      test::samplePath("furniture/armchair2/armchair2.obj"), centimetresYUp(), &report);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(chair) << chair.error().message;
  expectWellFormed(*chair);
  const glm::vec3 size = chair->bounds_max - chair->bounds_min;
  // An armchair: 0.7 to 1 m tall, about as wide and deep, standing on z = 0.
  EXPECT_GT(size.z, 0.7f);
  EXPECT_LT(size.z, 1.0f);
  EXPECT_GT(size.x, 0.4f);
  EXPECT_LT(size.x, 1.2f);
  EXPECT_GT(size.y, 0.4f);
  EXPECT_LT(size.y, 1.2f);
  // 3332 quads and 2 triangles.
  EXPECT_EQ(report.triangles, 2 * 3332 + 2);
  EXPECT_EQ(chair->triangleCount(), report.triangles);
  EXPECT_EQ(report.degenerate_skipped, 0);
  EXPECT_EQ(report.missing_textures, 0);
  // Faces outwards: encloses a positive volume, and most of its surface faces away from its
  // centroid.
  // Faces outwards: no part of this chair is closed (396 open edges), but the volume it
  // encloses is positive and most of its surface faces away from its centroid; turned inside
  // out, neither holds.
  const double volume = test::signedVolume(*chair);
  EXPECT_GT(volume, 0.0);
  EXPECT_GT(outwardShare(*chair), 0.6);
  expectClosedPartsOutwards(*chair, "armchair2");
  ObjectMesh inside_out = *chair;
  for (glm::uvec3& t : inside_out.triangles) std::swap(t.y, t.z);
  EXPECT_LT(test::signedVolume(inside_out), 0.0);
  EXPECT_LT(outwardShare(inside_out), 0.4);
  // The MTL: Kd 0.75 0.73 0.7, Ks 0.15, Ns 15.
  ASSERT_EQ(chair->materials.size(), 1u);
  EXPECT_EQ(chair->materials[0].name, "None");
  EXPECT_FLOAT_EQ(chair->materials[0].diffuse.g, 0.73f);
  EXPECT_FLOAT_EQ(chair->materials[0].specular.r, 0.15f);
  EXPECT_FLOAT_EQ(chair->materials[0].roughness, static_cast<float>(std::sqrt(2.0 / 17.0)));
  EXPECT_TRUE(chair->materials[0].texture.empty());
  test::reportMeasured("armchair2_height_m", size.z);
  test::reportMeasured("armchair2_volume_m3", volume);
  test::reportMeasured("armchair2_outward_share", outwardShare(*chair));
  test::reportMeasured("armchair2_boundary_edges", report.boundary_edges);
  test::reportMeasured("armchair2_vertices", double(chair->positions.size()));
  test::reportMeasured("armchair2_import_s", seconds);
}

TEST(ObjectImport, BundledModernArmchairHasBothMaterials) {
  ObjectImportReport report;
  const Expected<ObjectMesh> chair = importObjectMesh(
      test::samplePath("furniture/modernArmchair/modernArmchair.obj"), centimetresYUp(), &report);
  ASSERT_TRUE(chair) << chair.error().message;
  expectWellFormed(*chair);
  const glm::vec3 size = chair->bounds_max - chair->bounds_min;
  EXPECT_GT(size.z, 0.5f);
  EXPECT_LT(size.z, 1.2f);
  EXPECT_GT(test::signedVolume(*chair), 0.0);
  EXPECT_GE(expectClosedPartsOutwards(*chair, "modernArmchair"), 1);
  EXPECT_GT(outwardShare(*chair), 0.5);
  test::reportMeasured("modernArmchair_outward_share", outwardShare(*chair));
  std::vector<std::string> names;
  for (const ObjectMaterial& m : chair->materials) names.push_back(m.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "Textile"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "Cuir"), names.end());
  test::reportMeasured("modernArmchair_height_m", size.z);
  test::reportMeasured("modernArmchair_triangles", report.triangles);
}

TEST(ObjectImport, BundledOakTableGetsItsTextureInLinearRgb) {
  ObjectImportReport report;
  const fs::path file = test::samplePath("furniture/oakTable/oakTable.obj");
  const Expected<ObjectMesh> table = importObjectMesh(file, centimetresYUp(), &report);
  ASSERT_TRUE(table) << table.error().message;
  expectWellFormed(*table);
  EXPECT_EQ(report.missing_textures, 0);
  ASSERT_EQ(table->uvs.size(), table->positions.size());
  // Both materials name oak.jpg: read once, given to each, linear as readImage decodes it.
  const Expected<LoadedImage> oak = readImage(test::samplePath("furniture/oakTable/oak.jpg"));
  ASSERT_TRUE(oak) << oak.error().message;
  ASSERT_EQ(table->materials.size(), 2u);
  for (const ObjectMaterial& m : table->materials) {
    EXPECT_EQ(m.texture_path, file.parent_path() / "oak.jpg");
    ASSERT_EQ(m.texture.width, 256);
    ASSERT_EQ(m.texture.height, 256);
    EXPECT_EQ(m.texture.pixels, oak->image.pixels);
    // Ns 482.56: nearly a mirror.
    EXPECT_NEAR(m.roughness, std::sqrt(2.0 / 484.558109), 1e-6);
  }
  for (const glm::vec2& uv : table->uvs) {
    EXPECT_TRUE(std::isfinite(uv.x) && std::isfinite(uv.y));
  }
  const glm::vec3 size = table->bounds_max - table->bounds_min;
  EXPECT_GT(size.z, 0.4f);
  EXPECT_LT(size.z, 1.2f);
  EXPECT_GT(test::signedVolume(*table), 0.0);
  // 14 of its 15 parts are closed (legs, top, rails), each enclosing a positive volume.
  EXPECT_GE(expectClosedPartsOutwards(*table, "oakTable"), 10);
  test::reportMeasured("oakTable_height_m", size.z);
  test::reportMeasured("oakTable_triangles", report.triangles);
}

TEST(ObjectImport, TextureIsLinearAndUvsAreTheFilesWithABackslashPathResolved) {
  ObjectImportReport report;
  const Expected<ObjectMesh> square = importObjectMesh(fixture("textured.obj"), {}, &report);
  ASSERT_TRUE(square) << square.error().message;
  expectWellFormed(*square);
  // Only that a square is open: the texture read without a word.
  EXPECT_EQ(report.boundary_edges, 4);
  EXPECT_EQ(report.missing_textures, 0);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("not closed"), std::string::npos) << report.warnings[0];
  ASSERT_EQ(square->materials.size(), 1u);
  const ObjectMaterial& m = square->materials[0];
  EXPECT_EQ(m.texture_path, fixture("textured.obj").parent_path() / "textures/checker.png");
  ASSERT_EQ(m.texture.width, 2);
  // sRGB 255 is 1, sRGB 128 is 0.2158605 linear.
  EXPECT_NEAR(m.texture.at(0, 0).r, 1.0f, 1e-6f);
  EXPECT_NEAR(m.texture.at(1, 0).g, srgbToLinear(128.0f / 255.0f), 1e-6f);
  EXPECT_NEAR(m.texture.at(1, 0).g, 0.2158605f, 1e-5f);
  EXPECT_EQ(m.roughness, 1.0f);  // Ns 0
  // The unit square, moved to its bottom centre: uv = (x, y) + 0.5 at every vertex.
  ASSERT_EQ(square->triangleCount(), 2);
  for (size_t i = 0; i < square->positions.size(); ++i) {
    EXPECT_FLOAT_EQ(square->uvs[i].x, square->positions[i].x + 0.5f);
    EXPECT_FLOAT_EQ(square->uvs[i].y, square->positions[i].y + 0.5f);
    EXPECT_EQ(square->normals[i], glm::vec3(0, 0, 1));
  }
}

TEST(ObjectImport, MissingTextureIsAWarningNamingTheMtlAndTheTexture) {
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(fixture("missing_texture.obj"), {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(report.missing_textures, 1);
  EXPECT_TRUE(anyWarningHas(report,
                            "missing_texture.mtl: material 'painted': map_Kd "
                            "'no_such_texture.png' cannot be read"))
      << (report.warnings.empty() ? "" : report.warnings.front());
  ASSERT_EQ(read->materials.size(), 1u);
  const ObjectMaterial& m = read->materials[0];
  EXPECT_TRUE(m.texture.empty());
  EXPECT_TRUE(m.texture_path.empty());
  EXPECT_EQ(m.diffuse, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(m.specular, glm::vec3(0.1f));
  EXPECT_FLOAT_EQ(m.roughness, static_cast<float>(std::sqrt(0.02)));  // Ns 98
}

// A box 2 m wide (x), 0.9 m tall (file y), 1 m deep (file z), in centimetres with Y up: the
// object frame has it 0.9 m tall along z, 1 m deep along y, still facing outwards.
TEST(ObjectImport, UnitsAndUpAxisMapAsStated) {
  const fs::path file = test::outputDir() / "box_cm_y_up.obj";
  test::writeBytes(file,
                   "v 100 0 -50\nv 300 0 -50\nv 300 0 50\nv 100 0 50\n"
                   "v 100 90 -50\nv 300 90 -50\nv 300 90 50\nv 100 90 50\n"
                   // Outward seen in the file's own right-handed frame.
                   "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n");
  const Expected<ObjectMesh> y_up = importObjectMesh(file, centimetresYUp());
  ASSERT_TRUE(y_up) << y_up.error().message;
  expectWellFormed(*y_up);
  EXPECT_EQ(y_up->bounds_min, glm::vec3(-1.0f, -0.5f, 0.0f));
  EXPECT_EQ(y_up->bounds_max, glm::vec3(1.0f, 0.5f, 0.9f));
  EXPECT_NEAR(test::signedVolume(*y_up), 2.0 * 1.0 * 0.9, 1e-6);
  // Z up, the same file stands 1 m tall (file z), and faces outwards still.
  ObjectImportOptions z_up;
  z_up.metres_per_unit = 0.01;
  const Expected<ObjectMesh> as_is = importObjectMesh(file, z_up);
  ASSERT_TRUE(as_is) << as_is.error().message;
  EXPECT_EQ(as_is->bounds_min, glm::vec3(-1.0f, -0.45f, 0.0f));
  EXPECT_EQ(as_is->bounds_max, glm::vec3(1.0f, 0.45f, 1.0f));
  EXPECT_NEAR(test::signedVolume(*as_is), 1.8, 1e-6);
  // A file point (x, y, z) is (x, -z, y) with Y up: the file's +y normal is the object's +z.
  const fs::path tilted = test::outputDir() / "normals.obj";
  test::writeBytes(tilted, "v 0 0 0\nv 1 0 0\nv 0 0 -1\nvn 0 2 0\nf 1//1 2//1 3//1\n");
  const Expected<ObjectMesh> lit = importObjectMesh(tilted, centimetresYUp());
  ASSERT_TRUE(lit) << lit.error().message;
  for (const glm::vec3& n : lit->normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));  // the file's, unit
}

TEST(ObjectImport, PlyFaceColoursBecomeMaterials) {
  ObjectImportReport report;
  const Expected<ObjectMesh> cube = importObjectMesh(fixture("cube_face_colours.ply"), {}, &report);
  ASSERT_TRUE(cube) << cube.error().message;
  expectWellFormed(*cube);
  EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
  EXPECT_EQ(cube->triangleCount(), 12);
  EXPECT_EQ(cube->positions.size(), 24u);  // flat
  EXPECT_NEAR(test::signedVolume(*cube), 1.0, 1e-6);
  ASSERT_EQ(cube->materials.size(), 3u);
  // Red bottom and top, green front (y = -0.5) and right, blue back and left.
  for (size_t t = 0; t < cube->triangles.size(); ++t) {
    const glm::dvec3 n = glm::normalize(test::triangleCross(*cube, t));
    const glm::vec3 colour =
        cube->materials[static_cast<size_t>(cube->triangle_material[t])].diffuse;
    const glm::vec3 expected = std::abs(n.z) > 0.5         ? glm::vec3(1, 0, 0)
                               : (n.y < -0.5 || n.x > 0.5) ? glm::vec3(0, 1, 0)
                                                           : glm::vec3(0, 0, 1);
    EXPECT_NEAR(glm::length(colour - expected), 0.0f, 1e-6f) << t;
  }
}

TEST(ObjectImport, BinaryPlyVertexColoursAreDecodedFromSrgb) {
  ObjectImportReport report;
  const Expected<ObjectMesh> cube =
      importObjectMesh(fixture("cube_vertex_colours.ply"), {}, &report);
  ASSERT_TRUE(cube) << cube.error().message;
  expectWellFormed(*cube);
  EXPECT_EQ(report.boundary_edges, 0);
  ASSERT_EQ(cube->materials.size(), 1u);
  EXPECT_NEAR(cube->materials[0].diffuse.r, srgbToLinear(128.0f / 255.0f), 1e-6f);
}

TEST(ObjectImport, PlyNormalsAndTextureCoordinatesAreRead) {
  const fs::path file = test::outputDir() / "normals.ply";
  test::writeBytes(file,
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                   "property double z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                   "property float s\nproperty float t\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n"
                   "0 0 0 0 0 3 0 0\n1 0 0 0 0 3 1 0\n0 1 0 0.6 0 0.8 0 1\n3 0 1 2\n");
  const Expected<ObjectMesh> read = importObjectMesh(file);
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->positions.size(), 3u);
  ASSERT_EQ(read->uvs.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    // The bottom centre of (0..1, 0..1, 0) is (0.5, 0.5, 0): uv = position + 0.5 here.
    EXPECT_FLOAT_EQ(read->uvs[i].x, read->positions[i].x + 0.5f);
    EXPECT_FLOAT_EQ(read->uvs[i].y, read->positions[i].y + 0.5f);
    const glm::vec3 expected =
        read->uvs[i].y > 0.5f ? glm::vec3(0.6f, 0, 0.8f) : glm::vec3(0, 0, 1);
    EXPECT_NEAR(glm::length(read->normals[i] - expected), 0.0f, 1e-6f);
  }
}

TEST(ObjectImport, OneTriangleIsAnOpenMeshDrawnAsItIs) {
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(fixture("one_triangle.obj"), {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  expectWellFormed(*read);
  EXPECT_EQ(read->triangleCount(), 1);
  EXPECT_EQ(report.boundary_edges, 3);
  EXPECT_EQ(report.non_manifold_edges, 0);
  EXPECT_TRUE(anyWarningHas(report,
                            "one_triangle.obj: the mesh is not closed: 3 open edges "
                            "(the first at line 5)"));
  for (const glm::vec3& n : read->normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  EXPECT_NEAR(test::surfaceArea(*read), 0.5, 1e-7);
}

TEST(ObjectImport, NonManifoldEdgeIsCountedAndWarned) {
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(fixture("non_manifold.obj"), {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  expectWellFormed(*read);
  EXPECT_EQ(read->triangleCount(), 3);
  EXPECT_EQ(report.non_manifold_edges, 1);
  EXPECT_EQ(report.boundary_edges, 6);
  EXPECT_TRUE(anyWarningHas(report,
                            "non_manifold.obj: 1 non-manifold edges, shared by more "
                            "than two faces (the first at line 7)"));
}

TEST(ObjectImport, DegenerateFacesAreSkippedAndCounted) {
  const fs::path file = test::outputDir() / "some_degenerate.obj";
  test::writeBytes(file, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 2\n");
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->triangleCount(), 1);
  EXPECT_EQ(report.degenerate_skipped, 2);
  EXPECT_TRUE(anyWarningHas(report, "2 degenerate faces skipped (the first at line 6)"));
}

// A 1 cm triangle 1000 km from its file's origin: moved to the origin before its area and
// normal are computed, it keeps them (in single precision at 1e6 m it would have none).
TEST(ObjectImport, FarFromItsFileOriginKeepsItsShape) {
  const fs::path file = test::outputDir() / "far.obj";
  test::writeBytes(file, "v 1000000 0 0\nv 1000000.01 0 0\nv 1000000 0.01 0\nf 1 2 3\n");
  const Expected<ObjectMesh> read = importObjectMesh(file);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_NEAR(test::surfaceArea(*read), 0.5e-4, 1e-10);
  EXPECT_NEAR(read->bounds_max.x - read->bounds_min.x, 0.01f, 1e-7f);
  for (const glm::vec3& n : read->normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

void expectError(const fs::path& file, const std::string& expected,
                 const ObjectImportOptions& options = {}) {
  ObjectImportReport report;
  const Expected<ObjectMesh> read = importObjectMesh(file, options, &report);
  ASSERT_FALSE(read) << file;
  EXPECT_NE(read.error().message.find(file.string()), std::string::npos) << read.error().message;
  EXPECT_NE(read.error().message.find(expected), std::string::npos) << read.error().message;
}

TEST(ObjectImport, MalformedFilesAreErrorsNamingTheFileAndLine) {
  expectError(fixture("truncated.obj"), "line 4: expected a vertex of 3 finite numbers");
  expectError(fixture("index_out_of_range.obj"),
              "line 5: face vertex index 4 out of range (3 vertices defined before this line)");
  expectError(fixture("nan_vertex.obj"), "line 2: expected a vertex of 3 finite numbers");
  expectError(fixture("nan_normal.obj"), "line 4: expected a normal of 3 finite numbers");
  expectError(fixture("texture_index_out_of_range.obj"),
              "line 6: face texture index 3 out of range (2 texture coordinates defined before "
              "this line)");
  expectError(fixture("zero_area.obj"), "no faces with an area (2 degenerate faces skipped)");
  expectError(fixture("huge.obj"),
              "the object measures 200 x 1 x 0 m (at 1 m per file unit), more than 100 m: check "
              "the units");
  expectError(fixture("truncated_binary.ply"),
              "the data ended early (or is not a number) in face 4 of 6");
  const fs::path dir = test::outputDir();
  expectError(dir / "missing.obj", "no such file");
  test::writeBytes(dir / "empty.obj", "");
  expectError(dir / "empty.obj", "empty file");
  test::writeBytes(dir / "comments.obj", "# nothing but a comment\n");
  expectError(dir / "comments.obj", "no faces (an empty mesh)");
  test::writeBytes(dir / "chair.stl", "solid chair\n");
  expectError(dir / "chair.stl", "unsupported object format '.stl' (expected .obj or .ply)");
  test::writeBytes(dir / "garbage.ply", "\x01\x02garbage");
  expectError(dir / "garbage.ply", "not a PLY file");
  test::writeBytes(dir / "range.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double "
                   "y\nproperty double z\nelement face 1\nproperty list uchar int "
                   "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  expectError(dir / "range.ply", "face 0: vertex index 3 out of range (3 vertices)");
  // A finite point that the import's scale takes past the largest double names its face.
  test::writeBytes(dir / "overflow.obj", "v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n");
  ObjectImportOptions scaled;
  scaled.metres_per_unit = 1e10;
  expectError(dir / "overflow.obj", "line 4: a vertex at (inf, 0, 0) m is not finite", scaled);
  // A header that claims more than the body holds is found out by reading, not allocated.
  test::writeBytes(dir / "claims.ply",
                   "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty "
                   "float x\nproperty float y\nproperty float z\nelement face 1\nproperty list "
                   "uchar int vertex_indices\nend_header\n\x01\x02");
  expectError(dir / "claims.ply", "the data ended early (or is not a number) in vertex 0");
}

}  // namespace
}  // namespace relume
