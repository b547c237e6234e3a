// The global room solve (reconstruct/model/room_solve.h) on synthetic ground truth
// (reconstruct/scene/synthetic_room.h): a known room with walls, a ceiling, a snapped box, a
// stacked box, a door and a picture, seen from a probe with a known rotation; directions with
// seeded angular noise of 0 to 2 pixels of a 1000-pixel 60-degree view. Rotation, planes and box
// dimensions are compared with the truth, the reported sigmas with the actual errors over many
// seeds, and the hard cases and input errors each have a test.
#include "reconstruct/model/room_solve.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "reconstruct/scene/project.h"
#include "reconstruct/scene/synthetic_room.h"
#include "support/test_support.h"

namespace relume {
namespace {

using synthetic::kDeg;
using synthetic::RoomTruth;
using synthetic::rotationErrorDeg;
using synthetic::SyntheticOptions;
using synthetic::syntheticProject;
using ::testing::HasSubstr;

const SolvedPrimitive* findSolved(const RoomSolution& solution, int id) {
  for (const SolvedPrimitive& p : solution.primitives) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

// One solved length against its truth.
struct Compared {
  std::string name;
  Dimension solved;
  double truth = 0.0;
  double error() const { return solved.metres - truth; }
  double relative() const { return std::abs(error()) / std::abs(truth); }
};

// Every reported dimension of the synthetic room with its truth.
std::vector<Compared> compare(const RoomSolution& s, const RoomTruth& t) {
  std::vector<Compared> out;
  out.push_back({"room width", s.room.width, t.x_hi - t.x_lo});
  out.push_back({"room length", s.room.length, t.y_hi - t.y_lo});
  out.push_back({"room height", s.room.height, t.height});
  out.push_back({"probe height", s.probe_height, t.probe_height});
  for (int id = 2; id <= 5; ++id) {
    const SolvedPrimitive* w = findSolved(s, id);
    out.push_back({"wall " + std::to_string(id), w ? w->offset : Dimension{}, t.wallOffset(id)});
  }
  if (const SolvedPrimitive* c = findSolved(s, 1)) out.push_back({"ceiling", c->offset, t.height});
  for (const RoomTruth::Box& b : t.boxes) {
    const SolvedPrimitive* p = findSolved(s, b.id);
    const glm::dvec3 size = b.max - b.min;
    for (int k = 0; k < 3; ++k) {
      out.push_back({"box " + std::to_string(b.id) + " size " + std::to_string(k),
                     p ? p->size[k] : Dimension{}, size[k]});
    }
  }
  for (const RoomTruth::Rect& r : t.rects) {
    const SolvedPrimitive* p = findSolved(s, r.id);
    out.push_back(
        {"rect " + std::to_string(r.id) + " u", p ? p->size[0] : Dimension{}, r.u1 - r.u0});
    out.push_back(
        {"rect " + std::to_string(r.id) + " v", p ? p->size[1] : Dimension{}, r.v1 - r.v0});
  }
  return out;
}

double worstRoomRelative(const RoomSolution& s, const RoomTruth& t) {
  const std::vector<Compared> c = compare(s, t);
  return std::max({c[0].relative(), c[1].relative(), c[2].relative()});
}

RoomSolution solveOk(const Project& project, const RoomSolveOptions& options = {}) {
  Expected<RoomSolution> solution = solveRoom(project.roomInputs(), options);
  EXPECT_TRUE(solution.ok()) << (solution.ok() ? "" : solution.error().message);
  if (!solution.ok()) return {};
  return *solution;
}

std::string solveError(const Project& project, const RoomSolveOptions& options = {}) {
  Expected<RoomSolution> solution = solveRoom(project.roomInputs(), options);
  EXPECT_FALSE(solution.ok()) << "expected an error";
  return solution.ok() ? "" : solution.error().message;
}

Primitive* findPrimitive(Project& project, int id) {
  for (Primitive& p : project.primitives) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

// --- Ground truth ---------------------------------------------------------------------------

TEST(RoomSolve, RecoversANoiseFreeRoomExactly) {
  const RoomTruth truth;
  const RoomSolution s = solveOk(syntheticProject({}));
  EXPECT_LT(rotationErrorDeg(s.world_from_probe, truth.world_from_probe), 1e-6);
  for (const Compared& c : compare(s, truth)) {
    EXPECT_NEAR(c.solved.metres, c.truth, 1e-6 * std::abs(c.truth)) << c.name;
  }
  EXPECT_NEAR(s.metres_per_unit, truth.probe_height, 1e-12);
  EXPECT_LT(s.rms_pick_residual_deg, 1e-6);
  EXPECT_LT(s.rms_line_residual_deg, 1e-6);
  // Bounds in world metres: the crate stands on the table's top, the bed's side is on the wall.
  const SolvedPrimitive* crate = findSolved(s, 12);
  ASSERT_NE(crate, nullptr);
  EXPECT_NEAR(crate->min.z, 0.75, 1e-6);
  EXPECT_NEAR(crate->max.z, 1.05, 1e-6);
  EXPECT_NEAR(crate->min.x, 0.8, 1e-6);
  EXPECT_NEAR(crate->max.y, -0.7, 1e-6);
  const SolvedPrimitive* bed = findSolved(s, 10);
  ASSERT_NE(bed, nullptr);
  EXPECT_NEAR(bed->max.y, truth.y_hi, 1e-6);
  const SolvedPrimitive* door = findSolved(s, 20);
  ASSERT_NE(door, nullptr);
  EXPECT_NEAR(door->min.x, truth.x_lo, 1e-6);
  EXPECT_NEAR(door->max.x, truth.x_lo, 1e-6);
  EXPECT_NEAR(door->min.y, -0.8, 1e-6);
  EXPECT_NEAR(door->max.z, 2.0, 1e-6);
  EXPECT_EQ(door->normal, glm::dvec3(1.0, 0.0, 0.0));  // the wall x = -2.4 faces +x
  const SolvedPrimitive* picture = findSolved(s, 21);
  ASSERT_NE(picture, nullptr);
  EXPECT_EQ(picture->normal, glm::dvec3(0.0, 1.0, 0.0));
  // Walls span floor to ceiling and between their neighbours.
  const SolvedPrimitive* wall = findSolved(s, 3);
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(wall->min.y, truth.y_lo, 1e-6);
  EXPECT_NEAR(wall->max.y, truth.y_hi, 1e-6);
  EXPECT_NEAR(wall->min.z, 0.0, 1e-12);
  EXPECT_NEAR(wall->max.z, truth.height, 1e-6);
  EXPECT_EQ(wall->normal, glm::dvec3(-1.0, 0.0, 0.0));
  // Every pick and line has a residual; sigma falls back to the assumed pick noise.
  std::size_t picks = 0;
  for (const Primitive& p : syntheticProject({}).primitives) picks += p.picks.size();
  EXPECT_EQ(s.picks.size(), picks);
  EXPECT_EQ(s.line_residual_deg.size(), 12u);
  EXPECT_DOUBLE_EQ(s.sigma_deg, RoomSolveOptions{}.pick_sigma_deg);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
}

struct NoiseFigures {
  double rotation_rms_deg = 0.0, rotation_worst_deg = 0.0;
  double calibrate_rms_deg = 0.0, calibrate_worst_deg = 0.0;
  double room_worst_relative = 0.0;
  double normalised_rms = 0.0;  // error / sigma over every dimension and seed
  double box_worst_cm = 0.0;
  double mean_sigma_deg = 0.0;  // the solve's estimate of the pick noise
};

// Solves `seeds` rooms, each in its own seeded pose (RoomTruth::randomPose) with its own noise.
NoiseFigures measure(double noise_px, int lines_per_axis, int seeds,
                     SyntheticOptions::Scale scale = SyntheticOptions::Scale::kProbeHeight) {
  NoiseFigures f;
  double rot_ss = 0.0, cal_ss = 0.0, norm_ss = 0.0;
  int norm_count = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const RoomTruth truth = RoomTruth::randomPose(static_cast<unsigned>(seed));
    SyntheticOptions o;
    o.noise_px = noise_px;
    o.lines_per_axis = lines_per_axis;
    o.scale = scale;
    o.seed = static_cast<unsigned>(seed) * 7919u;
    const RoomSolution s = solveOk(syntheticProject(o, truth));
    const double rot = rotationErrorDeg(s.world_from_probe, truth.world_from_probe);
    const double cal = rotationErrorDeg(s.calibration.world_from_probe, truth.world_from_probe);
    rot_ss += rot * rot;
    f.mean_sigma_deg += s.sigma_deg / seeds;
    cal_ss += cal * cal;
    f.rotation_worst_deg = std::max(f.rotation_worst_deg, rot);
    f.calibrate_worst_deg = std::max(f.calibrate_worst_deg, cal);
    f.room_worst_relative = std::max(f.room_worst_relative, worstRoomRelative(s, truth));
    for (const Compared& c : compare(s, truth)) {
      if (c.name.rfind("box", 0) == 0) {
        f.box_worst_cm = std::max(f.box_worst_cm, 100.0 * std::abs(c.error()));
      }
      if (c.solved.sigma_m > 1e-9) {  // not the known distance itself
        norm_ss += std::pow(c.error() / c.solved.sigma_m, 2);
        ++norm_count;
      }
    }
  }
  f.rotation_rms_deg = std::sqrt(rot_ss / seeds);
  f.calibrate_rms_deg = std::sqrt(cal_ss / seeds);
  f.normalised_rms = norm_count ? std::sqrt(norm_ss / norm_count) : 0.0;
  return f;
}

TEST(RoomSolve, MeetsTheTargetsAtOnePixelOverTwentyRooms) {
  const NoiseFigures f = measure(1.0, 4, 20);
  test::reportMeasured("rotation_rms_deg_1px_4lines", f.rotation_rms_deg);
  test::reportMeasured("rotation_worst_deg_1px_4lines", f.rotation_worst_deg);
  test::reportMeasured("calibrate_only_rotation_rms_deg_1px_4lines", f.calibrate_rms_deg);
  test::reportMeasured("calibrate_only_rotation_worst_deg_1px_4lines", f.calibrate_worst_deg);
  test::reportMeasured("room_dimension_worst_percent_1px_4lines", 100.0 * f.room_worst_relative);
  test::reportMeasured("box_dimension_worst_cm_1px_4lines", f.box_worst_cm);
  test::reportMeasured("normalised_error_rms_1px", f.normalised_rms);
  EXPECT_LT(f.rotation_worst_deg, 0.1);
  EXPECT_LT(f.room_worst_relative, 0.01);
  EXPECT_LT(f.rotation_rms_deg, f.calibrate_rms_deg);  // the joint refinement pays
  EXPECT_LT(f.box_worst_cm, 3.0);
  // Honest sigmas: the actual errors are the size the solve says they are.
  EXPECT_GT(f.normalised_rms, 0.5);
  EXPECT_LT(f.normalised_rms, 2.0);
}

TEST(RoomSolve, SigmasAreHonestForEveryKindOfScale) {
  using Scale = SyntheticOptions::Scale;
  for (Scale scale : {Scale::kFloorToCeiling, Scale::kTwoPoints}) {
    const NoiseFigures f = measure(1.0, 4, 20, scale);
    const std::string tag = scale == Scale::kFloorToCeiling ? "floor_to_ceiling" : "two_points";
    test::reportMeasured("rotation_worst_deg_1px_" + tag, f.rotation_worst_deg);
    test::reportMeasured("room_dimension_worst_percent_1px_" + tag, 100.0 * f.room_worst_relative);
    test::reportMeasured("normalised_error_rms_1px_" + tag, f.normalised_rms);
    EXPECT_LT(f.rotation_worst_deg, 0.1) << tag;
    EXPECT_LT(f.room_worst_relative, scale == Scale::kTwoPoints ? 0.02 : 0.01) << tag;
    EXPECT_GT(f.normalised_rms, 0.5) << tag;
    EXPECT_LT(f.normalised_rms, 2.0) << tag;
  }
}

TEST(RoomSolve, AccuracyAgainstNoiseAndLineCount) {
  for (double px : {0.0, 0.5, 1.0, 2.0}) {
    const NoiseFigures f = measure(px, 4, 10);
    const std::string tag = "_" + std::to_string(px).substr(0, 3) + "px_4lines";
    test::reportMeasured("rotation_rms_deg" + tag, f.rotation_rms_deg);
    test::reportMeasured("calibrate_only_rotation_rms_deg" + tag, f.calibrate_rms_deg);
    test::reportMeasured("room_dimension_worst_percent" + tag, 100.0 * f.room_worst_relative);
    // Errors grow with the noise, about linearly: 0.1 deg and 1 % at 1 px, doubled at 2 px.
    EXPECT_LT(f.rotation_worst_deg, 0.1 * std::max(px, 1e-4)) << px;
    EXPECT_LT(f.room_worst_relative, 0.01 * std::max(px, 1e-4)) << px;
    if (px >= 1.0) {
      EXPECT_GT(f.normalised_rms, 0.5) << px;
      EXPECT_LT(f.normalised_rms, 2.0) << px;
    }
    if (px == 2.0) {
      // Above the 1 px floor the residuals estimate the noise they were made with.
      test::reportMeasured("estimated_sigma_deg_2px", f.mean_sigma_deg);
      EXPECT_NEAR(f.mean_sigma_deg, 2.0 * synthetic::kPixelDeg, 0.2 * 2.0 * synthetic::kPixelDeg);
    }
  }
  for (int lines : {2, 8}) {
    const NoiseFigures f = measure(1.0, lines, 10);
    const std::string tag = "_1px_" + std::to_string(lines) + "lines";
    test::reportMeasured("rotation_rms_deg" + tag, f.rotation_rms_deg);
    test::reportMeasured("calibrate_only_rotation_rms_deg" + tag, f.calibrate_rms_deg);
    test::reportMeasured("room_dimension_worst_percent" + tag, 100.0 * f.room_worst_relative);
    EXPECT_LT(f.rotation_worst_deg, 0.15) << lines;
    EXPECT_LT(f.room_worst_relative, 0.015) << lines;
  }
}

TEST(RoomSolve, WithoutRefinementGivesTheClosedFormPlacement) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  o.seed = 5;
  const Project project = syntheticProject(o);
  RoomSolveOptions options;
  options.refine = false;
  const RoomSolution s = solveOk(project, options);
  EXPECT_EQ(s.iterations, 0);
  // The rotation is calibrate()'s, unrefined.
  EXPECT_LT(rotationErrorDeg(s.world_from_probe, s.calibration.world_from_probe), 1e-12);
  EXPECT_LT(worstRoomRelative(s, RoomTruth{}), 0.05);
  const RoomSolution refined = solveOk(project);
  EXPECT_GT(refined.iterations, 0);
  EXPECT_LT(refined.rms_pick_residual_deg, s.rms_pick_residual_deg);
}

TEST(RoomSolve, IsDeterministic) {
  SyntheticOptions o;
  o.noise_px = 2.0;
  o.seed = 99;
  const Project project = syntheticProject(o);
  const RoomSolution a = solveOk(project), b = solveOk(project);
  EXPECT_EQ(a.world_from_probe, b.world_from_probe);
  EXPECT_EQ(a.room.width.metres, b.room.width.metres);
  EXPECT_EQ(a.room.width.sigma_m, b.room.width.sigma_m);
  EXPECT_EQ(a.iterations, b.iterations);
}

// --- Scales ---------------------------------------------------------------------------------

TEST(RoomSolve, FloorToCeilingScale) {
  SyntheticOptions o;
  o.scale = SyntheticOptions::Scale::kFloorToCeiling;
  const RoomSolution exact = solveOk(syntheticProject(o));
  EXPECT_NEAR(exact.probe_height.metres, 1.3, 1e-6);
  EXPECT_NEAR(exact.room.height.metres, 2.6, 1e-6);
  o.noise_px = 1.0;
  o.seed = 3;
  const RoomSolution s = solveOk(syntheticProject(o));
  EXPECT_NEAR(s.probe_height.metres, 1.3, 0.013);
  EXPECT_GT(s.probe_height.sigma_m, 0.0);        // the scale's own uncertainty shows
  EXPECT_NEAR(s.room.height.metres, 2.6, 1e-9);  // the known distance itself
  EXPECT_LT(s.room.height.sigma_m, 1e-6);
  EXPECT_LT(worstRoomRelative(s, RoomTruth{}), 0.01);
}

TEST(RoomSolve, TwoPointsScale) {
  SyntheticOptions o;
  o.scale = SyntheticOptions::Scale::kTwoPoints;
  const RoomSolution exact = solveOk(syntheticProject(o));
  EXPECT_NEAR(exact.probe_height.metres, 1.3, 1e-6);
  EXPECT_NEAR(exact.room.width.metres, 4.2, 1e-6);
  o.noise_px = 1.0;
  o.seed = 4;
  const RoomSolution s = solveOk(syntheticProject(o));
  EXPECT_NEAR(s.probe_height.metres, 1.3, 0.02);
  EXPECT_GT(s.probe_height.sigma_m, 0.0);
  EXPECT_LT(worstRoomRelative(s, RoomTruth{}), 0.015);
}

TEST(RoomSolve, NoScaleSolvesInProbeHeightsAndWarns) {
  SyntheticOptions o;
  o.scale = SyntheticOptions::Scale::kNone;
  const RoomSolution s = solveOk(syntheticProject(o));
  EXPECT_DOUBLE_EQ(s.metres_per_unit, 1.0);
  EXPECT_NEAR(s.probe_height.metres, 1.0, 1e-12);
  EXPECT_NEAR(s.room.height.metres, 2.6 / 1.3, 1e-6);
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_THAT(s.warnings.front(), HasSubstr("scale"));
}

// --- Hard cases -----------------------------------------------------------------------------

TEST(RoomSolve, VanishingPointAtInfinityInTheView) {
  // The probe level and square to the room: the X lines on the wall ahead are exactly parallel
  // to the image plane of a view looking along +Y (their vanishing point is at infinity there).
  RoomTruth truth;
  truth.world_from_probe = glm::dmat3(1.0);
  SyntheticOptions o;
  const RoomSolution s = solveOk(syntheticProject(o, truth));
  EXPECT_LT(rotationErrorDeg(s.world_from_probe, truth.world_from_probe), 1e-6);
  EXPECT_NEAR(s.room.width.metres, 4.2, 1e-6);
  o.noise_px = 1.0;
  o.seed = 11;
  const RoomSolution noisy = solveOk(syntheticProject(o, truth));
  EXPECT_LT(rotationErrorDeg(noisy.world_from_probe, truth.world_from_probe), 0.1);
  EXPECT_LT(worstRoomRelative(noisy, truth), 0.01);
}

TEST(RoomSolve, NearlyParallelGreatCirclesAreAnError) {
  Project project = syntheticProject({});
  // Replace the X lines by two pieces of one edge: the same great circle.
  const RoomTruth t;
  synthetic::SyntheticRoom room(t, {});
  int kept = 0;
  for (ModelLine& line : project.lines) {
    if (line.axis != Axis::kX) continue;
    const double f = 0.1 + 0.2 * kept++;
    line.a = room.direction({t.x_lo + f, t.y_hi, 0.0});
    line.b = room.direction({t.x_lo + f + 0.5, t.y_hi, 0.0});
  }
  const std::string message = solveError(project);
  EXPECT_THAT(message, HasSubstr("axis X"));
  EXPECT_THAT(message, HasSubstr("practically the same"));
}

TEST(RoomSolve, MisassignedLineIsFlaggedAndTheSolveStaysAccurate) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  o.lines_per_axis = 6;
  o.seed = 21;
  Project project = syntheticProject(o);
  // A vertical edge labelled Y.
  const RoomTruth t;
  synthetic::SyntheticRoom room(t, o);
  ModelLine wrong;
  wrong.id = 99;
  wrong.axis = Axis::kY;
  wrong.a = room.direction({t.x_hi, 0.3, 0.2});
  wrong.b = room.direction({t.x_hi, 0.3, 2.3});
  project.lines.push_back(wrong);
  const RoomSolution s = solveOk(project);
  ASSERT_EQ(s.calibration.lines.size(), project.lines.size());
  EXPECT_TRUE(s.calibration.lines.back().likely_misassigned);
  EXPECT_GT(s.line_residual_deg.back(), 5.0);
  EXPECT_LT(rotationErrorDeg(s.world_from_probe, t.world_from_probe), 0.1);
  EXPECT_LT(worstRoomRelative(s, t), 0.01);
  bool warned = false;
  // The warning names the line by its id (99), as the window's line list does.
  for (const std::string& w : s.warnings) warned |= w.find("line 99 ") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(RoomSolve, OnlyTwoAxes) {
  SyntheticOptions o;
  o.z_lines = false;
  const RoomTruth t;
  const RoomSolution exact = solveOk(syntheticProject(o));
  EXPECT_LT(rotationErrorDeg(exact.world_from_probe, t.world_from_probe), 1e-6);
  o.noise_px = 1.0;
  o.seed = 8;
  const RoomSolution s = solveOk(syntheticProject(o));
  EXPECT_FALSE(s.calibration.axes[2].has_value());
  // The picks pin the tilt that no Z line gives.
  EXPECT_LT(rotationErrorDeg(s.world_from_probe, t.world_from_probe), 0.1);
  EXPECT_LT(worstRoomRelative(s, t), 0.01);
  // X and Z without Y.
  o.z_lines = true;
  Project xz = syntheticProject(o);
  std::erase_if(xz.lines, [](const ModelLine& l) { return l.axis == Axis::kY; });
  const RoomSolution sxz = solveOk(xz);
  EXPECT_FALSE(sxz.calibration.axes[1].has_value());
  EXPECT_LT(rotationErrorDeg(sxz.world_from_probe, t.world_from_probe), 0.1);
  EXPECT_LT(worstRoomRelative(sxz, t), 0.01);
}

TEST(RoomSolve, PicksAtTheSeamAndThePoles) {
  // The probe upright and square to the room; a rug centred below the probe (its corner pick
  // straight down) and a light panel on the ceiling with a corner straight up; a wall behind
  // the probe picked along -Y, the lat-long seam.
  RoomTruth t;
  t.world_from_probe = glm::dmat3(1.0);
  SyntheticOptions o;
  o.noise_px = 0.0;
  synthetic::SyntheticRoom room(t, o);
  Project project = room.project();
  Primitive rug;
  rug.id = 30;
  rug.kind = PrimitiveKind::kRectangle;
  rug.picks.push_back(room.pick({0.0, 0.0, 0.0}, PickRole::kCorner, 0));  // the nadir
  rug.picks.push_back(room.pick({0.9, 0.7, 0.0}, PickRole::kCorner, 1));
  EXPECT_NEAR(rug.picks[0].dir.z, -1.0, 1e-12);
  project.primitives.push_back(rug);
  Primitive panel;
  panel.id = 31;
  panel.kind = PrimitiveKind::kRectangle;
  panel.support.kind = SupportRef::Kind::kCeiling;
  panel.picks.push_back(room.pick({-0.5, -0.4, t.height}, PickRole::kCorner, 0));
  panel.picks.push_back(room.pick({0.0, 0.0, t.height}, PickRole::kCorner, 1));  // the zenith
  project.primitives.push_back(panel);
  // The wall y = y_lo, picked straight behind the probe (direction -Y: the seam).
  Primitive* back = findPrimitive(project, 4);
  ASSERT_NE(back, nullptr);
  back->picks.push_back(room.pick({0.0, t.y_lo, t.probe_height - 1.3}, PickRole::kFloorEdge));
  const RoomSolution s = solveOk(project);
  const SolvedPrimitive* r = findSolved(s, 30);
  ASSERT_NE(r, nullptr);
  EXPECT_NEAR(r->size[0].metres, 0.9, 1e-6);
  EXPECT_NEAR(r->size[1].metres, 0.7, 1e-6);
  EXPECT_NEAR(r->min.x, 0.0, 1e-6);
  const SolvedPrimitive* p = findSolved(s, 31);
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->size[0].metres, 0.5, 1e-6);
  EXPECT_NEAR(p->max.y, 0.0, 1e-6);
  EXPECT_NEAR(p->min.z, t.height, 1e-6);
  EXPECT_EQ(p->normal, glm::dvec3(0.0, 0.0, -1.0));
  // With noise the poles stay well behaved.
  o.noise_px = 1.0;
  o.seed = 13;
  synthetic::SyntheticRoom noisy_room(t, o);
  Project noisy = noisy_room.project();
  rug.picks = {noisy_room.pick({0.0, 0.0, 0.0}, PickRole::kCorner, 0),
               noisy_room.pick({0.9, 0.7, 0.0}, PickRole::kCorner, 1)};
  noisy.primitives.push_back(rug);
  const RoomSolution sn = solveOk(noisy);
  const SolvedPrimitive* rn = findSolved(sn, 30);
  ASSERT_NE(rn, nullptr);
  EXPECT_NEAR(rn->size[0].metres, 0.9, 0.02);
  EXPECT_GT(rn->size[0].sigma_m, 0.0);
}

TEST(RoomSolve, FloorPickNearTheHorizonIsAnError) {
  const RoomTruth t;
  Project project = syntheticProject({});
  synthetic::SyntheticRoom room(t, {});
  // A point on the floor 300 m away: 0.25 deg below the horizon.
  Primitive* wall = findPrimitive(project, 3);
  ASSERT_NE(wall, nullptr);
  const glm::dvec3 far_dir =
      glm::transpose(t.world_from_probe) *
      glm::normalize(glm::dvec3(std::cos(0.25 * kDeg), 0.0, -std::sin(0.25 * kDeg)));
  wall->picks.insert(wall->picks.begin(), {far_dir, PickRole::kFloorEdge, 0});
  const std::string message = solveError(project);
  EXPECT_THAT(message, HasSubstr("wall 3"));
  EXPECT_THAT(message, HasSubstr("pick 0"));
  EXPECT_THAT(message, HasSubstr("horizon"));
  // Above the horizon.
  wall->picks[0].dir = glm::transpose(t.world_from_probe) * glm::dvec3(1.0, 0.0, 0.3);
  EXPECT_THAT(solveError(project), HasSubstr("above the horizon"));
  // A later foot pick is checked too, and so is a box's corner.
  std::rotate(wall->picks.begin(), wall->picks.begin() + 1, wall->picks.end());
  EXPECT_THAT(solveError(project), HasSubstr("wall 3: pick 3 points above the horizon"));
  wall->picks.pop_back();
  Primitive* table = findPrimitive(project, 11);
  ASSERT_NE(table, nullptr);
  table->picks[1].dir = far_dir;
  EXPECT_THAT(solveError(project), HasSubstr("box 11: pick 1 is too close to the horizon"));
}

TEST(RoomSolve, ZeroHeightBoxIsAnError) {
  Project project = syntheticProject({});
  Primitive* table = findPrimitive(project, 11);
  ASSERT_NE(table, nullptr);
  // Its top picks straight at its base corners.
  table->picks[3].dir = table->picks[0].dir;
  table->picks[4].dir = table->picks[0].dir;
  table->picks[4].corner = 0;
  const std::string message = solveError(project);
  EXPECT_THAT(message, HasSubstr("box 11: its top pick (pick 3) gives a height of 0.000 m"));
}

TEST(RoomSolve, ZeroScaleDistanceIsAnError) {
  Project project = syntheticProject({});
  project.scale->metres = 0.0;
  EXPECT_THAT(solveError(project), HasSubstr("scale: the probe_height distance 0 m"));
  project.scale->metres = -2.0;
  EXPECT_THAT(solveError(project), HasSubstr("must be a positive"));
  project.scale->metres = std::nan("");
  EXPECT_THAT(solveError(project), HasSubstr("scale"));
  SyntheticOptions o;
  o.scale = SyntheticOptions::Scale::kTwoPoints;
  Project two = syntheticProject(o);
  two.scale->metres = 0.0;
  EXPECT_THAT(solveError(two), HasSubstr("two_points"));
  two.scale->metres = 1.0;
  two.scale->pick_b = two.scale->pick_a;
  EXPECT_THAT(solveError(two), HasSubstr("coincide"));
}

TEST(RoomSolve, StackedBoxSharesItsSupportsTop) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  o.seed = 17;
  const RoomSolution s = solveOk(syntheticProject(o));
  const SolvedPrimitive* table = findSolved(s, 11);
  const SolvedPrimitive* crate = findSolved(s, 12);
  ASSERT_NE(table, nullptr);
  ASSERT_NE(crate, nullptr);
  EXPECT_DOUBLE_EQ(crate->min.z, table->max.z);  // a constraint, not an approximation
  EXPECT_NEAR(crate->size[2].metres, 0.30, 0.01);
  EXPECT_NEAR(crate->size[0].metres, 0.40, 0.01);
}

TEST(RoomSolve, SnappedBoxSharesTheWallOffset) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  o.seed = 19;
  const RoomSolution s = solveOk(syntheticProject(o));
  const SolvedPrimitive* bed = findSolved(s, 10);
  const SolvedPrimitive* wall = findSolved(s, 5);
  ASSERT_NE(bed, nullptr);
  ASSERT_NE(wall, nullptr);
  EXPECT_DOUBLE_EQ(bed->max.y, wall->offset.metres);
  EXPECT_NEAR(bed->size[1].metres, 2.0, 0.03);
}

TEST(RoomSolve, MisclickedPickIsFlaggedAsAnOutlier) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  o.seed = 23;
  const RoomTruth t;
  synthetic::SyntheticRoom room(t, o);
  Project project = room.project();
  Primitive* wall = findPrimitive(project, 3);
  ASSERT_NE(wall, nullptr);
  // Two more foot picks on the wall x = x_hi, then pick 1 clicked 3 degrees too high.
  wall->picks.push_back(room.pick({t.x_hi, -0.9, 0.0}, PickRole::kFloorEdge));
  wall->picks.push_back(room.pick({t.x_hi, 1.6, 0.0}, PickRole::kFloorEdge));
  const glm::dvec3 d = wall->picks[1].dir;
  const glm::dvec3 up = glm::transpose(t.world_from_probe) * glm::dvec3(0, 0, 1);
  wall->picks[1].dir = glm::normalize(d + 0.052 * glm::normalize(up - glm::dot(up, d) * d));
  const RoomSolution s = solveOk(project);
  for (const PickResidual& r : s.picks) {
    const bool misclicked = r.primitive_id == 3 && r.pick_index == 1;
    EXPECT_EQ(r.outlier, misclicked) << "primitive " << r.primitive_id << " pick " << r.pick_index;
    if (misclicked) {
      EXPECT_GT(r.residual_deg, 2.0);
    }
  }
  bool warned = false;
  for (const std::string& w : s.warnings) warned |= w.find("wall 3: pick 1 is an outlier") == 0;
  EXPECT_TRUE(warned);
  const SolvedPrimitive* solved = findSolved(s, 3);
  ASSERT_NE(solved, nullptr);
  EXPECT_NEAR(solved->offset.metres, t.x_hi, 0.01);
  EXPECT_LT(worstRoomRelative(s, t), 0.01);
}

TEST(RoomSolve, WallExtentsWithoutANeighbourOrACeiling) {
  const RoomTruth t;
  Project project = syntheticProject({});
  // No wall x = x_hi (id 3), no ceiling and no ceiling_edge picks.
  std::erase_if(project.primitives,
                [](const Primitive& p) { return p.id == 3 || p.kind == PrimitiveKind::kCeiling; });
  for (Primitive& p : project.primitives) {
    if (p.kind == PrimitiveKind::kWall) p.picks.resize(2);
  }
  const RoomSolution s = solveOk(project);
  EXPECT_EQ(s.room.width.metres, 0.0);  // a pair of opposite walls is missing
  EXPECT_NEAR(s.room.length.metres, t.y_hi - t.y_lo, 1e-6);
  EXPECT_EQ(s.room.height.metres, 0.0);
  const SolvedPrimitive* wall = findSolved(s, 4);  // y = y_lo, its X neighbour at x_hi missing
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(wall->min.x, t.x_lo, 1e-6);
  EXPECT_NEAR(wall->max.x, t.x_lo + 0.7 * (t.x_hi - t.x_lo), 1e-6);  // its farthest foot pick
  // Without a ceiling the walls reach 10 % above the highest solved point (the door's top).
  EXPECT_NEAR(wall->max.z, 2.0 * 1.1, 1e-6);
  EXPECT_NEAR(wall->min.z, 0.0, 1e-12);
}

TEST(RoomSolve, WithoutUncertaintiesTheSigmasAreZero) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  RoomSolveOptions options;
  options.uncertainties = false;
  const RoomSolution s = solveOk(syntheticProject(o), options);
  EXPECT_EQ(s.room.width.sigma_m, 0.0);
  EXPECT_GT(s.room.width.metres, 4.0);
  for (const SolvedPrimitive& p : s.primitives) EXPECT_EQ(p.size[0].sigma_m, 0.0);
}

// The rank-deficient covariance's fallback (dense SVD inside Ceres), which only a damaged
// project reached: in the sample, one wall pick's x component replaced by 1e-320 (read as 0)
// leaves a parameter undetermined. Under AddressSanitizer this freed Eigen memory the wrong way
// (issue 9); now it solves, warns and gives finite sigmas.
TEST(RoomSolve, RankDeficientCovarianceFallsBackToThePseudoInverse) {
  Expected<Project> project = loadProject(test::samplePath("projects/hotel-room.relume.json"));
  ASSERT_TRUE(project) << project.error().message;
  glm::dvec3& dir = project->primitives[3].picks[1].dir;
  dir.x = 0.0;
  dir = glm::normalize(dir);
  Expected<RoomSolution> s = solveRoom(project->roomInputs());
  ASSERT_TRUE(s) << s.error().message;
  std::string warnings;
  for (const std::string& w : s->warnings) warnings += w + "\n";
  EXPECT_THAT(warnings, HasSubstr("rank-deficient covariance")) << warnings;
  EXPECT_TRUE(std::isfinite(s->room.width.sigma_m));
  EXPECT_TRUE(std::isfinite(s->room.length.sigma_m));
  EXPECT_TRUE(std::isfinite(s->room.height.sigma_m));
  for (const SolvedPrimitive& p : s->primitives) {
    for (const Dimension& d : p.size) EXPECT_TRUE(std::isfinite(d.sigma_m) && d.sigma_m >= 0.0);
  }
}

TEST(RoomSolve, RectanglesOnEverySupport) {
  const RoomTruth t;
  synthetic::SyntheticRoom room(t, {});
  Project project = room.project();
  const auto rectangle = [&](int id, SupportRef support, glm::dvec3 a, glm::dvec3 b) {
    Primitive r;
    r.id = id;
    r.kind = PrimitiveKind::kRectangle;
    r.support = support;
    r.picks = {room.pick(a, PickRole::kCorner, 0), room.pick(b, PickRole::kCorner, 1)};
    project.primitives.push_back(r);
  };
  rectangle(40, {}, {-1.0, -1.0, 0.0}, {-0.2, -0.4, 0.0});  // a rug
  rectangle(41, {SupportRef::Kind::kCeiling, -1}, {-0.6, 0.5, t.height}, {0.4, 1.1, t.height});
  rectangle(42, {SupportRef::Kind::kBoxTop, 11}, {0.7, -1.1, 0.75}, {0.75, -0.6, 0.75});  // a book
  rectangle(43, {SupportRef::Kind::kWall, 3}, {t.x_hi, -0.5, 0.8}, {t.x_hi, 0.7, 1.6});   // window
  const RoomSolution s = solveOk(project);
  const auto check = [&](int id, glm::dvec3 lo, glm::dvec3 hi, glm::dvec3 normal) {
    const SolvedPrimitive* r = findSolved(s, id);
    ASSERT_NE(r, nullptr) << id;
    EXPECT_NEAR(glm::length(r->min - lo), 0.0, 1e-6) << id;
    EXPECT_NEAR(glm::length(r->max - hi), 0.0, 1e-6) << id;
    EXPECT_EQ(r->normal, normal) << id;
  };
  check(40, {-1.0, -1.0, 0.0}, {-0.2, -0.4, 0.0}, {0, 0, 1});
  check(41, {-0.6, 0.5, t.height}, {0.4, 1.1, t.height}, {0, 0, -1});
  check(42, {0.7, -1.1, 0.75}, {0.75, -0.6, 0.75}, {0, 0, 1});
  check(43, {t.x_hi, -0.5, 0.8}, {t.x_hi, 0.7, 1.6}, {-1, 0, 0});
  EXPECT_NEAR(findSolved(s, 43)->size[0].metres, 1.2, 1e-6);  // u = y on an X wall
  EXPECT_NEAR(findSolved(s, 43)->size[1].metres, 0.8, 1e-6);  // v = z
}

TEST(RoomSolve, WallSeenOnlyAlongItsHead) {
  const RoomTruth t;
  synthetic::SyntheticRoom room(t, {});
  Project project = room.project();
  Primitive* wall = findPrimitive(project, 3);
  ASSERT_NE(wall, nullptr);
  wall->picks = {room.pick({t.x_hi, -0.6, t.height}, PickRole::kCeilingEdge),
                 room.pick({t.x_hi, 1.2, t.height}, PickRole::kCeilingEdge)};
  const RoomSolution s = solveOk(project);
  EXPECT_NEAR(findSolved(s, 3)->offset.metres, t.x_hi, 1e-6);
  EXPECT_NEAR(s.room.width.metres, 4.2, 1e-6);
}

TEST(RoomSolve, LinesAloneSolveTheRotation) {
  Project project = syntheticProject({});
  project.primitives.clear();
  const RoomSolution s = solveOk(project);
  EXPECT_LT(rotationErrorDeg(s.world_from_probe, RoomTruth{}.world_from_probe), 1e-6);
  EXPECT_TRUE(s.primitives.empty());
  EXPECT_EQ(s.room.width.metres, 0.0);
  EXPECT_DOUBLE_EQ(s.probe_height.metres, 1.3);
  EXPECT_EQ(s.line_residual_deg.size(), project.lines.size());
  const nlohmann::json report = nlohmann::json::parse(roomReportJson(s, project.roomInputs()));
  EXPECT_TRUE(report.at("primitives").empty());
}

// --- Input errors ---------------------------------------------------------------------------

TEST(RoomSolve, InputErrorsNameThePrimitiveAndPick) {
  const Project base = syntheticProject({});
  {
    Project p = base;
    findPrimitive(p, 11)->picks.erase(findPrimitive(p, 11)->picks.begin() + 1);  // corner 1
    findPrimitive(p, 11)->picks.erase(findPrimitive(p, 11)->picks.begin() + 1);  // corner 3
    EXPECT_THAT(solveError(p),
                HasSubstr("box 11: its x extent is undetermined (corners given: 0): pick a corner "
                          "with a different x (corner 1 or 3) or snap it to a wall on the X axis"));
  }
  {
    Project p = base;
    Primitive* door = findPrimitive(p, 20);
    door->picks.resize(1);
    EXPECT_THAT(solveError(p),
                HasSubstr("rectangle 20: its y extent is undetermined (corners given: 0): pick "
                          "a corner with a different y (corner 1 or 3)"));
  }
  {
    Project p = base;
    findPrimitive(p, 11)->picks[3].corner = 4;
    EXPECT_THAT(solveError(p), HasSubstr("box 11: pick 3 names corner 4"));
  }
  {
    Project p = base;
    Primitive* box = findPrimitive(p, 11);
    box->picks.resize(3);  // no top pick
    EXPECT_THAT(solveError(p), HasSubstr("box 11: no top pick"));
  }
  {
    Project p = base;
    findPrimitive(p, 12)->support.primitive_id = 77;
    EXPECT_THAT(solveError(p), HasSubstr("box 12: its support names primitive 77, which does "
                                         "not exist"));
  }
  {
    Project p = base;
    findPrimitive(p, 12)->support.primitive_id = 3;
    EXPECT_THAT(solveError(p), HasSubstr("box 12: its support (box_top) names wall 3, not a box"));
  }
  {
    Project p = base;
    findPrimitive(p, 20)->support.primitive_id = 11;
    EXPECT_THAT(solveError(p), HasSubstr("rectangle 20: its support (wall) names box 11"));
  }
  {
    Project p = base;
    findPrimitive(p, 10)->snaps[0].wall_id = 11;
    EXPECT_THAT(solveError(p), HasSubstr("box 10: it is snapped to primitive 11, which is a box"));
  }
  {
    Project p = base;
    findPrimitive(p, 11)->support = {SupportRef::Kind::kBoxTop, 12};  // 11 on 12 on 11
    EXPECT_THAT(solveError(p), HasSubstr("a cycle"));
  }
  {
    Project p = base;
    p.primitives.erase(p.primitives.begin() + 1);  // the ceiling
    p.scale.reset();
    EXPECT_THAT(solveError(p), HasSubstr("wall 2: pick 2 is a ceiling_edge pick, but the project "
                                         "has no ceiling primitive"));
  }
  {
    Project p = base;
    p.primitives.erase(p.primitives.begin() + 1);
    for (Primitive& prim : p.primitives) {
      if (prim.kind == PrimitiveKind::kWall) prim.picks.resize(2);
    }
    p.scale = KnownDistance{ScaleKind::kFloorToCeiling, 2.6};
    EXPECT_THAT(solveError(p), HasSubstr("scale: floor_to_ceiling needs a ceiling primitive"));
  }
  {
    Project p = base;
    for (Primitive& prim : p.primitives) {
      if (prim.kind == PrimitiveKind::kWall) prim.picks.resize(2);  // no ceiling_edge picks
    }
    EXPECT_THAT(solveError(p), HasSubstr("ceiling 1: no ceiling_edge pick"));
  }
  {
    Project p = base;
    findPrimitive(p, 3)->picks.clear();
    EXPECT_THAT(solveError(p), HasSubstr("wall 3: no floor_edge pick places it"));
  }
  {
    Project p = base;
    findPrimitive(p, 3)->picks[0].role = PickRole::kCorner;
    EXPECT_THAT(solveError(p), HasSubstr("wall 3: pick 0 is a corner pick"));
  }
  {
    Project p = base;
    p.lines.resize(4);  // only axis X
    EXPECT_THAT(solveError(p), HasSubstr("calibration"));
  }
}

TEST(RoomSolve, OptionsOutOfRangeArePreconditionErrors) {
  RoomSolveOptions options;
  EXPECT_TRUE(options.check());
  options.pick_sigma_deg = 0.0;
  EXPECT_FALSE(options.check());
  EXPECT_THROW((void)solveRoom(syntheticProject({}).roomInputs(), options), PreconditionError);
  options = {};
  options.max_iterations = -1;
  EXPECT_FALSE(options.check());
  options = {};
  options.calibration.min_spread_deg = 0.0;
  EXPECT_FALSE(options.check());
}

// --- Helpers and report ---------------------------------------------------------------------

TEST(RoomSolve, PreviewHelpersUseTheSolvedRoom) {
  const RoomTruth t;
  synthetic::SyntheticRoom room(t, {});
  const RoomSolution s = solveOk(room.project());
  EXPECT_EQ(probeCentre(s), glm::dvec3(0.0, 0.0, s.probe_height.metres));
  const glm::dvec3 floor_point(0.7, -0.3, 0.0);
  Expected<glm::dvec3> hit = pointOnSupport(s, {}, room.direction(floor_point));
  ASSERT_TRUE(hit.ok()) << hit.error().message;
  EXPECT_NEAR(glm::length(*hit - floor_point), 0.0, 1e-6);
  const glm::dvec3 wall_point(t.x_hi, 0.5, 1.7);
  hit = pointOnSupport(s, {SupportRef::Kind::kWall, 3}, room.direction(wall_point));
  ASSERT_TRUE(hit.ok()) << hit.error().message;
  EXPECT_NEAR(glm::length(*hit - wall_point), 0.0, 1e-6);
  const glm::dvec3 table_top(1.0, -0.9, 0.75);
  hit = pointOnSupport(s, {SupportRef::Kind::kBoxTop, 11}, room.direction(table_top));
  ASSERT_TRUE(hit.ok()) << hit.error().message;
  EXPECT_NEAR(glm::length(*hit - table_top), 0.0, 1e-6);
  const glm::dvec3 ceiling_point(-1.0, 1.0, t.height);
  hit = pointOnSupport(s, {SupportRef::Kind::kCeiling, -1}, room.direction(ceiling_point));
  ASSERT_TRUE(hit.ok()) << hit.error().message;
  EXPECT_NEAR(glm::length(*hit - ceiling_point), 0.0, 1e-6);
  // Misses and missing supports.
  EXPECT_THAT(pointOnSupport(s, {}, room.direction(ceiling_point)).error().message,
              HasSubstr("the pick points above the horizon"));
  EXPECT_THAT(
      pointOnSupport(s, {SupportRef::Kind::kBoxTop, 99}, room.direction(table_top)).error().message,
      HasSubstr("box 99"));
  // A height pick above a base corner.
  const glm::dvec3 base(0.6, -1.2, 0.0);
  Expected<glm::dvec3> above = pointAboveBase(s, base, room.direction({0.6, -1.2, 0.75}));
  ASSERT_TRUE(above.ok()) << above.error().message;
  EXPECT_NEAR(above->z, 0.75, 1e-6);
  EXPECT_NEAR(above->x, 0.6, 1e-12);
  EXPECT_FALSE(pointAboveBase(s, {0.0, 0.0, 0.0},
                              glm::transpose(t.world_from_probe) * glm::dvec3(0.0, 0.0, -1.0))
                   .ok());
  // Bounds corners.
  const SolvedPrimitive* table = findSolved(s, 11);
  ASSERT_NE(table, nullptr);
  EXPECT_NEAR(boundsCorner(*table, 0).x, 0.6, 1e-6);
  EXPECT_NEAR(boundsCorner(*table, 7).z, 0.75, 1e-6);
  EXPECT_NEAR(boundsCorner(*table, 2).y, -0.5, 1e-6);
  EXPECT_THROW((void)boundsCorner(*table, 8), PreconditionError);
}

TEST(RoomSolve, ReportJsonHasTheDocumentedFields) {
  SyntheticOptions o;
  o.noise_px = 1.0;
  const Project project = syntheticProject(o);
  const RoomSolution s = solveOk(project);
  const nlohmann::json report = nlohmann::json::parse(roomReportJson(s, project.roomInputs()));
  EXPECT_EQ(report.at("format"), "relume-solve-report");
  EXPECT_EQ(report.at("version"), 1);
  EXPECT_EQ(report.at("axes").size(), 3u);
  EXPECT_EQ(report.at("axes")[2].at("axis"), "Z");
  EXPECT_EQ(report.at("world_from_probe").size(), 3u);
  EXPECT_EQ(report.at("scale").at("kind"), "probe_height");
  EXPECT_DOUBLE_EQ(report.at("probe_height").at("metres").get<double>(), 1.3);
  EXPECT_NEAR(report.at("room").at("width").at("metres").get<double>(), 4.2, 0.05);
  EXPECT_GT(report.at("room").at("width").at("sigma_m").get<double>(), 0.0);
  EXPECT_EQ(report.at("primitives").size(), project.primitives.size());
  const nlohmann::json& bed = report.at("primitives")[6];
  EXPECT_EQ(bed.at("kind"), "box");
  EXPECT_NEAR(bed.at("size").at("height").at("metres").get<double>(), 0.55, 0.02);
  EXPECT_EQ(bed.at("support").at("kind"), "floor");
  EXPECT_EQ(report.at("primitives")[2].at("axis"), "X");
  EXPECT_EQ(report.at("picks").size(), s.picks.size());
  EXPECT_EQ(report.at("picks")[0].at("role"), "floor_edge");
  EXPECT_EQ(report.at("lines").size(), project.lines.size());
  EXPECT_TRUE(report.at("residuals").contains("sigma_deg"));
  EXPECT_TRUE(report.at("warnings").is_array());
}

TEST(RoomSolve, TwentyPrimitiveRoomSolvesWellUnderAFrame) {
  // The synthetic room (11 primitives) plus nine more boxes on the floor.
  RoomTruth t;
  for (int k = 0; k < 9; ++k) {
    const double x = -2.0 + 0.42 * k, y = -1.3 + 0.1 * (k % 3);
    t.boxes.push_back({40 + k, {x, y, 0.0}, {x + 0.3, y + 0.25, 0.2 + 0.05 * k}, -1, -1});
  }
  SyntheticOptions o;
  o.noise_px = 1.0;
  o.seed = 31;
  const Project project = syntheticProject(o, t);
  EXPECT_GE(project.primitives.size(), 20u);
  solveOk(project);  // warm up
  const auto start = std::chrono::steady_clock::now();
  constexpr int kRuns = 5;
  RoomSolution s;
  for (int run = 0; run < kRuns; ++run) s = solveOk(project);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      kRuns;
  test::reportMeasured("solve_ms_20_primitives", ms);
  test::reportMeasured("solve_ms_20_primitives_reported", s.solve_ms);
  RoomSolveOptions quick;
  quick.uncertainties = false;
  const RoomSolution q = solveOk(project, quick);
  test::reportMeasured("solve_ms_20_primitives_no_uncertainties", q.solve_ms);
  EXPECT_LT(worstRoomRelative(s, t), 0.01);
}

// --- Hidden corners: boxes placed from visible corners plus wall snaps ----------------------

// Box `id`'s corner k (0..3, room_model.h) at height z.
glm::dvec3 boxCorner(const RoomTruth::Box& b, int k, double z) {
  return {k == 0 || k == 2 ? b.min.x : b.max.x, k == 0 || k == 3 ? b.min.y : b.max.y, z};
}

const RoomTruth::Box& truthBox(const RoomTruth& truth, int id) {
  for (const RoomTruth::Box& b : truth.boxes) {
    if (b.id == id) return b;
  }
  throw std::runtime_error("no box " + std::to_string(id));
}

// Replaces box `id`'s picks by base corners `corners` and top corners `tops`, seen through
// `room` (so with its noise).
void repick(synthetic::SyntheticRoom* room, Project* project, const RoomTruth& truth, int id,
            const std::vector<int>& corners, const std::vector<int>& tops) {
  const RoomTruth::Box& b = truthBox(truth, id);
  Primitive* box = findPrimitive(*project, id);
  box->picks.clear();
  for (int k : corners)
    box->picks.push_back(room->pick(boxCorner(b, k, b.min.z), PickRole::kCorner, k));
  for (int k : tops) box->picks.push_back(room->pick(boxCorner(b, k, b.max.z), PickRole::kTop, k));
}

void expectBoxNear(const RoomSolution& s, const RoomTruth::Box& b, double tolerance,
                   const std::string& what) {
  const SolvedPrimitive* p = findSolved(s, b.id);
  ASSERT_NE(p, nullptr) << what;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p->min[k], b.min[k], tolerance) << what << " min " << k;
    EXPECT_NEAR(p->max[k], b.max[k], tolerance) << what << " max " << k;
    EXPECT_NEAR(p->size[k].metres, b.max[k] - b.min[k], tolerance) << what << " size " << k;
  }
}

double worstBoxError(const RoomSolution& s, const RoomTruth::Box& b) {
  const SolvedPrimitive* p = findSolved(s, b.id);
  if (p == nullptr) return 1e9;
  double worst = 0.0;
  for (int k = 0; k < 3; ++k) {
    worst = std::max({worst, std::abs(p->min[k] - b.min[k]), std::abs(p->max[k] - b.max[k])});
  }
  return worst;
}

TEST(RoomSolve, SnappedBoxFromItsTwoFrontCornersOnly) {
  // The bed against the wall y = y_hi: its back corners 1 and 2 are hidden, so only the front
  // corners 0 and 3 and one top corner are picked; the snap supplies v_b.
  const RoomTruth truth;
  const RoomTruth::Box& bed = truthBox(truth, 10);
  for (double noise : {0.0, 1.0}) {
    double worst = 0.0;
    for (unsigned seed = 1; seed <= (noise == 0.0 ? 1u : 10u); ++seed) {
      SyntheticOptions o;
      o.noise_px = noise;
      o.seed = seed;
      synthetic::SyntheticRoom room(truth, o);
      Project p = room.project();
      repick(&room, &p, truth, 10, {0, 3}, {3});
      const RoomSolution s = solveOk(p);
      const SolvedPrimitive* solved = findSolved(s, 10);
      ASSERT_NE(solved, nullptr);
      EXPECT_DOUBLE_EQ(solved->max.y, findSolved(s, 5)->offset.metres);  // shared, exactly
      if (noise == 0.0) {
        expectBoxNear(s, bed, 1e-6, "noise-free");
        EXPECT_LT(s.rms_pick_residual_deg, 1e-6);
      } else {
        expectBoxNear(s, bed, 0.04, "1 px, seed " + std::to_string(seed));
      }
      worst = std::max(worst, worstBoxError(s, bed));
    }
    test::reportMeasured(
        std::string("front_corners_bed_worst_error_m_") + (noise == 0.0 ? "0px" : "1px"), worst);
  }
  {
    // The top above hidden corner 1 works too: its base is known once u and v are.
    SyntheticOptions o;
    synthetic::SyntheticRoom room(truth, o);
    Project p = room.project();
    repick(&room, &p, truth, 10, {0, 3}, {1});
    expectBoxNear(solveOk(p), bed, 1e-6, "top above a hidden corner");
  }
}

TEST(RoomSolve, SnapFixesTheSideOppositeTheOnlyPickedCoordinate) {
  // A box snapped to the X wall x = x_hi with picks of corners 0 and 2 only (both at u_a): u_b
  // is the wall's offset, even though no pick says which side is nearer.
  RoomTruth truth;
  truth.boxes.push_back({13, {1.3, -0.9, 0.0}, {1.8, 0.6, 0.9}, -1, 3});  // a desk on x = x_hi
  SyntheticOptions o;
  synthetic::SyntheticRoom room(truth, o);
  Project p = room.project();
  repick(&room, &p, truth, 13, {0, 2}, {0});
  const RoomSolution s = solveOk(p);
  expectBoxNear(s, truth.boxes.back(), 1e-6, "desk");
  EXPECT_DOUBLE_EQ(findSolved(s, 13)->max.x, findSolved(s, 3)->offset.metres);
}

TEST(RoomSolve, CornerBoxFromOneVisibleCornerAndATop) {
  // A wardrobe in the corner x = x_hi, y = y_hi, snapped to both walls: only its front corner 0
  // is visible, and the top above corner 3 (whose base is not picked).
  RoomTruth truth;
  truth.boxes.push_back({13, {1.2, 1.6, 0.0}, {1.8, 2.2, 2.0}, -1, 3});
  for (double noise : {0.0, 1.0}) {
    double worst = 0.0;
    for (unsigned seed = 1; seed <= (noise == 0.0 ? 1u : 10u); ++seed) {
      SyntheticOptions o;
      o.noise_px = noise;
      o.seed = seed;
      synthetic::SyntheticRoom room(truth, o);
      Project p = room.project();
      findPrimitive(p, 13)->snaps.push_back({5});
      repick(&room, &p, truth, 13, {0}, {3});
      const RoomSolution s = solveOk(p);
      const SolvedPrimitive* w = findSolved(s, 13);
      ASSERT_NE(w, nullptr);
      EXPECT_DOUBLE_EQ(w->max.x, findSolved(s, 3)->offset.metres);
      EXPECT_DOUBLE_EQ(w->max.y, findSolved(s, 5)->offset.metres);
      expectBoxNear(s, truth.boxes.back(), noise == 0.0 ? 1e-6 : 0.04,
                    "wardrobe, seed " + std::to_string(seed));
      worst = std::max(worst, worstBoxError(s, truth.boxes.back()));
    }
    test::reportMeasured(
        std::string("corner_wardrobe_worst_error_m_") + (noise == 0.0 ? "0px" : "1px"), worst);
  }
}

TEST(RoomSolve, TopPickOnAFaceFixesTheMissingSide) {
  // A desk snapped to x = x_hi seen at one floor corner (0) and the top corner at its other end
  // (2, above the unpicked base corner (u_a, v_b)): the top corner lies on the face x = u_a, so
  // it fixes v_b; the snap fixes u_b. And a wardrobe in the corner x = x_hi, y = y_hi whose one
  // picked floor corner (3) is on the X wall: the top above corner 0 fixes u_a, so the side on
  // the wall is u_b, the nearer one.
  RoomTruth truth;
  truth.boxes.push_back({13, {1.3, -0.9, 0.0}, {1.8, 0.6, 0.9}, -1, 3});
  truth.boxes.push_back({14, {1.2, 1.6, 0.0}, {1.8, 2.2, 2.0}, -1, 3});
  for (double noise : {0.0, 1.0}) {
    for (unsigned seed = 1; seed <= (noise == 0.0 ? 1u : 5u); ++seed) {
      SyntheticOptions o;
      o.noise_px = noise;
      o.seed = seed;
      synthetic::SyntheticRoom room(truth, o);
      Project p = room.project();
      findPrimitive(p, 14)->snaps.push_back({5});
      repick(&room, &p, truth, 13, {0}, {2});
      repick(&room, &p, truth, 14, {3}, {0});
      const RoomSolution s = solveOk(p);
      const double tolerance = noise == 0.0 ? 1e-6 : 0.04;
      const std::string what = std::to_string(noise) + " px, seed " + std::to_string(seed);
      expectBoxNear(s, truthBox(truth, 13), tolerance, "desk, " + what);
      expectBoxNear(s, truthBox(truth, 14), tolerance, "wardrobe, " + what);
      EXPECT_DOUBLE_EQ(findSolved(s, 13)->max.x, findSolved(s, 3)->offset.metres);
      EXPECT_DOUBLE_EQ(findSolved(s, 14)->max.x, findSolved(s, 3)->offset.metres);
      EXPECT_DOUBLE_EQ(findSolved(s, 14)->max.y, findSolved(s, 5)->offset.metres);
    }
  }
}

TEST(RoomSolve, StackedBoxOnASnappedBoxFromFrontCorners) {
  // A chest (13) on the bed (10), both against the wall y = y_hi, both placed from their front
  // corners only: the chest stands on the bed's top and shares the wall's offset.
  RoomTruth truth;
  truth.boxes.push_back({13, {-1.0, 1.8, 0.55}, {-0.4, 2.2, 0.85}, 10, 5});
  for (double noise : {0.0, 1.0}) {
    SyntheticOptions o;
    o.noise_px = noise;
    o.seed = 23;
    synthetic::SyntheticRoom room(truth, o);
    Project p = room.project();
    repick(&room, &p, truth, 10, {0, 3}, {0});
    repick(&room, &p, truth, 13, {0, 3}, {3});
    const RoomSolution s = solveOk(p);
    const SolvedPrimitive* bed = findSolved(s, 10);
    const SolvedPrimitive* chest = findSolved(s, 13);
    ASSERT_NE(bed, nullptr);
    ASSERT_NE(chest, nullptr);
    EXPECT_DOUBLE_EQ(chest->min.z, bed->max.z);
    EXPECT_DOUBLE_EQ(chest->max.y, findSolved(s, 5)->offset.metres);
    EXPECT_DOUBLE_EQ(bed->max.y, chest->max.y);
    const double tolerance = noise == 0.0 ? 1e-6 : 0.04;
    expectBoxNear(s, truthBox(truth, 10), tolerance, "bed");
    expectBoxNear(s, truth.boxes.back(), tolerance, "chest");
  }
}

TEST(RoomSolve, UndeterminedExtentsNameTheBoxAndWhatToPick) {
  const RoomTruth truth;
  SyntheticOptions o;
  synthetic::SyntheticRoom room(truth, o);
  const Project base = room.project();
  {
    Project p = base;
    findPrimitive(p, 10)->name = "bed";
    findPrimitive(p, 10)->snaps.clear();
    repick(&room, &p, truth, 10, {0, 3}, {0});
    EXPECT_EQ(solveError(p),
              "room solve: box 10 (bed): its y extent is undetermined (corners given: 0, 3): pick "
              "a corner with a different y (corner 1 or 2) or snap it to a wall on the Y axis");
  }
  {
    Project p = base;
    repick(&room, &p, truth, 11, {1, 3}, {1});  // the table: both at u_b, nothing fixes u_a
    EXPECT_THAT(solveError(p),
                HasSubstr("box 11: its x extent is undetermined (corners given: 1, 3): pick a "
                          "corner with a different x (corner 0 or 2) or snap it to a wall on the "
                          "X axis"));
  }
  {
    // The bed's picked corners are its back ones, on the wall it is snapped to: no pick says
    // where its front is.
    Project p = base;
    repick(&room, &p, truth, 10, {1, 2}, {1});
    EXPECT_THAT(solveError(p),
                HasSubstr("box 10: its y extent is undetermined (corners given: 1, 2): its picked "
                          "corners lie on wall 5, which it is snapped to; pick a corner with a "
                          "different y (corner 0 or 3)"));
  }
  {
    Project p = base;
    repick(&room, &p, truth, 10, {}, {0});
    EXPECT_THAT(solveError(p), HasSubstr("box 10: its x extent is undetermined (corners given: "
                                         "none): no corner pick places it"));
  }
  {
    Project p = base;
    findPrimitive(p, 21)->picks.resize(3);  // the picture: corners 0, 1, 2 still fix it
    solveOk(p);
    findPrimitive(p, 21)->picks.erase(findPrimitive(p, 21)->picks.begin() + 1);  // 0 and 2
    EXPECT_THAT(solveError(p), HasSubstr("rectangle 21: its x extent is undetermined (corners "
                                         "given: 0, 2): pick a corner with a different x "
                                         "(corner 1 or 3)"));
  }
}

}  // namespace
}  // namespace relume
