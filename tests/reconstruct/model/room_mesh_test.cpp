// The room mesh (reconstruct/model/room_mesh.h) from hand-made solved rooms: a closed room is a
// closed 2-manifold of genus 0 with no T-junctions, the shell faces the probe and the boxes face
// out, hidden faces are gone (the area is the analytic visible area), ids and materials are right;
// an open room is open only on its open side; OBJ and PLY files read back with the same content.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include "reconstruct/model/room_mesh.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reconstruct/scene/synthetic_room.h"
#include "support/solved_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using test::faceArea;

// Ids of the test room.
enum : int {
  kFloorId = 1,
  kCeilingId = 2,
  kWestId = 3,   // x = -2
  kEastId = 4,   // x = 2.5
  kSouthId = 5,  // y = -3
  kNorthId = 6,  // y = 2
  kDoorId = 7,   // on the north wall
  kBoxAId = 8,   // on the floor, snapped to the east wall
  kBoxBId = 9,   // on box A
  kRugId = 10,   // on the floor
};
constexpr double kProbeHeight = 1.5, kCeiling = 2.6;
constexpr double kX0 = -2.0, kX1 = 2.5, kY0 = -3.0, kY1 = 2.0;

struct TestRoom {
  RoomSolution solution;
  std::vector<Primitive> primitives;
  std::vector<MaterialGroup> materials = {{"floor", {1, 0, 0}},     {"ceiling", {0, 1, 0}},
                                          {"walls", {0, 0, 1}},     {"door", {1, 1, 0}},
                                          {"furniture", {0, 1, 1}}, {"rug mat", {1, 0, 1}}};

  void add(int id, PrimitiveKind kind, int material, glm::dvec3 lo, glm::dvec3 hi,
           SupportRef support = {}, Axis axis = Axis::kX, double offset = 0.0) {
    test::addSolvedPrimitive(&solution, &primitives, id, kind, material, lo, hi, support, axis,
                             offset);
  }
  void remove(int id) {
    std::erase_if(primitives, [&](const Primitive& p) { return p.id == id; });
    std::erase_if(solution.primitives, [&](const SolvedPrimitive& p) { return p.id == id; });
  }
};

TestRoom closedRoom() {
  TestRoom r;
  r.solution.probe_height.metres = kProbeHeight;
  using K = PrimitiveKind;
  using S = SupportRef::Kind;
  r.add(kFloorId, K::kFloor, 0, {kX0, kY0, 0}, {kX1, kY1, 0});
  r.add(kCeilingId, K::kCeiling, 1, {kX0, kY0, kCeiling}, {kX1, kY1, kCeiling}, {}, Axis::kX,
        kCeiling);
  r.add(kWestId, K::kWall, 2, {kX0, kY0, 0}, {kX0, kY1, kCeiling}, {}, Axis::kX, kX0);
  r.add(kEastId, K::kWall, 2, {kX1, kY0, 0}, {kX1, kY1, kCeiling}, {}, Axis::kX, kX1);
  r.add(kSouthId, K::kWall, 2, {kX0, kY0, 0}, {kX1, kY0, kCeiling}, {}, Axis::kY, kY0);
  r.add(kNorthId, K::kWall, 2, {kX0, kY1, 0}, {kX1, kY1, kCeiling}, {}, Axis::kY, kY1);
  r.add(kDoorId, K::kRectangle, 3, {-1.0, kY1, 0.0}, {-0.1, kY1, 2.0}, {S::kWall, kNorthId});
  // A snapped box side carries the wall's offset; a few ulps off still counts as flush.
  r.add(kBoxAId, K::kBox, 4, {1.5, -1.0, 1e-15}, {std::nextafter(kX1, 0.0), 0.5, 0.6},
        {S::kFloor, -1});
  r.add(kBoxBId, K::kBox, 4, {1.8, -0.8, 0.6}, {2.3, 0.0, 1.0}, {S::kBoxTop, kBoxAId});
  r.add(kRugId, K::kRectangle, 5, {-1.0, -1.0, 0.0}, {0.5, 1.0, 0.0}, {S::kFloor, -1});
  return r;
}

OpenMesh::Vec3d centroid(const RoomPolyMesh& mesh, RoomPolyMesh::FaceHandle f) {
  OpenMesh::Vec3d c(0, 0, 0);
  int n = 0;
  for (const auto v : mesh.fv_range(f)) c += mesh.point(v), ++n;
  return c / n;
}

std::map<int, double> areaByPrimitive(const RoomMesh& room) {
  std::map<int, double> area;
  for (const auto f : room.mesh.faces()) {
    area[room.mesh.property(room.primitive, f)] += faceArea(room.mesh, f);
  }
  return area;
}

// Every structural property a clean mesh has, except boundary edges (asserted by the caller).
void expectClean(const MeshCheck& c) {
  EXPECT_EQ(c.non_manifold_edges, 0);
  EXPECT_EQ(c.non_manifold_vertices, 0);
  EXPECT_EQ(c.t_junctions, 0);
  EXPECT_EQ(c.non_convex_faces, 0);
  EXPECT_EQ(c.bad_normals, 0);
  EXPECT_EQ(c.degenerate_edges, 0);
  EXPECT_LE(c.max_planarity_error_m, 1e-12);
}

TEST(RoomMesh, ClosedRoomIsAClosedManifoldWithTheVisibleAreaOnly) {
  const TestRoom r = closedRoom();
  Expected<RoomMesh> built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  const RoomMesh& room = *built;
  EXPECT_TRUE(room.warnings.empty()) << room.warnings.front();
  const MeshCheck c = checkRoomMesh(room);
  expectClean(c);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.eulerCharacteristic(), 2);  // a sphere: the boundary of the room's air

  // Analytic areas. Room 4.5 x 5 x 2.6; box A 1.0 x 1.5 x 0.6 against the east wall; box B
  // 0.5 x 0.8 x 0.4 on A.
  const double shell = 2 * 4.5 * 5.0 + 2 * 4.5 * kCeiling + 2 * 5.0 * kCeiling;
  const double a_visible = (1.5 - 0.4) + 0.9 + 2 * 0.6;  // top less B's footprint, 3 sides
  const double b_visible = 0.4 + 2 * 0.8 * 0.4 + 2 * 0.5 * 0.4;
  const double visible =
      shell - 1.5 /*floor under A*/ - 0.9 /*wall behind A*/ + a_visible + b_visible;
  EXPECT_NEAR(c.area_m2, visible, 1e-9);
  // Left out: the floor under A and A's bottom, A's side and the wall behind it, A's top under B
  // and B's bottom.
  EXPECT_NEAR(room.omitted_area_m2, 2 * 1.5 + 2 * 0.9 + 2 * 0.4, 1e-9);
  test::reportMeasured("closed_room_faces", c.faces);
  test::reportMeasured("closed_room_vertices", c.vertices);

  const std::map<int, double> area = areaByPrimitive(room);
  EXPECT_NEAR(area.at(kDoorId), 0.9 * 2.0, 1e-9);
  EXPECT_NEAR(area.at(kRugId), 1.5 * 2.0, 1e-9);
  EXPECT_NEAR(area.at(kFloorId), 4.5 * 5.0 - 1.5 - 3.0, 1e-9);
  EXPECT_NEAR(area.at(kNorthId), 4.5 * kCeiling - 1.8, 1e-9);
  EXPECT_NEAR(area.at(kEastId), 5.0 * kCeiling - 0.9, 1e-9);
  EXPECT_NEAR(area.at(kWestId), 5.0 * kCeiling, 1e-9);
  EXPECT_NEAR(area.at(kCeilingId), 4.5 * 5.0, 1e-9);
  EXPECT_NEAR(area.at(kBoxAId), a_visible, 1e-9);
  EXPECT_NEAR(area.at(kBoxBId), b_visible, 1e-9);

  // Orientation and properties of every face.
  const OpenMesh::Vec3d probe(0, 0, kProbeHeight);
  const std::map<int, OpenMesh::Vec3d> box_centre = {{kBoxAId, {2.0, -0.25, 0.3}},
                                                     {kBoxBId, {2.05, -0.4, 0.8}}};
  std::map<int, int> material_of;
  for (const Primitive& p : r.primitives) material_of[p.id] = p.material;
  int box_faces = 0;
  for (const auto f : room.mesh.faces()) {
    const int id = room.mesh.property(room.primitive, f);
    ASSERT_TRUE(material_of.count(id)) << id;
    EXPECT_EQ(room.mesh.property(room.material, f), material_of[id]) << "primitive " << id;
    EXPECT_EQ(room.mesh.valence(f), 4u);
    const OpenMesh::Vec3d n = room.mesh.normal(f);
    const OpenMesh::Vec3d mid = centroid(room.mesh, f);
    if (box_centre.count(id)) {
      EXPECT_GT(OpenMesh::dot(n, mid - box_centre.at(id)), 0.0) << "box face faces in: " << id;
      EXPECT_GT(n[2], -0.5) << "a box bottom was kept";
      ++box_faces;
    } else {
      EXPECT_GT(OpenMesh::dot(n, probe - mid), 0.0) << "shell face faces away: " << id;
    }
    // The face behind A's flush side is gone: nothing of the east wall inside A's side.
    if (id == kEastId) {
      EXPECT_FALSE(mid[1] > -1.0 && mid[1] < 0.5 && mid[2] < 0.6) << "wall behind box A kept";
    }
  }
  EXPECT_GT(box_faces, 0);
}

TEST(RoomMesh, OpenRoomIsOpenOnlyOnItsOpenSide) {
  TestRoom r = closedRoom();
  r.remove(kNorthId);
  r.remove(kDoorId);
  Expected<RoomMesh> built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  const RoomMesh& room = *built;
  const MeshCheck c = checkRoomMesh(room);
  expectClean(c);
  EXPECT_GT(c.boundary_edges, 0);
  // The floor and the ceiling reach the farthest thing on that side (the side walls' extent,
  // y = 2) plus the margin.
  const double open_y = kY1 + kOpenSideMarginM;
  double boundary_length = 0.0;
  for (const auto e : room.mesh.edges()) {
    if (!room.mesh.is_boundary(e)) continue;
    const auto h = room.mesh.halfedge_handle(e, 0);
    const OpenMesh::Vec3d a = room.mesh.point(room.mesh.from_vertex_handle(h));
    const OpenMesh::Vec3d b = room.mesh.point(room.mesh.to_vertex_handle(h));
    EXPECT_EQ(a[1], open_y) << a;
    EXPECT_EQ(b[1], open_y) << b;
    boundary_length += (a - b).norm();
  }
  // One loop round the open side: floor and ceiling edges (4.5 m each) and the two side walls'
  // ends (2.6 m each).
  EXPECT_NEAR(boundary_length, 2 * 4.5 + 2 * kCeiling, 1e-9);
  EXPECT_EQ(c.eulerCharacteristic(), 1);  // a disc
  const double shell = 2 * 4.5 * (open_y - kY0) + 2 * (open_y - kY0) * kCeiling + 4.5 * kCeiling;
  EXPECT_NEAR(c.area_m2, shell - 1.5 - 0.9 + 3.2 + 1.44, 1e-9);

  // Without walls or a ceiling at all: a floor with a margin round everything, open all round.
  TestRoom bare;
  bare.solution.probe_height.metres = kProbeHeight;
  bare.add(kFloorId, PrimitiveKind::kFloor, 0, {0, 0, 0}, {0, 0, 0});
  bare.add(kBoxAId, PrimitiveKind::kBox, 4, {1.0, 1.0, 0.0}, {2.0, 1.5, 0.5},
           {SupportRef::Kind::kFloor, -1});
  built = buildRoomMesh(bare.solution, bare.primitives, bare.materials);
  ASSERT_TRUE(built) << built.error().message;
  const MeshCheck b = checkRoomMesh(*built);
  expectClean(b);
  const double floor_area = (2.0 + 2 * kOpenSideMarginM) * (1.5 + 2 * kOpenSideMarginM);
  EXPECT_NEAR(b.area_m2, floor_area - 0.5 + 0.5 + 2 * 0.5 * 0.5 + 2 * 1.0 * 0.5, 1e-9);
  EXPECT_EQ(b.eulerCharacteristic(), 1);
}

TEST(RoomMesh, HardCasesStayManifold) {
  // A box in a corner (two flush sides), two boxes side by side touching (the shared sides
  // hide each other), a box on the floor in the open, a zero-size box (left out with a warning)
  // and a picture on a box's top.
  TestRoom r = closedRoom();
  r.remove(kBoxBId);
  using S = SupportRef::Kind;
  r.add(20, PrimitiveKind::kBox, 4, {kX0, kY0, 0.0}, {-1.0, -2.0, 0.8}, {S::kFloor, -1});
  r.add(21, PrimitiveKind::kBox, 4, {-1.0, kY0, 0.0}, {-0.5, -2.5, 0.4}, {S::kFloor, -1});
  r.add(22, PrimitiveKind::kBox, 4, {0.0, 0.0, 0.0}, {0.3, 0.3, 0.0}, {S::kFloor, -1});
  r.add(23, PrimitiveKind::kRectangle, 3, {1.6, -0.5, 0.6}, {2.0, 0.0, 0.6}, {S::kBoxTop, kBoxAId});
  // A chest against the north wall, in front of part of the door: what it hides of the door
  // is left out like the wall behind it.
  r.add(24, PrimitiveKind::kBox, 4, {-0.5, 1.6, 0.0}, {0.3, kY1, 0.5}, {S::kFloor, -1});
  Expected<RoomMesh> built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  ASSERT_EQ(built->warnings.size(), 1u);
  EXPECT_NE(built->warnings[0].find("primitive 22"), std::string::npos) << built->warnings[0];
  const MeshCheck c = checkRoomMesh(*built);
  expectClean(c);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.eulerCharacteristic(), 2);
  const std::map<int, double> area = areaByPrimitive(*built);
  // Box 20: top 1 x 1 less nothing, sides x = -1 (1 x 0.8, less 0.5 x 0.4 behind box 21) and
  // y = -2 (1 x 0.8); the two others are on walls.
  EXPECT_NEAR(area.at(20), 1.0 + (0.8 - 0.2) + 0.8, 1e-9);
  // Box 21: top 0.25, sides x = -0.5 (0.5 x 0.4), y = -2.5 (0.5 x 0.4); x = -1 against box 20.
  EXPECT_NEAR(area.at(21), 0.25 + 0.2 + 0.2, 1e-9);
  EXPECT_NEAR(area.at(23), 0.4 * 0.5, 1e-9);
  EXPECT_NEAR(area.at(kBoxAId), 1.5 - 0.2 + 0.9 + 1.2, 1e-9);
  EXPECT_NEAR(area.at(24), 0.32 + 2 * 0.4 * 0.5 + 0.8 * 0.5, 1e-9);
  EXPECT_NEAR(area.at(kDoorId), 1.8 - 0.4 * 0.5, 1e-9);
  EXPECT_NEAR(area.at(kNorthId), 4.5 * kCeiling - 1.8 - (0.8 * 0.5 - 0.4 * 0.5), 1e-9);
}

TEST(RoomMesh, OverlappingAndOversizedBoxesMeshAsTheirUnionInsideTheRoom) {
  // Two boxes that interpenetrate (a 1 m cube and a 1 x 1 x 0.5 m box overlapping it by
  // 0.5 x 0.5 x 0.5 m) mesh as their union; a cabinet in a corner picked 0.1 m taller than the
  // room is cut at the ceiling, with a warning.
  TestRoom r = closedRoom();
  r.remove(kBoxBId);
  using S = SupportRef::Kind;
  r.add(40, PrimitiveKind::kBox, 4, {-1.5, -2.0, 0.0}, {-0.5, -1.0, 1.0}, {S::kFloor, -1});
  r.add(41, PrimitiveKind::kBox, 4, {-1.0, -1.5, 0.0}, {0.0, -0.5, 0.5}, {S::kFloor, -1});
  r.add(42, PrimitiveKind::kBox, 4, {kX0, 1.5, 0.0}, {-1.6, kY1, kCeiling + 0.1}, {S::kFloor, -1});
  Expected<RoomMesh> built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  ASSERT_EQ(built->warnings.size(), 1u);
  EXPECT_NE(built->warnings[0].find("primitive 42: reaches 0.100 m outside the room"),
            std::string::npos)
      << built->warnings[0];
  const MeshCheck c = checkRoomMesh(*built);
  expectClean(c);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.eulerCharacteristic(), 2);
  const std::map<int, double> area = areaByPrimitive(*built);
  // Box 40: top 1, sides 1 + 1 + two sides less the 0.5 x 0.5 inside box 41.
  EXPECT_NEAR(area.at(40), 1.0 + 2 * 1.0 + 2 * 0.75, 1e-9);
  // Box 41: top less what is inside 40, two whole sides, two halves.
  EXPECT_NEAR(area.at(41), 0.75 + 2 * 0.5 + 2 * 0.25, 1e-9);
  // Box 42: the two sides facing the room, floor to ceiling.
  EXPECT_NEAR(area.at(42), (0.4 + 0.5) * kCeiling, 1e-9);
  EXPECT_NEAR(area.at(kRugId), 3.0 - 0.5, 1e-9);  // less what box 41 stands on
  const double shell = 2 * 4.5 * 5.0 + 2 * 4.5 * kCeiling + 2 * 5.0 * kCeiling;
  const double box_a = 1.5 + 0.9 + 1.2;
  EXPECT_NEAR(c.area_m2,
              shell - 1.5 - 0.9 + box_a               // box A against the east wall
                  - 1.75 + area.at(40) + area.at(41)  // the union's footprint
                  - 0.2 - 0.2 - 0.5 * kCeiling - 0.4 * kCeiling + area.at(42),  // the cabinet
              1e-9);
}

TEST(RoomMesh, SampleHotelRoomMeshIsClosed) {
  // The bundled sample (samples/projects/hotel-room.relume.json, real picks): its bed overlaps
  // the cabinet's footprint by a few centimetres and the cabinet is picked 1 cm taller than the
  // room; the mesh is still a closed 2-manifold with no T-junctions.
  Expected<Project> project = loadProject(test::samplePath("projects/hotel-room.relume.json"));
  ASSERT_TRUE(project) << project.error().message;
  Expected<RoomSolution> solution = solveRoom(project->roomInputs());
  ASSERT_TRUE(solution) << solution.error().message;
  Expected<RoomMesh> built = buildRoomMesh(*solution, project->primitives, project->materials);
  ASSERT_TRUE(built) << built.error().message;
  const MeshCheck c = checkRoomMesh(*built);
  expectClean(c);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.eulerCharacteristic(), 2);
  test::reportMeasured("sample_room_faces", c.faces);
  test::reportMeasured("sample_room_area_m2", c.area_m2);
}

TEST(RoomMesh, CheckReportsBoxesTouchingAlongAnEdgeOnly) {
  // Two boxes meeting along one vertical edge: four faces on that edge, which no 2-manifold
  // holds. The mesh keeps every face (with a warning) and the check says where it is broken.
  TestRoom r;
  r.solution.probe_height.metres = kProbeHeight;
  using S = SupportRef::Kind;
  r.add(kFloorId, PrimitiveKind::kFloor, 0, {0, 0, 0}, {0, 0, 0});
  r.add(30, PrimitiveKind::kBox, 4, {0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, {S::kFloor, -1});
  r.add(31, PrimitiveKind::kBox, 4, {1.0, 1.0, 0.0}, {2.0, 2.0, 1.0}, {S::kFloor, -1});
  Expected<RoomMesh> built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  ASSERT_EQ(built->warnings.size(), 1u);
  EXPECT_NE(built->warnings[0].find("non-manifold"), std::string::npos);
  const MeshCheck c = checkRoomMesh(*built);
  EXPECT_GT(c.non_manifold_edges + c.non_manifold_vertices, 0);
  // Nothing is lost: the floor less two footprints, and both boxes' five faces.
  const double floor_area = (2.0 + 2 * kOpenSideMarginM) * (2.0 + 2 * kOpenSideMarginM);
  EXPECT_NEAR(c.area_m2, floor_area - 2.0 + 2 * 5.0, 1e-9);
}

TEST(RoomMesh, SolvedSyntheticRoomIsClosedWithItsAnalyticArea) {
  // The solve's synthetic room (reconstruct/scene/synthetic_room.h), solved from exact picks: 4.2
  // x 3.6 x 2.6 m, a bed against the wall y = 2.2, a table with a crate on it, a door and a
  // picture.
  const Project project = synthetic::syntheticProject({});
  Expected<RoomSolution> solution = solveRoom(project.roomInputs());
  ASSERT_TRUE(solution) << solution.error().message;
  Expected<RoomMesh> built = buildRoomMesh(*solution, project.primitives, project.materials);
  ASSERT_TRUE(built) << built.error().message;
  EXPECT_TRUE(built->warnings.empty());
  const MeshCheck c = checkRoomMesh(*built);
  expectClean(c);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.eulerCharacteristic(), 2);
  const double shell = 2 * 4.2 * 3.6 + 2 * (4.2 + 3.6) * 2.6;
  const double bed = 3.2 + 2 * 2.0 * 0.55 + 1.6 * 0.55;  // top, ends, front (back on the wall)
  const double table = (0.63 - 0.12) + 2 * (0.9 + 0.7) * 0.75;
  const double crate = 0.12 + 2 * (0.4 + 0.3) * 0.3;
  const double hidden = 3.2 + 0.63 + 1.6 * 0.55;  // floor under the bed, the table; wall
  // Exact picks: the solved room equals the truth to rounding, far below 1e-6 m^2.
  EXPECT_NEAR(c.area_m2, shell - hidden + bed + table + crate, 1e-6);
  const std::map<int, double> area = areaByPrimitive(*built);
  EXPECT_NEAR(area.at(20), 0.9 * 2.0, 1e-6);  // the door
  EXPECT_NEAR(area.at(21), 1.0 * 0.7, 1e-6);  // the picture
  test::reportMeasured("synthetic_room_faces", c.faces);
}

TEST(RoomMesh, BadInputIsAnError) {
  TestRoom r = closedRoom();
  std::vector<Primitive> missing = r.primitives;
  missing.pop_back();  // the rug
  Expected<RoomMesh> built = buildRoomMesh(r.solution, missing, r.materials);
  ASSERT_FALSE(built);
  EXPECT_NE(built.error().message.find("primitive 10 is not in the project"), std::string::npos)
      << built.error().message;
  std::vector<Primitive> bad_material = r.primitives;
  bad_material[0].material = 6;
  built = buildRoomMesh(r.solution, bad_material, r.materials);
  ASSERT_FALSE(built);
  EXPECT_NE(built.error().message.find("primitive 1: material 6 does not exist"), std::string::npos)
      << built.error().message;

  // A rectangle whose support is not in the solution is left out with a warning.
  r.remove(kNorthId);
  built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  ASSERT_EQ(built->warnings.size(), 1u);
  EXPECT_NE(built->warnings[0].find("primitive 7"), std::string::npos) << built->warnings[0];

  const Status status = writeRoomMesh(*built, test::outputDir() / "room.stl");
  EXPECT_FALSE(status);
  EXPECT_NE(status.message().find("unknown mesh format '.stl'"), std::string::npos);
}

template <class T>
T readLittleEndian(const std::string& bytes, size_t& at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));  // the test machines are little-endian
  at += sizeof(T);
  return value;
}

TEST(RoomMesh, ObjAndPlyReadBack) {
  const TestRoom r = closedRoom();
  Expected<RoomMesh> built = buildRoomMesh(r.solution, r.primitives, r.materials);
  ASSERT_TRUE(built) << built.error().message;
  const RoomMesh& room = *built;
  const fs::path dir = test::outputDir();

  // OBJ + MTL.
  ASSERT_TRUE(writeRoomMesh(room, dir / "room.obj"));
  ASSERT_TRUE(fs::exists(dir / "room.mtl"));
  const std::string obj = test::readBytes(dir / "room.obj");
  EXPECT_NE(obj.find("\nmtllib room.mtl\n"), std::string::npos);
  const std::string mtl = test::readBytes(dir / "room.mtl");
  EXPECT_NE(mtl.find("newmtl rug_mat\nKd 1 0 1\n"), std::string::npos) << mtl;
  int usemtl = 0, faces = 0, vertices = 0;
  std::map<std::string, int> faces_in;
  std::string current;
  std::istringstream lines(obj);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("usemtl ", 0) == 0) ++usemtl, current = line.substr(7);
    if (line.rfind("f ", 0) == 0) ++faces, ++faces_in[current];
    if (line.rfind("v ", 0) == 0) ++vertices;
  }
  EXPECT_EQ(usemtl, 6);  // every group has faces
  EXPECT_EQ(faces, static_cast<int>(room.mesh.n_faces()));
  EXPECT_EQ(vertices, static_cast<int>(room.mesh.n_vertices()));
  int door_faces = 0;
  for (const auto f : room.mesh.faces()) door_faces += room.mesh.property(room.material, f) == 3;
  EXPECT_EQ(faces_in["door"], door_faces);
  RoomPolyMesh from_obj;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(from_obj, (dir / "room.obj").string()));
  EXPECT_EQ(from_obj.n_vertices(), room.mesh.n_vertices());
  EXPECT_EQ(from_obj.n_faces(), room.mesh.n_faces());

  // PLY: OpenMesh reads the geometry; the face properties are parsed here.
  ASSERT_TRUE(writeRoomMesh(room, dir / "room.PLY"));
  RoomPolyMesh from_ply;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(from_ply, (dir / "room.PLY").string()));
  EXPECT_EQ(from_ply.n_vertices(), room.mesh.n_vertices());
  EXPECT_EQ(from_ply.n_faces(), room.mesh.n_faces());
  const std::string ply = test::readBytes(dir / "room.PLY");
  const size_t body = ply.find("end_header\n");
  ASSERT_NE(body, std::string::npos);
  const std::string header = ply.substr(0, body);
  EXPECT_NE(header.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(header.find("element vertex " + std::to_string(room.mesh.n_vertices()) + "\n"),
            std::string::npos);
  EXPECT_NE(header.find("property int material\nproperty int primitive\n"), std::string::npos);
  size_t at = body + 11;
  for (const auto v : room.mesh.vertices()) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(readLittleEndian<double>(ply, at), room.mesh.point(v)[k]);
    }
  }
  for (const auto f : room.mesh.faces()) {
    ASSERT_EQ(readLittleEndian<std::uint8_t>(ply, at), room.mesh.valence(f));
    for (const auto v : room.mesh.fv_range(f))
      ASSERT_EQ(readLittleEndian<std::int32_t>(ply, at), v.idx());
    EXPECT_EQ(readLittleEndian<std::int32_t>(ply, at), room.mesh.property(room.material, f));
    EXPECT_EQ(readLittleEndian<std::int32_t>(ply, at), room.mesh.property(room.primitive, f));
  }
  EXPECT_EQ(at, ply.size());
}

}  // namespace
}  // namespace relume
