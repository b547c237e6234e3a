// Importing a room mesh (reconstruct/model/mesh_import.h): what writeRoomMesh writes (OBJ and PLY)
// reads back with the same faces, area and materials; OBJ groups without materials; non-convex
// polygons triangulated with their area kept; scale, rotation and flip applied; an open mesh
// warned about; and every kind of malformed file a clear Error, never a crash.
#include "reconstruct/model/mesh_import.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reconstruct/model/room_mesh.h"
#include "reconstruct/scene/synthetic_room.h"
#include "support/solved_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using test::faceArea;

double totalArea(const RoomMesh& room) {
  double area = 0.0;
  for (const auto f : room.mesh.faces()) area += faceArea(room.mesh, f);
  return area;
}

// Area per material name.
std::map<std::string, double> areaByMaterial(const RoomMesh& room) {
  std::map<std::string, double> area;
  for (const auto f : room.mesh.faces()) {
    const int m = room.mesh.property(room.material, f);
    EXPECT_GE(m, 0);
    EXPECT_LT(m, static_cast<int>(room.materials.size()));
    if (m < 0 || m >= static_cast<int>(room.materials.size())) continue;
    area[room.materials[static_cast<size_t>(m)].name] += faceArea(room.mesh, f);
  }
  return area;
}

// A closed box room 4 x 3 x 2.5 with a box on the floor: built by buildRoomMesh.
RoomMesh smallRoom() {
  RoomSolution solution;
  solution.probe_height.metres = 1.2;
  std::vector<Primitive> primitives;
  const std::vector<MaterialGroup> materials = {
      {"floor", {1, 0, 0}}, {"ceiling", {0, 1, 0}}, {"walls", {0, 0, 1}}, {"furniture", {1, 1, 0}}};
  const auto add = [&](int id, PrimitiveKind kind, int material, glm::dvec3 lo, glm::dvec3 hi,
                       Axis axis = Axis::kX, double offset = 0.0) {
    test::addSolvedPrimitive(&solution, &primitives, id, kind, material, lo, hi, {}, axis, offset);
  };
  using K = PrimitiveKind;
  add(1, K::kFloor, 0, {-2, -1.5, 0}, {2, 1.5, 0});
  add(2, K::kCeiling, 1, {-2, -1.5, 2.5}, {2, 1.5, 2.5}, Axis::kX, 2.5);
  add(3, K::kWall, 2, {-2, -1.5, 0}, {-2, 1.5, 2.5}, Axis::kX, -2);
  add(4, K::kWall, 2, {2, -1.5, 0}, {2, 1.5, 2.5}, Axis::kX, 2);
  add(5, K::kWall, 2, {-2, -1.5, 0}, {2, -1.5, 2.5}, Axis::kY, -1.5);
  add(6, K::kWall, 2, {-2, 1.5, 0}, {2, 1.5, 2.5}, Axis::kY, 1.5);
  add(7, K::kBox, 3, {0, 0, 0}, {1, 0.5, 0.7});
  primitives.back().support = {SupportRef::Kind::kFloor, -1};
  Expected<RoomMesh> built = buildRoomMesh(solution, primitives, materials);
  EXPECT_TRUE(built) << built.error().message;
  return std::move(built).value();
}

void expectSameRoom(const RoomMesh& read, const RoomMesh& written, const MeshImportReport& r) {
  EXPECT_EQ(read.mesh.n_faces(), written.mesh.n_faces());
  EXPECT_EQ(read.mesh.n_vertices(), written.mesh.n_vertices());
  EXPECT_NEAR(totalArea(read), totalArea(written), 1e-9);
  ASSERT_EQ(read.materials.size(), written.materials.size());
  for (size_t i = 0; i < read.materials.size(); ++i) {
    EXPECT_EQ(read.materials[i].name, written.materials[i].name);
  }
  const auto a = areaByMaterial(read), b = areaByMaterial(written);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, area] : b) EXPECT_NEAR(a.at(name), area, 1e-9) << name;
  // Faces keep their order, so each keeps its material.
  auto fa = read.mesh.faces().begin();
  for (const auto f : written.mesh.faces()) {
    EXPECT_EQ(read.mesh.property(read.material, *fa), written.mesh.property(written.material, f));
    EXPECT_LT(std::abs(faceArea(read.mesh, *fa) - faceArea(written.mesh, f)), 1e-12);
    EXPECT_GT(OpenMesh::dot(read.mesh.normal(*fa), written.mesh.normal(f)), 1.0 - 1e-12);
    ++fa;
  }
  EXPECT_EQ(r.faces_read, static_cast<int>(written.mesh.n_faces()));
  EXPECT_EQ(r.triangulated, 0);
  EXPECT_EQ(r.degenerate_skipped, 0);
  EXPECT_EQ(r.boundary_edges, 0);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  const MeshCheck c = checkRoomMesh(read);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.non_manifold_edges, 0);
  EXPECT_EQ(c.eulerCharacteristic(), 2);
}

TEST(MeshImport, ObjWrittenByWriteRoomMeshReadsBack) {
  const RoomMesh room = smallRoom();
  const fs::path file = test::outputDir() / "room.obj";
  ASSERT_TRUE(writeRoomMesh(room, file));
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  expectSameRoom(*read, room, report);
  // Kd is the display colour, kept as written.
  for (size_t i = 0; i < room.materials.size(); ++i) {
    EXPECT_EQ(read->materials[i].display_colour, room.materials[i].display_colour);
  }
  for (const auto f : read->mesh.faces()) EXPECT_EQ(read->mesh.property(read->primitive, f), -1);
  test::reportMeasured("import_obj_faces", static_cast<double>(read->mesh.n_faces()));
}

TEST(MeshImport, PlyWrittenByWriteRoomMeshReadsBackWithPrimitives) {
  const RoomMesh room = smallRoom();
  const fs::path file = test::outputDir() / "room.ply";
  ASSERT_TRUE(writeRoomMesh(room, file));
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  expectSameRoom(*read, room, report);
  auto fa = read->mesh.faces().begin();
  for (const auto f : room.mesh.faces()) {
    EXPECT_EQ(read->mesh.property(read->primitive, *fa), room.mesh.property(room.primitive, f));
    ++fa;
  }
}

TEST(MeshImport, AsciiPlyWithFloatsAndNoMaterialsIsOneDefaultGroup) {
  const fs::path file = test::outputDir() / "quad.ply";
  test::writeBytes(file,
                   "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float "
                   "y\nproperty float z\nelement face 1\nproperty list uchar uint "
                   "vertex_indices\nend_header\n0 0 0\n2 0 0\n2 1 0\n0 1 0\n4 0 1 2 3\n");
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->materials.size(), 1u);
  EXPECT_EQ(read->materials[0].name, "default");
  EXPECT_EQ(read->mesh.n_faces(), 1u);
  EXPECT_NEAR(totalArea(*read), 2.0, 1e-12);
  EXPECT_EQ(report.boundary_edges, 4);
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_NE(report.warnings.back().find("the mesh is not closed: 4 open edges"), std::string::npos)
      << report.warnings.back();
}

// A unit cube, faces outwards, as OBJ text with the given group lines before each pair of
// faces.
std::string cubeObj(const std::string& group_a, const std::string& group_b) {
  return "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n" + group_a +
         "\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n" + group_b + "\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
}

TEST(MeshImport, ObjGroupsWithoutMaterialsBecomeMaterialGroups) {
  const fs::path file = test::outputDir() / "cube.obj";
  test::writeBytes(file, cubeObj("g bottom_and_top", "o sides"));
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->materials.size(), 2u);
  EXPECT_EQ(read->materials[0].name, "bottom_and_top");
  EXPECT_EQ(read->materials[1].name, "sides");
  const auto area = areaByMaterial(*read);
  EXPECT_NEAR(area.at("bottom_and_top"), 3.0, 1e-12);
  EXPECT_NEAR(area.at("sides"), 3.0, 1e-12);
  EXPECT_EQ(report.boundary_edges, 0);
  EXPECT_EQ(checkRoomMesh(*read).eulerCharacteristic(), 2);
  for (const auto f : read->mesh.faces()) {
    OpenMesh::Vec3d c(0, 0, 0);
    for (const auto v : read->mesh.fv_range(f)) c += read->mesh.point(v) / 4.0;
    EXPECT_GT(OpenMesh::dot(read->mesh.normal(f), c - OpenMesh::Vec3d(0.5, 0.5, 0.5)), 0.0);
  }

  // Flipped: every normal points in (towards the centre), the area is the same.
  MeshImportOptions flip;
  flip.flip_faces = true;
  read = importRoomMesh(file, flip);
  ASSERT_TRUE(read) << read.error().message;
  for (const auto f : read->mesh.faces()) {
    OpenMesh::Vec3d c(0, 0, 0);
    for (const auto v : read->mesh.fv_range(f)) c += read->mesh.point(v) / 4.0;
    EXPECT_LT(OpenMesh::dot(read->mesh.normal(f), c - OpenMesh::Vec3d(0.5, 0.5, 0.5)), 0.0);
  }
  EXPECT_NEAR(totalArea(*read), 6.0, 1e-12);

  // No groups at all: one "default" group.
  test::writeBytes(file, cubeObj("", ""));
  read = importRoomMesh(file);
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->materials.size(), 1u);
  EXPECT_EQ(read->materials[0].name, "default");
}

TEST(MeshImport, ScaleRotationAndOffsetAreApplied) {
  const fs::path file = test::outputDir() / "cube_cm.obj";
  test::writeBytes(file, cubeObj("g a", "g b"));
  MeshImportOptions options;
  options.metres_per_unit = 0.01;  // centimetres
  options.world_from_mesh = synthetic::rotationZ(30.0) * synthetic::rotationX(20.0);
  options.offset_m = {1.0, 2.0, 3.0};
  ASSERT_TRUE(options.check());
  Expected<RoomMesh> read = importRoomMesh(file, options);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_NEAR(totalArea(*read), 6.0 * 1e-4, 1e-15);
  // The vertex at (1, 1, 1) cm.
  const glm::dvec3 expected = options.world_from_mesh * glm::dvec3(0.01) + options.offset_m;
  double nearest = 1e9;
  for (const auto v : read->mesh.vertices()) {
    const OpenMesh::Vec3d& p = read->mesh.point(v);
    nearest =
        std::min(nearest, std::hypot(p[0] - expected.x, p[1] - expected.y, p[2] - expected.z));
  }
  EXPECT_LT(nearest, 1e-15);

  MeshImportOptions bad;
  bad.metres_per_unit = 0.0;
  EXPECT_FALSE(bad.check());
  bad = {};
  bad.world_from_mesh = glm::dmat3(-1.0);  // a mirror, not a rotation
  EXPECT_FALSE(bad.check());
  bad = {};
  bad.offset_m.x = std::nan("");
  EXPECT_FALSE(bad.check());
  EXPECT_THROW((void)importRoomMesh(file, bad), PreconditionError);
}

TEST(MeshImport, NonConvexPolygonIsTriangulatedWithItsArea) {
  const fs::path file = test::outputDir() / "l_shape.obj";
  // An L: 2 x 2 less a 1 x 1 corner, area 3; then a non-planar quad (a bent square).
  test::writeBytes(file,
                   "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
                   "v 5 0 0\nv 6 0 0\nv 6 1 0.5\nv 5 1 0\n"
                   "f 1 2 3 4 5 6\nf 7 8 9 10\n");
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(report.faces_read, 2);
  EXPECT_EQ(report.triangulated, 2);
  EXPECT_EQ(read->mesh.n_faces(), 4u + 2u);
  double l_area = 0.0;
  for (const auto f : read->mesh.faces()) {
    EXPECT_EQ(read->mesh.valence(f), 3u);
    bool in_l = true;
    for (const auto v : read->mesh.fv_range(f)) in_l = in_l && read->mesh.point(v)[0] <= 2.0;
    if (in_l) {
      l_area += faceArea(read->mesh, f);
      EXPECT_NEAR(read->mesh.normal(f)[2], 1.0, 1e-12);
    }
  }
  EXPECT_NEAR(l_area, 3.0, 1e-12);
}

TEST(MeshImport, DegenerateAndNonManifoldFacesAreWarnedNotFatal) {
  const fs::path file = test::outputDir() / "odd.obj";
  // Three triangles on one edge (1-2): the third cannot share it; a face with a repeated
  // corner and a collinear one are degenerate.
  test::writeBytes(file,
                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 2 0 0\n"
                   "f 1 2 3\nf 2 1 4\nf 1 2 5\nf 1 1 2\nf 1 2 6\n");
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(report.faces_read, 5);
  EXPECT_EQ(report.degenerate_skipped, 2);
  EXPECT_EQ(read->mesh.n_faces(), 3u);
  std::string all;
  for (const std::string& w : report.warnings) all += w + "\n";
  EXPECT_NE(all.find("non-manifold"), std::string::npos) << all;
  EXPECT_NE(all.find("line 9"), std::string::npos) << all;  // the first non-manifold face
  EXPECT_NE(all.find("2 degenerate faces skipped (the first at line 10)"), std::string::npos)
      << all;
  EXPECT_NE(all.find("not closed"), std::string::npos) << all;
}

// A box-shaped cupboard flush in a corner of a closed room shell, its back faces sharing the
// corner's vertices: OpenMesh refuses them as non-manifold, and the fallback that adds them on
// vertices of their own read a point through a reference that add_vertex invalidated (a
// heap-use-after-free under AddressSanitizer, issue 9). It is also a fuzz regression input.
TEST(MeshImport, CupboardFlushInACornerIsImportedOnVerticesOfItsOwn) {
  const fs::path file = fs::path(RELUME_FIXTURES) / "../fuzz/regressions/obj/corner-cupboard.obj";
  MeshImportReport report;
  Expected<RoomMesh> read = importRoomMesh(file, {}, &report);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(report.faces_read, 11);
  EXPECT_EQ(read->mesh.n_faces(), 11u);
  std::string all;
  for (const std::string& w : report.warnings) all += w + "\n";
  EXPECT_NE(all.find("non-manifold"), std::string::npos) << all;
  // Every face kept its area: the room's and the cupboard's faces, 4 x 3 x 2.5 and 1 x 1 x 2.
  const double shell = 2 * 4 * 3 + 2 * (4 + 3) * 2.5, cupboard = 4 * 1 * 2 + 1;
  EXPECT_NEAR(totalArea(*read), shell + cupboard, 1e-9);
}

void expectError(const fs::path& file, const std::string& bytes, const std::string& expected) {
  if (!bytes.empty() || !expected.empty()) test::writeBytes(file, bytes);
  Expected<RoomMesh> read = importRoomMesh(file);
  ASSERT_FALSE(read) << file;
  EXPECT_NE(read.error().message.find(file.string()), std::string::npos) << read.error().message;
  EXPECT_NE(read.error().message.find(expected), std::string::npos) << read.error().message;
}

TEST(MeshImport, MalformedFilesAreClearErrors) {
  const fs::path dir = test::outputDir();
  expectError(dir / "missing.obj", "", "");
  EXPECT_NE(importRoomMesh(dir / "missing.obj").error().message.find("no such file"),
            std::string::npos);
  expectError(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n# a comment\nf 1 2 9\n",
              "line 5: face vertex index 9 out of range");
  expectError(dir / "negative.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n",
              "line 3: face vertex index -3 out of range");
  expectError(dir / "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "line 4: bad face");
  expectError(dir / "badv.obj", "v 0 0 0\nv 1 zero 0\n", "line 2: expected a vertex");
  expectError(dir / "garbage.obj", "hello world\nthis is not a mesh\n",
              "line 1: not an OBJ statement ('hello')");
  expectError(dir / "empty.obj", "", "empty file");
  test::writeBytes(dir / "empty.ply", "");
  expectError(dir / "empty.ply", "", "empty file");
  expectError(dir / "novertices.obj", "# nothing\n", "no faces");
  expectError(dir / "room.stl", "solid x\n", "unsupported mesh format '.stl'");
  expectError(dir / "garbage.ply", "\x01\x02garbage", "not a PLY file");
  expectError(dir / "noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "no end_header");

  // A binary PLY cut short: the message names the file and the element that ended early.
  const RoomMesh room = smallRoom();
  const fs::path whole = dir / "whole.ply";
  ASSERT_TRUE(writeRoomMesh(room, whole));
  const std::string bytes = test::readBytes(whole);
  expectError(dir / "truncated.ply", bytes.substr(0, bytes.size() - 10),
              "the data ended early (or is not a number) in face");
  const size_t header = bytes.find("end_header\n") + 11;
  expectError(dir / "truncated_vertices.ply", bytes.substr(0, header + 20),
              "ended early (or is not a number) in vertex 0");
  // An index out of range names the face.
  expectError(dir / "range.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double "
              "y\nproperty double z\nelement face 1\nproperty list uchar int "
              "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
              "face 0: vertex index 3 out of range");
  // Numbers that parse but are no room (issue 9): each names the face that uses the point.
  expectError(dir / "huge.obj", "v 0 0 0\nv 1e308 0 0\nv 0 1 0\nf 1 2 3\n",
              "line 4: a vertex at (1e+308, 0, 0) m is more than 100 km from the origin");
  expectError(dir / "overflow.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n",
              "line 2: expected a vertex of 3 finite numbers");
  expectError(dir / "lightyear.obj", "v 0 0 0\nv 9.46e15 0 0\nv 0 9.46e15 0\nf 1 2 3\n",
              "line 4: a vertex at (9.46e+15, 0, 0) m is more than 100 km");
  const std::string ply_header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "property int material\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  expectError(dir / "material.ply", ply_header + "3 0 1 2 1e308\n",
              "face 0: material 1e+308 is not an id (a whole number from -1 to 1048576)");
  expectError(dir / "fraction.ply", ply_header + "3 0 1 2 0.5\n",
              "face 0: material 0.5 is not an id");
  // A finite point that the import's scale takes past the largest double.
  MeshImportOptions scaled;
  scaled.metres_per_unit = 1e10;
  test::writeBytes(dir / "overflowing.obj", "v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n");
  Expected<RoomMesh> overflowing = importRoomMesh(dir / "overflowing.obj", scaled);
  ASSERT_FALSE(overflowing);
  EXPECT_NE(overflowing.error().message.find("line 4: a vertex at (inf, "), std::string::npos)
      << overflowing.error().message;
  EXPECT_NE(overflowing.error().message.find("m is not finite"), std::string::npos)
      << overflowing.error().message;
  // A point no face uses may be anything: it never reaches the mesh.
  test::writeBytes(dir / "unused.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1e300 0 0\nf 1 2 3\n");
  EXPECT_TRUE(importRoomMesh(dir / "unused.obj"));
  // A degenerate-only file has no mesh.
  expectError(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "no faces with an area");
}

}  // namespace
}  // namespace relume
