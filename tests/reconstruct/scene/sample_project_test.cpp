// The bundled sample project (samples/projects/hotel-room.relume.json), modelled from real picks
// on the hotel-room probe (tools/sample_project/README.md): it loads, solves, fits its picks and
// gives a plausible room. The bounds are what a careful user's picks reach on this 1024x512
// probe (about 0.35 deg per probe pixel): the sample's measured figures are well inside them.
//
// Plausible ranges, all in metres, from the room as photographed (the scale is the assumed
// floor-to-ceiling height of 2.6 m): a hotel room 3.2-4.0 m from the desk wall to the headboard
// wall and 2.4-3.2 m from the entrance to the window, a probe 1.0-1.6 m above the floor, a door
// 0.6-0.95 m wide and 1.9-2.2 m high, a TV 0.8-1.3 m wide and 16:9 (to 5 %), a double bed 1.9-2.3 m
// long, 1.4-2.0 m wide and 0.4-0.8 m high, a desk 0.6-0.85 m high and 0.4-0.7 m deep, a tall
// cabinet up to the ceiling.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <glm/mat3x3.hpp>

#include "reconstruct/model/room_mesh.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/scene/project.h"
#include "support/test_support.h"

namespace relume {
namespace {

const std::filesystem::path kSample = "projects/hotel-room.relume.json";

// Bounds on the fit (degrees).
constexpr double kMaxRmsPickDeg = 0.3;
constexpr double kMaxPickDeg = 0.6;
constexpr double kMaxRmsLineDeg = 0.5;
constexpr double kMaxLineDeg = 1.0;

class SampleProjectTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<std::string> warnings;
    auto loaded = loadProject(test::samplePath(kSample.string()), &warnings);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    project_ = std::move(*loaded);
    auto solved = solveRoom(project_.roomInputs());
    ASSERT_TRUE(solved.ok()) << solved.error().message;
    solution_ = std::move(*solved);
  }

  const Primitive& primitive(const std::string& name) const {
    for (const Primitive& p : project_.primitives)
      if (p.name == name) return p;
    throw std::runtime_error("no primitive named " + name);
  }
  const SolvedPrimitive& solved(const std::string& name) const {
    const int id = primitive(name).id;
    for (const SolvedPrimitive& p : solution_.primitives)
      if (p.id == id) return p;
    throw std::runtime_error("primitive " + name + " was not placed");
  }

  Project project_;
  RoomSolution solution_;
};

TEST_F(SampleProjectTest, HoldsTheModelledRoom) {
  // The probe is the bundled one, referenced relative to the project.
  EXPECT_EQ(project_.probe.path.filename(), "interior.exr");
  EXPECT_TRUE(std::filesystem::exists(project_.probe.path)) << project_.probe.path;
  ASSERT_TRUE(project_.scale.has_value());
  EXPECT_EQ(project_.scale->kind, ScaleKind::kFloorToCeiling);
  int count[5] = {};
  for (const Primitive& p : project_.primitives) ++count[static_cast<int>(p.kind)];
  EXPECT_EQ(count[static_cast<int>(PrimitiveKind::kFloor)], 1);
  EXPECT_EQ(count[static_cast<int>(PrimitiveKind::kCeiling)], 1);
  EXPECT_EQ(count[static_cast<int>(PrimitiveKind::kWall)], 4);
  EXPECT_GE(count[static_cast<int>(PrimitiveKind::kRectangle)], 1);  // the door
  EXPECT_GE(count[static_cast<int>(PrimitiveKind::kBox)], 3);        // bed, desk, cabinet
  // At least two lines on every axis, so the calibration uses all three.
  int lines[3] = {};
  for (const ModelLine& l : project_.lines) ++lines[static_cast<int>(l.axis)];
  for (int k = 0; k < 3; ++k) EXPECT_GE(lines[k], 2) << axisName(static_cast<Axis>(k));
}

TEST_F(SampleProjectTest, SolvesEveryPrimitiveAndFitsThePicks) {
  EXPECT_EQ(solution_.primitives.size(), project_.primitives.size());
  for (const std::string& w : solution_.warnings) ADD_FAILURE() << "warning: " << w;
  test::reportMeasured("rms_pick_residual_deg", solution_.rms_pick_residual_deg);
  test::reportMeasured("rms_line_residual_deg", solution_.rms_line_residual_deg);
  test::reportMeasured("pick_sigma_deg", solution_.sigma_deg);
  EXPECT_LT(solution_.rms_pick_residual_deg, kMaxRmsPickDeg);
  EXPECT_LT(solution_.rms_line_residual_deg, kMaxRmsLineDeg);
  double worst_pick = 0.0;
  for (const PickResidual& r : solution_.picks) {
    worst_pick = std::max(worst_pick, r.residual_deg);
    EXPECT_FALSE(r.outlier) << "primitive " << r.primitive_id << " pick " << r.pick_index;
    EXPECT_LT(r.residual_deg, kMaxPickDeg)
        << "primitive " << r.primitive_id << " pick " << r.pick_index;
  }
  test::reportMeasured("max_pick_residual_deg", worst_pick);
  ASSERT_EQ(solution_.line_residual_deg.size(), project_.lines.size());
  double worst_line = 0.0;
  for (size_t i = 0; i < project_.lines.size(); ++i) {
    worst_line = std::max(worst_line, solution_.line_residual_deg[i]);
    EXPECT_LT(solution_.line_residual_deg[i], kMaxLineDeg) << "line " << project_.lines[i].id;
  }
  test::reportMeasured("max_line_residual_deg", worst_line);
  for (const LineReport& l : solution_.calibration.lines)
    EXPECT_FALSE(l.likely_misassigned) << "line index " << l.index;
  // The probe stood upright: the room's up axis within 3 degrees of the probe's.
  test::reportMeasured("tilt_deg", solution_.calibration.tilt_deg);
  EXPECT_LT(solution_.calibration.tilt_deg, 3.0);
}

TEST_F(SampleProjectTest, RoomDimensionsArePlausible) {
  const RoomDimensions& room = solution_.room;
  test::reportMeasured("room_width_m", room.width.metres);
  test::reportMeasured("room_width_sigma_m", room.width.sigma_m);
  test::reportMeasured("room_length_m", room.length.metres);
  test::reportMeasured("room_length_sigma_m", room.length.sigma_m);
  test::reportMeasured("room_height_m", room.height.metres);
  test::reportMeasured("room_height_sigma_m", room.height.sigma_m);
  test::reportMeasured("probe_height_m", solution_.probe_height.metres);
  test::reportMeasured("probe_height_sigma_m", solution_.probe_height.sigma_m);
  EXPECT_GT(room.width.metres, 3.2);
  EXPECT_LT(room.width.metres, 4.0);
  EXPECT_GT(room.length.metres, 2.4);
  EXPECT_LT(room.length.metres, 3.2);
  // The scale is the floor-to-ceiling height itself.
  EXPECT_NEAR(room.height.metres, project_.scale->metres, 1e-6);
  EXPECT_GT(solution_.probe_height.metres, 1.0);
  EXPECT_LT(solution_.probe_height.metres, 1.6);
  // Uncertainties are reported and small against the room: a few centimetres at most.
  for (const Dimension& d : {room.width, room.length, solution_.probe_height}) {
    EXPECT_GE(d.sigma_m, 0.0);
    EXPECT_LT(d.sigma_m, 0.05);
  }
}

// Reports the primitive's size along its axis k as `name` and checks it is plausible: strictly
// between lo and hi metres.
void expectSizeBetween(const SolvedPrimitive& p, int k, const std::string& name, double lo,
                       double hi) {
  test::reportMeasured(name, p.size[k].metres);
  EXPECT_GT(p.size[k].metres, lo) << name;
  EXPECT_LT(p.size[k].metres, hi) << name;
}

TEST_F(SampleProjectTest, FurnitureAndDoorArePlausible) {
  const SolvedPrimitive& door = solved("bathroom-door");
  expectSizeBetween(door, 0, "door_width_m", 0.6, 0.95);
  expectSizeBetween(door, 1, "door_height_m", 1.9, 2.2);

  // The TV's frame is a sharp rectangle: a 16:9 screen checks the calibration's angles and the
  // scale together (the assumed ceiling height makes it a usual 42-inch set).
  const SolvedPrimitive& tv = solved("tv");
  test::reportMeasured("tv_width_m", tv.size[0].metres);
  test::reportMeasured("tv_height_m", tv.size[1].metres);
  EXPECT_NEAR(tv.size[0].metres / tv.size[1].metres, 16.0 / 9.0, 0.05 * 16.0 / 9.0);
  EXPECT_GT(tv.size[0].metres, 0.8);
  EXPECT_LT(tv.size[0].metres, 1.3);

  const SolvedPrimitive& bed = solved("bed");
  expectSizeBetween(bed, 0, "bed_length_m", 1.9, 2.3);
  expectSizeBetween(bed, 1, "bed_width_m", 1.4, 2.0);
  expectSizeBetween(bed, 2, "bed_height_m", 0.4, 0.8);
  test::reportMeasured("bed_height_sigma_m", bed.size[2].sigma_m);

  const SolvedPrimitive& desk = solved("desk");
  expectSizeBetween(desk, 0, "desk_depth_m", 0.4, 0.7);
  expectSizeBetween(desk, 2, "desk_height_m", 0.6, 0.85);

  const SolvedPrimitive& cabinet = solved("cabinet");
  test::reportMeasured("cabinet_height_m", cabinet.size[2].metres);
  EXPECT_NEAR(cabinet.max.z, solution_.room.height.metres, 0.05);

  // Every box stands on the floor inside the room (to a centimetre or two).
  const SolvedPrimitive& floor = solved("floor");
  for (const SolvedPrimitive& p : solution_.primitives) {
    if (p.kind != PrimitiveKind::kBox) continue;
    EXPECT_NEAR(p.min.z, 0.0, 1e-9) << p.id;
    for (int k = 0; k < 2; ++k) {
      EXPECT_GT(p.min[k], floor.min[k] - 0.02) << p.id;
      EXPECT_LT(p.max[k], floor.max[k] + 0.02) << p.id;
    }
    EXPECT_LT(p.max.z, solution_.room.height.metres + 0.02) << p.id;
  }
}

// Furniture against a wall is placed from the corners the photograph shows plus its snaps: no
// pick of a hidden back corner (none derived), and each snapped side lies exactly on its wall.
TEST_F(SampleProjectTest, BoxesUseOnlyVisibleCornersAndTheirSnaps) {
  const auto baseCorners = [&](const std::string& name) {
    std::set<int> corners;
    for (const PrimitivePick& pick : primitive(name).picks)
      if (pick.role == PickRole::kCorner) corners.insert(pick.corner);
    return corners;
  };
  // Desk: its front corners 3 and 1 (u_b); the back (u_a) is on the desk wall.
  EXPECT_EQ(baseCorners("desk"), (std::set<int>{1, 3}));
  // Bed: its foot corner on the entrance side only; the head (u_b) is on the headboard wall, the
  // window side from the top corner on the foot's face.
  EXPECT_EQ(baseCorners("bed"), (std::set<int>{0}));
  // Cabinet: its front corner on the entrance side only; the back on the headboard wall, the
  // entrance side on the entrance wall.
  EXPECT_EQ(baseCorners("cabinet"), (std::set<int>{0}));
  const auto wallOffset = [&](const std::string& name) { return solved(name).offset.metres; };
  EXPECT_DOUBLE_EQ(solved("desk").min.x, wallOffset("desk-wall"));
  EXPECT_DOUBLE_EQ(solved("bed").max.x, wallOffset("headboard-wall"));
  EXPECT_DOUBLE_EQ(solved("cabinet").max.x, wallOffset("headboard-wall"));
  EXPECT_DOUBLE_EQ(solved("cabinet").min.y, wallOffset("entrance-wall"));
  test::reportMeasured("cabinet_width_m", solved("cabinet").size[1].metres);
  test::reportMeasured("cabinet_depth_m", solved("cabinet").size[0].metres);
  EXPECT_GT(solved("cabinet").size[0].metres, 0.35);  // a wardrobe's depth
  EXPECT_LT(solved("cabinet").size[0].metres, 0.7);
}

// The solved sample meshes cleanly: every primitive has faces, the mesh is manifold with unit
// normals (the radiometry's input).
TEST_F(SampleProjectTest, BuildsACleanMesh) {
  auto mesh = buildRoomMesh(solution_, project_.primitives, project_.materials);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  // The tall cabinet reaches the ceiling: its picked top may poke through it by a pick's noise
  // (FurnitureAndDoorArePlausible bounds it to 2 cm), and the mesh cuts it there.
  for (const std::string& w : mesh->warnings)
    if (w.find("outside the room; cut") == std::string::npos) ADD_FAILURE() << "mesh: " << w;
  std::set<int> with_faces;
  for (const auto face : mesh->mesh.faces())
    with_faces.insert(mesh->mesh.property(mesh->primitive, face));
  for (const Primitive& p : project_.primitives)
    EXPECT_TRUE(with_faces.count(p.id)) << p.name << " has no faces";
  const MeshCheck check = checkRoomMesh(*mesh);
  test::reportMeasured("mesh_faces", check.faces);
  test::reportMeasured("mesh_area_m2", check.area_m2);
  EXPECT_EQ(check.non_manifold_edges, 0);
  EXPECT_EQ(check.bad_normals, 0);
  EXPECT_EQ(check.degenerate_edges, 0);
  EXPECT_EQ(check.non_convex_faces, 0);
  EXPECT_LT(check.max_planarity_error_m, 1e-6);
}

TEST_F(SampleProjectTest, SavesAndReloadsUnchanged) {
  const std::filesystem::path copy = test::outputDir() / "projects" / "hotel-room.relume.json";
  std::filesystem::create_directories(copy.parent_path());
  ASSERT_TRUE(saveProject(project_, copy).ok());
  auto again = loadProject(copy);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->primitives, project_.primitives);
  EXPECT_EQ(again->lines, project_.lines);
}

}  // namespace
}  // namespace relume
