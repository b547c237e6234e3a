// Placing objects (reconstruct/scene/object_placement.h) in a synthetic box room built as if
// solved (support/solved_rooms.h), each outcome analytic: a pick lands where the ray meets the
// floor or a box top; the wall rule pushes a footprint out of a wall, a room corner, a table's
// side, exactly to contact; an object as wide as the room fits touching both walls, a wider one
// does not; picks that meet a wall, the ceiling, nothing, the inside of a box, or graze the floor
// are errors naming what they met; a support smaller than the footprint is allowed and warned;
// drags keep the support plane; checkPlacement reports cuts, floats, missing supports and an
// enclosed probe centre, and nothing for an object exactly touching a wall or the floor; every
// placement the wall rule produces passes checkPlacement.
#include "reconstruct/scene/object_placement.h"

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/solved_rooms.h"

namespace relume {
namespace {

using Kind = PlacementIssue::Kind;
constexpr double kDeg = std::numbers::pi / 180.0;

// The room: x in [-2, 2], y in [-1.5, 1.5], 2.5 m high; a table 1 x 1 x 0.75 m, a stool with a
// 0.2 x 0.2 m top 0.45 m high; the probe 1.3 m above the origin.
enum : int { kFloor = 1, kCeiling, kWest, kEast, kSouth, kNorth, kTable = 8, kStool };
constexpr double kX0 = -2.0, kX1 = 2.0, kY0 = -1.5, kY1 = 1.5, kHeight = 2.5;
constexpr double kTableTop = 0.75, kStoolTop = 0.45;
const glm::dvec3 kProbe(0.0, 0.0, 1.3);

PlacementScene testScene() {
  RoomSolution solution;
  solution.probe_height.metres = kProbe.z;
  std::vector<Primitive> primitives;
  const std::vector<MaterialGroup> materials = {{"floor"}, {"ceiling"}, {"walls"}, {"furniture"}};
  const auto add = [&](int id, PrimitiveKind kind, int material, glm::dvec3 lo, glm::dvec3 hi,
                       Axis axis = Axis::kX, double offset = 0.0) {
    const SupportRef support{SupportRef::Kind::kFloor, -1};
    test::addSolvedPrimitive(&solution, &primitives, id, kind, material, lo, hi, support, axis,
                             offset);
  };
  using K = PrimitiveKind;
  add(kFloor, K::kFloor, 0, {kX0, kY0, 0}, {kX1, kY1, 0});
  add(kCeiling, K::kCeiling, 1, {kX0, kY0, kHeight}, {kX1, kY1, kHeight}, Axis::kX, kHeight);
  add(kWest, K::kWall, 2, {kX0, kY0, 0}, {kX0, kY1, kHeight}, Axis::kX, kX0);
  add(kEast, K::kWall, 2, {kX1, kY0, 0}, {kX1, kY1, kHeight}, Axis::kX, kX1);
  add(kSouth, K::kWall, 2, {kX0, kY0, 0}, {kX1, kY0, kHeight}, Axis::kY, kY0);
  add(kNorth, K::kWall, 2, {kX0, kY1, 0}, {kX1, kY1, kHeight}, Axis::kY, kY1);
  add(kTable, K::kBox, 3, {0.5, -0.5, 0.0}, {1.5, 0.5, kTableTop});
  add(kStool, K::kBox, 3, {-1.2, 0.8, 0.0}, {-1.0, 1.0, kStoolTop});
  Expected<RoomMesh> room = buildRoomMesh(solution, primitives, materials);
  EXPECT_TRUE(room) << room.error().message;
  Expected<PlacementScene> scene = PlacementScene::build(*room);
  EXPECT_TRUE(scene) << scene.error().message;
  return std::move(*scene);
}

const PlacementScene& scene() {
  static const PlacementScene built = testScene();
  return built;
}

// A 0.4 m cube standing on its origin.
const ObjectBounds kCube{{-0.2, -0.2, 0.0}, {0.2, 0.2, 0.4}};

PickRay towards(const glm::dvec3& target, const glm::dvec3& from = kProbe) {
  return {from, target - from};
}

// A steep pick from above the target (from under the ceiling), clear of the table and stool.
PickRay above(const glm::dvec3& target) {
  return towards(target, target + glm::dvec3(-0.05, 0.05, 2.0));
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tolerance = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

std::vector<PlacementIssue> check(const glm::dvec3& position, const ObjectBounds& bounds = kCube,
                                  double yaw_deg = 0.0,
                                  const std::vector<NamedPoint>& points = {}) {
  PlacedObject object;
  object.name = "cube";
  object.position_m = position;
  object.yaw_deg = yaw_deg;
  return checkPlacement(scene(), object, bounds, points);
}

TEST(ObjectPlacement, SceneClassifiesTheRoomsFaces) {
  int supports = 0, walls = 0, ceilings = 0;
  for (const PlacementFace& face : scene().faces()) {
    supports += face.kind == PlacementFace::Kind::kSupport;
    walls += face.kind == PlacementFace::Kind::kWall;
    ceilings += face.kind == PlacementFace::Kind::kCeiling;
  }
  EXPECT_GE(supports, 3);  // the floor (cut round the boxes) and two box tops
  EXPECT_GE(walls, 4 + 8);
  EXPECT_GE(ceilings, 1);
  EXPECT_EQ(scene().floorHeight(), 0.0);
}

TEST(ObjectPlacement, APickOnTheFloorPutsTheOriginWhereTheRayMeetsIt) {
  const glm::dvec3 target(-1.0, -0.5, 0.0);
  Expected<Placement> placed = placeObject(scene(), towards(target), kCube, 30.0, 1.0);
  ASSERT_TRUE(placed) << placed.error().message;
  expectNear(placed->position_m, target);
  expectNear(placed->pick_point_m, target);
  EXPECT_EQ(placed->support_height_m, placed->position_m.z);
  EXPECT_EQ(placed->pushes, 0);
  EXPECT_EQ(placed->pushed_m, 0.0);
  EXPECT_EQ(placed->support_coverage, 1.0);
  EXPECT_TRUE(placed->warnings.empty());
  EXPECT_TRUE(contains(scene().describe(placed->support_face), "the floor"))
      << scene().describe(placed->support_face);
  // The condition: the ray's angle to the floor and the point's move per degree of pick error.
  const double distance = glm::length(target - kProbe);
  const double sin_angle = kProbe.z / distance;
  EXPECT_NEAR(placed->grazing_deg, std::asin(sin_angle) / kDeg, 1e-9);
  EXPECT_NEAR(placed->metres_per_degree, distance * kDeg / sin_angle, 1e-9);
  EXPECT_TRUE(check(placed->position_m, kCube, 30.0).empty());
}

TEST(ObjectPlacement, APickOnATableTopStandsTheObjectOnIt) {
  const glm::dvec3 target(1.0, 0.1, kTableTop);
  Expected<Placement> placed = placeObject(scene(), towards(target), kCube, 0.0, 1.0);
  ASSERT_TRUE(placed) << placed.error().message;
  expectNear(placed->position_m, target);
  EXPECT_NEAR(placed->support_height_m, kTableTop, 1e-12);
  EXPECT_EQ(placed->pushes, 0);  // the table's own sides end at its top: they do not push
  EXPECT_EQ(placed->support_coverage, 1.0);
  const std::string support = scene().describe(placed->support_face);
  EXPECT_TRUE(contains(support, "a box top")) << support;
  EXPECT_TRUE(contains(support, "primitive 8, material 'furniture'")) << support;
  EXPECT_TRUE(check(placed->position_m).empty());
}

TEST(ObjectPlacement, TheWallRulePushesTheFootprintOutToContact) {
  struct Case {
    const char* what;
    glm::dvec2 pick;
    double yaw_deg;
    glm::dvec2 expected;
    int pushes;
  };
  const double diagonal = 0.2 * std::sqrt(2.0);  // the cube's half-diagonal, turned 45 degrees
  const Case cases[] = {
      {"into the east wall", {1.9, -1.0}, 0.0, {1.8, -1.0}, 1},
      {"into the east wall, turned 90 degrees", {1.95, -1.0}, 90.0, {1.8, -1.0}, 1},
      {"into the east wall, turned 45 degrees", {1.9, -1.0}, 45.0, {kX1 - diagonal, -1.0}, 1},
      {"into a room corner: both walls in turn", {1.95, -1.4}, 0.0, {1.8, -1.3}, 2},
      {"into the table's side", {0.4, 0.0}, 0.0, {0.3, 0.0}, 1},
      // Crossing two sides of the table at its corner (0.15 m past x = 0.5, 0.1 m past
      // y = 0.5): out by the nearer one only.
      {"into the table's corner", {0.45, 0.6}, 0.0, {0.45, 0.7}, 1},
      {"exactly touching the east wall: no push", {1.8, -1.0}, 0.0, {1.8, -1.0}, 0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const glm::dvec3 target(c.pick, 0.0);
    Expected<Placement> placed = placeObject(scene(), above(target), kCube, c.yaw_deg, 1.0);
    ASSERT_TRUE(placed) << placed.error().message;
    expectNear(placed->pick_point_m, target);
    expectNear(placed->position_m, glm::dvec3(c.expected, 0.0));
    EXPECT_EQ(placed->pushes, c.pushes);
    EXPECT_NEAR(placed->pushed_m, glm::length(c.expected - c.pick), 1e-9);
    EXPECT_TRUE(check(placed->position_m, kCube, c.yaw_deg).empty());
  }
}

TEST(ObjectPlacement, AnObjectAsWideAsTheRoomFitsAndAWiderOneDoesNot) {
  const ObjectBounds room_wide{{-2.0, -0.2, 0.0}, {2.0, 0.2, 1.0}};
  Expected<Placement> placed = placeObject(scene(), towards({0.3, -1.0, 0.0}), room_wide, 0.0, 1.0);
  ASSERT_TRUE(placed) << placed.error().message;
  expectNear(placed->position_m, {0.0, -1.0, 0.0});
  EXPECT_TRUE(check(placed->position_m, room_wide).empty());

  Expected<Placement> wider = placeObject(scene(), towards({0.3, -1.0, 0.0}), room_wide, 0.0, 1.1);
  ASSERT_FALSE(wider);
  EXPECT_TRUE(contains(wider.error().message, "pick: the object does not fit"))
      << wider.error().message;
  EXPECT_TRUE(contains(wider.error().message, "4.400 m x 0.440 m")) << wider.error().message;
  EXPECT_TRUE(contains(wider.error().message, "larger than the room")) << wider.error().message;
}

TEST(ObjectPlacement, PicksThatMeetNoSupportSayWhatTheyMet) {
  struct Case {
    const char* what;
    PickRay pick;
    const char* message;
  };
  const Case cases[] = {
      {"parallel to the floor: the east wall",
       {kProbe, {1.0, 0.0, 0.0}},
       "meets a wall or box side (face"},
      {"the east wall's primitive", {kProbe, {1.0, 0.0, 0.0}}, "primitive 4, material 'walls')"},
      {"the distance", {kProbe, {1.0, 0.0, 0.0}}, " 2.000 m away, not a floor or a box top"},
      {"upwards: the ceiling", {kProbe, {0.1, 0.2, 1.0}}, "meets the ceiling (face"},
      {"from outside the room, away from it",
       {{10.0, 0.0, 1.0}, {1.0, 0.0, 0.0}},
       "meets nothing (it leaves the room"},
      {"from inside the table, sideways",
       {{1.0, 0.0, 0.5}, {1.0, 0.0, -0.2}},
       "first meets the back of a wall or box side (face"},
      {"from inside the table: its reason",
       {{1.0, 0.0, 0.5}, {1.0, 0.0, -0.2}},
       "it starts inside a box or outside the room"},
      // The floor under a box is not in the mesh (nothing sees it), nor the box's bottom.
      {"from inside the table, straight down",
       {{1.0, 0.0, 0.5}, {0.0, 0.0, -1.0}},
       "meets nothing"},
      {"from outside the room, towards it: the back of the wall",
       {{3.0, 0.0, 1.0}, {-1.0, 0, 0}},
       "first meets the back of a wall or box side"},
      {"a zero direction", {kProbe, {0.0, 0.0, 0.0}}, "it has no direction"},
      {"a NaN origin", {{std::nan(""), 0.0, 1.0}, {0.0, 0.0, -1.0}}, "not finite"},
  };
  for (const Case& c : cases) {
    Expected<Placement> placed = placeObject(scene(), c.pick, kCube, 0.0, 1.0);
    ASSERT_FALSE(placed) << c.what;
    EXPECT_EQ(placed.error().message.rfind("pick: ", 0), 0u) << placed.error().message;
    EXPECT_TRUE(contains(placed.error().message, c.message))
        << c.what << ": " << placed.error().message;
  }
}

TEST(ObjectPlacement, AGrazingPickIsRefusedAndASteepEnoughOneReportsItsCondition) {
  // 0.29 degrees above the floor: refused, saying how far the point would move.
  const PickRay grazing{{-1.5, -1.0, 0.01}, {1.0, 0.0, -0.005}};
  Expected<Placement> refused = placeObject(scene(), grazing, kCube, 0.0, 1.0);
  ASSERT_FALSE(refused);
  EXPECT_TRUE(contains(refused.error().message, "grazes the floor")) << refused.error().message;
  EXPECT_TRUE(contains(refused.error().message, "0.29 degrees (under 1.00 degrees)"))
      << refused.error().message;
  EXPECT_TRUE(contains(refused.error().message, "per degree of pick error"));

  // 2 degrees: placed, with the analytic point and condition.
  const double angle = 2.0 * kDeg, height = 0.1;
  const PickRay shallow{{-1.9, -1.0, height}, {std::cos(angle), 0.0, -std::sin(angle)}};
  Expected<Placement> placed = placeObject(scene(), shallow, kCube, 0.0, 1.0);
  ASSERT_TRUE(placed) << placed.error().message;
  expectNear(placed->position_m, {-1.9 + height / std::tan(angle), -1.0, 0.0});
  EXPECT_NEAR(placed->grazing_deg, 2.0, 1e-9);
  const double distance = height / std::sin(angle);
  EXPECT_NEAR(placed->metres_per_degree, distance * kDeg / std::sin(angle), 1e-9);  // 1.43 m

  // The threshold is the caller's.
  PlacementOptions lenient;
  lenient.min_grazing_deg = 0.1;
  EXPECT_TRUE(placeObject(scene(), grazing, kCube, 0.0, 1.0, lenient));
}

TEST(ObjectPlacement, ASupportSmallerThanTheFootprintIsAllowedAndWarned) {
  const glm::dvec3 target(-1.1, 0.9, kStoolTop);  // the stool's 0.2 m top, under a 0.4 m cube
  Expected<Placement> placed = placeObject(scene(), towards(target), kCube, 0.0, 1.0);
  ASSERT_TRUE(placed) << placed.error().message;
  expectNear(placed->position_m, target);
  // Of the 9 x 9 samples (at 0, +-0.044, +-0.089, +-0.133, +-0.178 m), 5 x 5 lie on the top.
  EXPECT_DOUBLE_EQ(placed->support_coverage, 25.0 / 81.0);
  ASSERT_EQ(placed->warnings.size(), 1u);
  EXPECT_TRUE(contains(placed->warnings[0], "overhangs the support at height 0.450 m: 31%"))
      << placed->warnings[0];
  EXPECT_TRUE(check(placed->position_m).empty());  // it stands on the stool: no float, no cut
}

TEST(ObjectPlacement, DragsKeepTheSupportPlaneAndTheWallRule) {
  const glm::dvec3 on_table(1.2, 0.2, kTableTop);
  Expected<Placement> moved = moveOnSupport(scene(), kTableTop, towards(on_table), kCube, 0.0, 1.0);
  ASSERT_TRUE(moved) << moved.error().message;
  expectNear(moved->position_m, on_table);
  EXPECT_EQ(moved->position_m.z, kTableTop);  // exactly the plane
  EXPECT_EQ(moved->support_face, -1);
  EXPECT_EQ(moved->support_coverage, 1.0);

  // Over the table's edge at x = 1.5: 6 of the 9 sample columns still on it.
  moved = moveOnSupport(scene(), kTableTop, towards({1.45, 0.0, kTableTop}), kCube, 0.0, 1.0);
  ASSERT_TRUE(moved) << moved.error().message;
  EXPECT_DOUBLE_EQ(moved->support_coverage, 6.0 / 9.0);
  EXPECT_EQ(moved->warnings.size(), 1u);

  // On the floor plane, pushed out of the east wall as a drop is.
  moved = moveOnSupport(scene(), 0.0, towards({1.9, 1.0, 0.0}), kCube, 0.0, 1.0);
  ASSERT_TRUE(moved) << moved.error().message;
  expectNear(moved->position_m, {1.8, 1.0, 0.0});

  // Off the table entirely: an error, so the caller keeps the last position.
  Expected<Placement> off =
      moveOnSupport(scene(), kTableTop, towards({1.75, 0.0, kTableTop}), kCube, 0.0, 1.0);
  ASSERT_FALSE(off);
  EXPECT_TRUE(contains(off.error().message, "drag: nothing at the support at height 0.750 m"))
      << off.error().message;
  // Pushed off it by the wall.
  off = moveOnSupport(scene(), kTableTop, towards({1.95, 0.0, kTableTop}), kCube, 0.0, 1.0);
  ASSERT_FALSE(off);
  EXPECT_TRUE(contains(off.error().message, "it would leave its support")) << off.error().message;

  // A ray that never comes down to the plane, and one that grazes it.
  off = moveOnSupport(scene(), kTableTop, {kProbe, {1.0, 0.0, 0.2}}, kCube, 0.0, 1.0);
  ASSERT_FALSE(off);
  EXPECT_TRUE(contains(off.error().message, "does not go down to the support plane z = 0.750 m"))
      << off.error().message;
  off = moveOnSupport(scene(), kTableTop, {{0.0, 0.0, 0.7}, {0.0, 0.0, -1.0}}, kCube, 0.0, 1.0);
  ASSERT_FALSE(off);  // starts below the plane
  off = moveOnSupport(scene(), 1.29, {kProbe, {1.0, 0.0, -0.001}}, kCube, 0.0, 1.0);
  ASSERT_FALSE(off);
  EXPECT_TRUE(contains(off.error().message, "grazes the support plane")) << off.error().message;
}

TEST(ObjectPlacement, CheckReportsCutsFloatsAndEnclosedPointsNamingTheObject) {
  struct Case {
    const char* what;
    glm::dvec3 position;
    ObjectBounds bounds;
    Kind kind;
    double depth;
    const char* message;
  };
  const ObjectBounds tall{{-0.2, -0.2, 0.0}, {0.2, 0.2, 3.0}};
  const Case cases[] = {
      {"into the east wall",
       {1.9, 0.0, 0.0},
       kCube,
       Kind::kCutsWall,
       0.1,
       "object 'cube': cuts 0.100 m into a wall or box side (face"},
      {"into the floor",
       {-1.0, 0.0, -0.05},
       kCube,
       Kind::kCutsFloor,
       0.05,
       "object 'cube': cuts 0.050 m into the floor (face"},
      {"into the table's side",
       {0.6, 0.0, 0.0},
       kCube,
       Kind::kCutsWall,
       0.3,
       "primitive 8, material 'furniture'"},
      {"through the ceiling",
       {-1.0, 0.0, 0.0},
       tall,
       Kind::kCutsCeiling,
       0.5,
       "cuts 0.500 m into the ceiling"},
      {"above the floor",
       {-1.0, 0.0, 0.12},
       kCube,
       Kind::kFloats,
       0.12,
       "object 'cube': floats 0.120 m above the floor"},
      {"above the table",
       {1.0, 0.0, 0.9},
       kCube,
       Kind::kFloats,
       0.15,
       "floats 0.150 m above a box top (face"},
      {"a millimetre above the floor",
       {-1.0, 0.0, 0.001},
       kCube,
       Kind::kFloats,
       0.001,
       "floats 1.00 mm above the floor"},
      {"outside the room",
       {10.0, 0.0, 0.0},
       kCube,
       Kind::kNoSupport,
       0.0,
       "object 'cube': has nothing under it"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::vector<PlacementIssue> issues = check(c.position, c.bounds);
    ASSERT_EQ(issues.size(), 1u) << (issues.empty() ? "none" : issues[1].message);
    EXPECT_EQ(issues[0].kind, c.kind);
    EXPECT_NEAR(issues[0].depth_m, c.depth, 1e-9);
    EXPECT_TRUE(contains(issues[0].message, c.message)) << issues[0].message;
  }
  // Sunk into the floor and into a wall at once: both, and no float or missing support.
  const std::vector<PlacementIssue> both = check({1.9, 0.0, -0.05});
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].kind == Kind::kCutsWall ? both[1].kind : both[0].kind, Kind::kCutsFloor);

  // The probe centre and the camera inside a tall object; a point on its surface is not inside.
  const ObjectBounds column{{-0.2, -0.2, 0.0}, {0.2, 0.2, 2.0}};
  const std::vector<NamedPoint> points = {{"the probe centre", kProbe},
                                          {"the view camera", {0.1, 0.1, 1.6}},
                                          {"a point on its side", {0.2, 0.0, 1.0}}};
  const std::vector<PlacementIssue> enclosing = check({0.0, 0.0, 0.0}, column, 0.0, points);
  ASSERT_EQ(enclosing.size(), 2u);
  EXPECT_EQ(enclosing[0].kind, Kind::kEncloses);
  EXPECT_EQ(enclosing[0].message,
            "object 'cube': encloses the probe centre at (0.000, 0.000, 1.300): it would cover "
            "everything seen from there");
  EXPECT_TRUE(contains(enclosing[1].message, "encloses the view camera"));
}

TEST(ObjectPlacement, ExactlyTouchingAWallOrTheFloorIsNotACut) {
  // On the floor flush with the east wall, turned 0 and 90 degrees; in the corner; flush with the
  // table's side; on the stool's top overhanging it; a box as large as the room's floor plan.
  EXPECT_TRUE(check({1.8, 0.0, 0.0}).empty());
  EXPECT_TRUE(check({1.8, 0.0, 0.0}, kCube, 90.0).empty());
  EXPECT_TRUE(check({1.8, 1.3, 0.0}).empty());
  EXPECT_TRUE(check({0.3, 0.0, 0.0}).empty());
  EXPECT_TRUE(check({-1.1, 0.9, kStoolTop}).empty());
  const ObjectBounds floor_plan{{-2.0, -1.5, 0.0}, {2.0, 1.5, 0.0}};  // flat: a rug
  EXPECT_TRUE(check({0.0, 0.0, 0.0}, floor_plan).empty());
  // A tenth of a millimetre in is within kPlacementToleranceM; a millimetre is a cut.
  EXPECT_TRUE(check({1.8 + 0.5 * kPlacementToleranceM, 0.0, 0.0}).empty());
  EXPECT_EQ(check({1.801, 0.0, 0.0}).size(), 1u);
}

// Every drop that succeeds leaves the object clear of every wall and standing on something:
// seeded random picks over the floor, the table and the stool, turned at random.
TEST(ObjectPlacement, EveryPlacementPassesTheCheck) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(kX0, kX1), y(kY0, kY1), yaw(-180.0, 180.0),
      size(0.1, 0.9);
  int placed_count = 0, pushed_count = 0;
  for (int k = 0; k < 200; ++k) {
    const double half = 0.5 * size(rng);
    const ObjectBounds bounds{{-half, -0.6 * half, 0.0}, {half, 0.6 * half, 2.0 * half}};
    const double turn = yaw(rng);
    Expected<Placement> placed =
        placeObject(scene(), towards({x(rng), y(rng), 0.0}), bounds, turn, 1.0);
    if (!placed) continue;  // a pick that meets the table's side first
    ++placed_count;
    pushed_count += placed->pushes > 0;
    const std::vector<PlacementIssue> issues = check(placed->position_m, bounds, turn);
    if (placed->support_coverage == 0.0) {
      // Pushed off the stool's small top: it floats, and says so.
      ASSERT_EQ(issues.size(), 1u);
      EXPECT_EQ(issues[0].kind, Kind::kFloats);
      continue;
    }
    for (const PlacementIssue& issue : issues) ADD_FAILURE() << k << ": " << issue.message;
  }
  EXPECT_GT(placed_count, 150);
  EXPECT_GT(pushed_count, 20);
}

TEST(ObjectPlacement, UnusableShapesArePreconditions) {
  const PickRay down = towards({-1.0, 0.0, 0.0});
  EXPECT_THROW((void)placeObject(scene(), down, kCube, 0.0, -1.0), PreconditionError);
  EXPECT_THROW((void)placeObject(scene(), down, kCube, 0.0, 0.0), PreconditionError);
  EXPECT_THROW((void)placeObject(scene(), down, {{0, 0, 0}, {-1, 1, 1}}, 0.0, 1.0),
               PreconditionError);
  EXPECT_THROW((void)moveOnSupport(scene(), 0.0, down, kCube, std::nan(""), 1.0),
               PreconditionError);
  PlacementOptions none;
  none.max_pushes = 0;
  EXPECT_THROW((void)placeObject(scene(), down, kCube, 0.0, 1.0, none), PreconditionError);
  PlacedObject object;
  object.scale = 0.0;
  EXPECT_THROW((void)checkPlacement(scene(), object, kCube), PreconditionError);
  EXPECT_EQ(ObjectBounds{}.problem(), "");  // a point is usable (a zero-size object)
}

}  // namespace
}  // namespace relume
