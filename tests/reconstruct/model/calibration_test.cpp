// Calibration from assigned room edges (reconstruct/model/calibration.h, paper section 3.1),
// checked on synthetic ground truth (COLMAP style): a known box room seen from a probe with a
// known, seeded rotation; box edges projected to probe directions, angular noise added, solved, and
// the rotation compared with the truth. Noise is stated in pixels of a 1000-pixel-wide 60-degree
// view: 1 px = 0.06 degrees per end direction (standard deviation per tangent axis).
#include "reconstruct/model/calibration.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "reconstruct/scene/synthetic_room.h"

namespace relume {
namespace {

using synthetic::kDeg;
using synthetic::kPixelDeg;
using synthetic::rotationErrorDeg;
using synthetic::rotationX;
using synthetic::rotationY;
using synthetic::rotationZ;

// A room (box, metres, world frame with the probe centre at the origin) and the probe's pose.
struct Scene {
  glm::dvec3 lo{-2.3, -1.9, -1.4};
  glm::dvec3 hi{3.1, 4.2, 1.3};
  glm::dmat3 world_from_probe{1.0};
};

class Picker {
 public:
  Picker(const Scene& scene, double noise_px, unsigned seed)
      : scene_(scene), probe_(scene.world_from_probe, glm::dvec3(0.0), noise_px, seed) {}

  // The probe-frame direction to a world point (relative to the probe centre), with noise.
  glm::dvec3 direction(const glm::dvec3& point_in_world) {
    return probe_.direction(glm::normalize(point_in_world));
  }

  // A segment over the part [f0, f1] of the edge p -> q.
  LineSegment segment(const glm::dvec3& p, const glm::dvec3& q, Axis axis, double f0 = 0.2,
                      double f1 = 0.8) {
    return {direction(p + f0 * (q - p)), direction(p + f1 * (q - p)), axis};
  }

  // The four box edges parallel to `axis`, in the order (lo,lo), (hi,lo), (lo,hi), (hi,hi) of the
  // other two coordinates.
  std::vector<LineSegment> boxEdges(Axis axis) {
    const int k = static_cast<int>(axis), u = (k + 1) % 3, w = (k + 2) % 3;
    std::vector<LineSegment> out;
    for (int j = 0; j < 4; ++j) {
      glm::dvec3 p, q;
      p[u] = q[u] = (j & 1) ? scene_.hi[u] : scene_.lo[u];
      p[w] = q[w] = (j & 2) ? scene_.hi[w] : scene_.lo[w];
      p[k] = scene_.lo[k];
      q[k] = scene_.hi[k];
      out.push_back(segment(p, q, axis));
    }
    return out;
  }

 private:
  Scene scene_;
  synthetic::NoisyProbe probe_;
};

Scene randomScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> yaw(-30.0, 30.0), tilt(-5.0, 5.0), jitter(-0.3, 0.3);
  Scene scene;
  // One draw per statement: the order in which operands are evaluated differs between compilers.
  const double yaw_deg = yaw(rng);
  const double pitch_deg = tilt(rng);
  const double roll_deg = tilt(rng);
  scene.world_from_probe = rotationZ(yaw_deg) * rotationX(pitch_deg) * rotationY(roll_deg);
  for (int k = 0; k < 3; ++k) {
    scene.lo[k] += jitter(rng);
    scene.hi[k] += jitter(rng);
  }
  return scene;
}

std::vector<LineSegment> allBoxEdges(Picker& picker) {
  std::vector<LineSegment> lines;
  for (Axis axis : {Axis::kX, Axis::kY, Axis::kZ}) {
    for (const LineSegment& s : picker.boxEdges(axis)) lines.push_back(s);
  }
  return lines;
}

bool isRotation(const glm::dmat3& r) {
  const glm::dmat3 d = glm::transpose(r) * r;
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[c][k] - (c == k ? 1.0 : 0.0)) > 1e-9) return false;
    }
  }
  return std::abs(glm::determinant(r) - 1.0) < 1e-9;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// Rotation error over 30 seeded random rooms, 4 lines per axis (the box edges; segments of 18 to
// 70 degrees, the corners' vertical edges being far and short), at each noise level. The error
// grows linearly with the noise; tolerances on the RMS over the rooms and on the worst room:
// noise-free 1e-9 deg; 0.5 px 0.05 / 0.1 deg; 1 px 0.1 / 0.2 deg (the target); 2 px 0.2 / 0.4.
TEST(Calibration, RecoversRotationFromNoisyBoxEdges) {
  struct Level {
    double noise_px, rms_tolerance_deg, max_tolerance_deg;
  };
  for (const Level level : {Level{0.0, 1e-9, 1e-9}, Level{0.5, 0.05, 0.1}, Level{1.0, 0.1, 0.2},
                            Level{2.0, 0.2, 0.4}}) {
    std::mt19937 rng(1234);
    double worst = 0.0, sum_sq = 0.0;
    constexpr int kTrials = 30;
    for (int trial = 0; trial < kTrials; ++trial) {
      const Scene scene = randomScene(rng);
      Picker picker(scene, level.noise_px, 100 + trial);
      const Expected<Calibration> result = calibrate(allBoxEdges(picker));
      ASSERT_TRUE(result.ok()) << result.error().message;
      ASSERT_TRUE(isRotation(result->world_from_probe));
      const double error = rotationErrorDeg(result->world_from_probe, scene.world_from_probe);
      worst = std::max(worst, error);
      sum_sq += error * error;
      for (const LineReport& line : result->lines) EXPECT_FALSE(line.likely_misassigned);
      for (const auto& axis : result->axes) {
        ASSERT_TRUE(axis.has_value());
        EXPECT_EQ(axis->lines_used, 4);
        EXPECT_FALSE(axis->ill_conditioned);
      }
    }
    const double rms = std::sqrt(sum_sq / kTrials);
    std::printf(
        "noise %.1f px (%.3f deg): rotation error rms %.4f deg (tol %g), max %.4f deg "
        "(tol %g)\n",
        level.noise_px, level.noise_px * kPixelDeg, rms, level.rms_tolerance_deg, worst,
        level.max_tolerance_deg);
    EXPECT_LT(rms, level.rms_tolerance_deg) << "noise " << level.noise_px << " px";
    EXPECT_LT(worst, level.max_tolerance_deg) << "noise " << level.noise_px << " px";
  }
}

// Over 20 seeded rooms at 1 px: the residuals are what the noise makes them (a segment of 18 deg
// whose ends move by 1 px, 0.06 deg, turns its great circle by up to ~0.3 deg at the vanishing
// point), the raw axes stay near square, and the report holds its invariants. One room alone
// made a tolerance depend on the noise realisation (it failed when the draws came in the other
// order), so the bounds are on the RMS over the rooms and on the worst room.
TEST(Calibration, ReportsResidualsAndNonOrthogonality) {
  std::mt19937 rng(7);
  constexpr int kTrials = 20;
  double residual_sq = 0.0, worst_residual = 0.0, worst_square = 0.0, worst_fit = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene scene = randomScene(rng);
    Picker picker(scene, 1.0, 8 + trial);
    const Expected<Calibration> result = calibrate(allBoxEdges(picker));
    ASSERT_TRUE(result.ok()) << result.error().message;
    for (int k = 0; k < 3; ++k) {
      const double residual = result->axes[k]->rms_residual_deg;
      EXPECT_GT(residual, 0.0);
      residual_sq += residual * residual;
      worst_residual = std::max(worst_residual, residual);
      worst_square = std::max(worst_square, std::abs(result->non_orthogonality_deg[k]));
      worst_fit = std::max(worst_fit, result->axis_fit_residual_deg[k]);
      EXPECT_LT(result->axes[k]->condition, 0.01);
      EXPECT_NEAR(glm::length(result->axes[k]->dir_in_probe), 1.0, 1e-12);
    }
    // The probe's tilt is the truth's (pitch and roll within 5 degrees each).
    const double true_tilt = std::acos(scene.world_from_probe[2][2]) / kDeg;
    EXPECT_NEAR(result->tilt_deg, true_tilt, 0.1) << "trial " << trial;
  }
  const double rms_residual = std::sqrt(residual_sq / (3 * kTrials));
  std::printf(
      "1 px over %d rooms: line residual rms %.4f deg, max %.4f; non-orthogonality max "
      "%.4f deg; axis fit residual max %.4f deg\n",
      kTrials, rms_residual, worst_residual, worst_square, worst_fit);
  // Measured 0.13 / 0.33, 0.42 and 0.36 deg; about 1.5 times that.
  EXPECT_LT(rms_residual, 0.2);
  EXPECT_LT(worst_residual, 0.5);
  EXPECT_LT(worst_square, 0.6);
  EXPECT_LT(worst_fit, 0.5);
}

// Looking straight at the front wall with the probe level, its horizontal edges (X) and the
// vertical edges (Z) are exactly parallel in the view: their vanishing points are at infinity.
TEST(Calibration, VanishingPointAtInfinityInTheView) {
  Scene scene;  // identity rotation
  Picker picker(scene, 0.0, 1);
  const double y = scene.hi.y;
  std::vector<LineSegment> lines;
  // All within one 60-degree view looking at the front wall: horizontal edges 57 deg long...
  for (double z : {-1.4, -0.6, 0.7, 1.3}) {
    lines.push_back(picker.segment({-2.3, y, z}, {2.3, y, z}, Axis::kX, 0.0, 1.0));
  }
  for (double x : {-2.3, -0.9, 0.5, 2.2}) {  // ...and vertical edges about 35 deg long
    lines.push_back(picker.segment({x, y, -1.4}, {x, y, 1.3}, Axis::kZ, 0.0, 1.0));
  }
  const Expected<Calibration> result = calibrate(lines);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_LT(rotationErrorDeg(result->world_from_probe, scene.world_from_probe), 1e-9);
  EXPECT_NEAR(result->axes[0]->dir_in_probe.x, 1.0, 1e-12);
  EXPECT_NEAR(result->axes[2]->dir_in_probe.z, 1.0, 1e-12);
  EXPECT_FALSE(result->axes[1].has_value());

  Picker noisy(scene, 1.0, 2);
  for (LineSegment& line : lines) {
    line.a = noisy.direction(line.a);  // world == probe here
    line.b = noisy.direction(line.b);
  }
  const Expected<Calibration> noisy_result = calibrate(lines);
  ASSERT_TRUE(noisy_result.ok()) << noisy_result.error().message;
  const double error = rotationErrorDeg(noisy_result->world_from_probe, scene.world_from_probe);
  // Two axes only, all lines in one view: looser than the whole-room 1 px tolerance.
  std::printf("vanishing points at infinity, 1 px: rotation error %.4f deg (tol 0.2)\n", error);
  EXPECT_LT(error, 0.2);
}

// Edges along Y picked only behind the probe: their vanishing direction +Y lies behind every view
// they were drawn in. The solve is unaffected and world +Y still points forward.
TEST(Calibration, VanishingPointBehindTheCamera) {
  std::mt19937 rng(99);
  Scene scene = randomScene(rng);
  Picker picker(scene, 1.0, 3);
  std::vector<LineSegment> lines = picker.boxEdges(Axis::kX);
  for (const LineSegment& s : picker.boxEdges(Axis::kZ)) lines.push_back(s);
  for (double x : {scene.lo.x, scene.hi.x}) {
    for (double z : {scene.lo.z, scene.hi.z}) {
      // Only the part of the edge behind the probe: y in [lo.y, -0.2].
      lines.push_back(picker.segment({x, scene.lo.y, z}, {x, -0.2, z}, Axis::kY, 0.0, 1.0));
    }
  }
  const Expected<Calibration> result = calibrate(lines);
  ASSERT_TRUE(result.ok()) << result.error().message;
  const glm::dvec3 y_in_probe = result->axes[1]->dir_in_probe;
  EXPECT_GT(y_in_probe.y, 0.8);  // forward, although every Y pick looks backward
  for (int i = 8; i < 12; ++i) {
    EXPECT_LT(glm::dot(lines[i].a, y_in_probe), 0.0) << "pick " << i << " should look backward";
  }
  const double error = rotationErrorDeg(result->world_from_probe, scene.world_from_probe);
  // One room at 1 px: the whole-room worst-case tolerance.
  std::printf("vanishing point behind the views, 1 px: rotation error %.4f deg (tol 0.2)\n", error);
  EXPECT_LT(error, 0.2);
}

// All X edges at practically eye height: their great circles nearly coincide.
TEST(Calibration, NearlyIdenticalGreatCirclesAreAnErrorNamingTheLines) {
  Scene scene;
  Picker picker(scene, 0.0, 4);
  std::vector<LineSegment> lines = picker.boxEdges(Axis::kZ);  // lines 0-3
  const double y = scene.hi.y;
  for (double z : {-0.005, 0.0, 0.004, 0.01}) {  // lines 4-7: within 0.2 deg of the horizon
    lines.push_back(picker.segment({-2.0, y, z}, {2.0, y, z}, Axis::kX));
  }
  const Expected<Calibration> result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  const std::string& message = result.error().message;
  std::printf("nearly identical great circles: %s\n", message.c_str());
  EXPECT_TRUE(contains(message, "axis X (lines 4, 5, 6, 7)")) << message;
  EXPECT_TRUE(contains(message, "undetermined")) << message;
}

// Moderately parallel great circles (a few degrees of fan): solved, but reported.
TEST(Calibration, FewDegreesOfFanIsReportedIllConditioned) {
  Scene scene;
  Picker picker(scene, 0.0, 5);
  std::vector<LineSegment> lines = picker.boxEdges(Axis::kZ);
  const double y = scene.hi.y;
  for (double z : {-0.05, 0.0, 0.05, 0.1}) {  // about 2.8 degrees of fan
    lines.push_back(picker.segment({-2.0, y, z}, {2.0, y, z}, Axis::kX));
  }
  const Expected<Calibration> result = calibrate(lines);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_TRUE(result->axes[0]->ill_conditioned);
  EXPECT_LT(result->axes[0]->spread_deg, 5.0);
  EXPECT_FALSE(result->axes[2]->ill_conditioned);
}

// A Z edge assigned to X, as the fifth X line (index 4): flagged, dropped, rotation unharmed.
TEST(Calibration, MisassignedLineIsFlaggedAndIgnored) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 10; ++trial) {
    const Scene scene = randomScene(rng);
    Picker picker(scene, 1.0, 500 + trial);
    std::vector<LineSegment> lines = picker.boxEdges(Axis::kX);
    LineSegment wrong = picker.boxEdges(Axis::kZ)[trial % 4];
    wrong.axis = Axis::kX;
    lines.push_back(wrong);
    for (Axis axis : {Axis::kY, Axis::kZ}) {
      for (const LineSegment& s : picker.boxEdges(axis)) lines.push_back(s);
    }
    std::vector<LineSegment> clean = lines;
    clean.erase(clean.begin() + 4);
    const Expected<Calibration> clean_result = calibrate(clean);
    ASSERT_TRUE(clean_result.ok()) << clean_result.error().message;
    const Expected<Calibration> result = calibrate(lines);
    ASSERT_TRUE(result.ok()) << result.error().message;
    for (const LineReport& line : result->lines) {
      EXPECT_EQ(line.likely_misassigned, line.index == 4)
          << "trial " << trial << " line " << line.index << " residual " << line.residual_deg;
    }
    EXPECT_GT(result->lines[4].residual_deg, 5.0);
    EXPECT_EQ(result->lines[4].weight, 0.0);
    EXPECT_EQ(result->axes[0]->lines_used, 4);
    // The same rotation as without the wrong line, so within the 1 px whole-room tolerance.
    const double error = rotationErrorDeg(result->world_from_probe, scene.world_from_probe);
    const double change =
        rotationErrorDeg(result->world_from_probe, clean_result->world_from_probe);
    EXPECT_LT(change, 1e-9) << "trial " << trial;
    EXPECT_LT(error, 0.2) << "trial " << trial;
    if (trial == 0) {
      std::printf(
          "misassigned line: residual %.1f deg, rotation error %.4f deg (tol 0.2), "
          "%.1e deg from the solve without it\n",
          result->lines[4].residual_deg, error, change);
    }
  }
}

// Two axes carry less information than three: over 20 seeded rooms at 1 px, with each axis
// missing in turn, the RMS and worst rotation error against the three-axis 0.1 / 0.2 deg
// (measured 0.16 / 0.43 deg).
TEST(Calibration, TwoAxesSuffice) {
  std::mt19937 rng(31);
  constexpr int kTrials = 20;
  constexpr double kRmsTolerance = 0.25, kMaxTolerance = 0.6;
  double sum_sq = 0.0, worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene scene = randomScene(rng);
    for (int missing = 0; missing < 3; ++missing) {
      Picker picker(scene, 1.0, 40 + 3 * trial + missing);
      std::vector<LineSegment> lines;
      for (int k = 0; k < 3; ++k) {
        if (k == missing) continue;
        for (const LineSegment& s : picker.boxEdges(static_cast<Axis>(k))) lines.push_back(s);
      }
      const Expected<Calibration> result = calibrate(lines);
      ASSERT_TRUE(result.ok()) << result.error().message;
      EXPECT_FALSE(result->axes[missing].has_value());
      EXPECT_TRUE(isRotation(result->world_from_probe));
      const double error = rotationErrorDeg(result->world_from_probe, scene.world_from_probe);
      sum_sq += error * error;
      worst = std::max(worst, error);
    }
  }
  const double rms = std::sqrt(sum_sq / (3 * kTrials));
  std::printf(
      "two axes, 1 px, %d rooms x 3: rotation error rms %.4f deg (tol %g), max %.4f deg "
      "(tol %g)\n",
      kTrials, rms, kRmsTolerance, worst, kMaxTolerance);
  EXPECT_LT(rms, kRmsTolerance);
  EXPECT_LT(worst, kMaxTolerance);
}

// The probe turned round (yaw 180 - 20 deg) so the room's front is behind it: segments straddle
// the lat-long seam (-Y). The convention then names the room's -Y as world +Y (nearest the
// probe's forward), a 180-degree turn about Z of the truth.
TEST(Calibration, PicksAcrossTheSeamAndNearThePoles) {
  Scene scene;
  scene.world_from_probe = rotationZ(160.0) * rotationX(3.0);
  Picker picker(scene, 0.5, 6);
  std::vector<LineSegment> lines = allBoxEdges(picker);
  int across_seam = 0;
  for (const LineSegment& line : lines) {
    // Segments whose ends lie on both sides of the seam (behind, x changes sign).
    if (line.a.y < 0 && line.b.y < 0 && line.a.x * line.b.x < 0) ++across_seam;
  }
  EXPECT_GE(across_seam, 2);
  // A thin vertical pole 0.1 m from the probe, picked from 85 deg below to 85 deg above, and a
  // ceiling beam along X passing 0.05 m from the zenith.
  lines.push_back(picker.segment({0.0, 0.1, -1.14}, {0.0, 0.1, 1.14}, Axis::kZ, 0.0, 1.0));
  lines.push_back(picker.segment({-0.3, 0.05, 1.3}, {0.3, 0.05, 1.3}, Axis::kX, 0.0, 1.0));
  EXPECT_GT(std::abs(lines.back().a.z), 0.95);
  const Expected<Calibration> result = calibrate(lines);
  ASSERT_TRUE(result.ok()) << result.error().message;
  const glm::dmat3 expected = rotationZ(180.0) * scene.world_from_probe;
  const double error = rotationErrorDeg(result->world_from_probe, expected);
  std::printf("across the seam and near the poles, 0.5 px: rotation error %.4f deg (tol 0.1)\n",
              error);
  EXPECT_LT(error, 0.1);
  for (const LineReport& line : result->lines) EXPECT_FALSE(line.likely_misassigned);
}

TEST(Calibration, ZeroLengthAndOppositeSegmentsAreErrorsNamingTheLine) {
  Picker picker(Scene{}, 0.0, 7);
  std::vector<LineSegment> lines = allBoxEdges(picker);
  lines[6].b = lines[6].a;  // zero length
  Expected<Calibration> result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(contains(result.error().message, "line 6 (axis Y)")) << result.error().message;
  EXPECT_TRUE(contains(result.error().message, "coincide")) << result.error().message;

  lines[6].b = -lines[6].a;  // antipodal: no unique great circle
  lines[9].a = glm::dvec3(0.0);
  result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(contains(result.error().message, "line 6 (axis Y)")) << result.error().message;
  EXPECT_TRUE(contains(result.error().message, "opposite")) << result.error().message;
  EXPECT_TRUE(contains(result.error().message, "line 9 (axis Z)")) << result.error().message;
}

TEST(Calibration, TooFewLinesOrAxesAreErrorsNamingTheLines) {
  Picker picker(Scene{}, 0.0, 8);
  std::vector<LineSegment> lines = allBoxEdges(picker);
  lines.resize(9);  // X: 0-3, Y: 4-7, Z: only line 8
  Expected<Calibration> result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(contains(result.error().message, "axis Z (line 8)")) << result.error().message;

  lines.resize(4);  // X only
  result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(contains(result.error().message, "axis X (lines 0, 1, 2, 3)"))
      << result.error().message;
  EXPECT_FALSE(calibrate({}).ok());

  // Lines with ids (a project's) are named by their ids, as the window's line list shows them.
  for (int i = 0; i < 4; ++i) lines[i].id = 10 + i;
  result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(contains(result.error().message, "axis X (lines 10, 11, 12, 13)"))
      << result.error().message;
}

// X edges also assigned, by mistake, to Y: the two axes' vanishing directions coincide.
TEST(Calibration, CoincidingAxesAreAnErrorNamingBoth) {
  Picker picker(Scene{}, 0.5, 9);
  std::vector<LineSegment> lines = picker.boxEdges(Axis::kX);
  for (LineSegment s : picker.boxEdges(Axis::kX)) {
    s.axis = Axis::kY;
    lines.push_back(s);
  }
  for (const LineSegment& s : picker.boxEdges(Axis::kZ)) lines.push_back(s);
  const Expected<Calibration> result = calibrate(lines);
  ASSERT_FALSE(result.ok());
  const std::string& message = result.error().message;
  std::printf("coinciding axes: %s\n", message.c_str());
  EXPECT_TRUE(contains(message, "axis X (lines 0, 1, 2, 3)")) << message;
  EXPECT_TRUE(contains(message, "axis Y (lines 4, 5, 6, 7)")) << message;
}

TEST(Calibration, OptionsCheckThemselves) {
  EXPECT_TRUE(CalibrationOptions{}.check());
  CalibrationOptions bad;
  bad.min_axis_separation_deg = 0.0;
  EXPECT_FALSE(bad.check());
  EXPECT_THROW((void)calibrate({}, bad), PreconditionError);
}

TEST(FloorPicks, IntersectAnalytically) {
  const glm::dmat3 world_from_probe = rotationZ(30.0);
  // In world: 45 degrees down towards world +Y, probe 1.5 m above the floor.
  const glm::dvec3 dir_in_world = glm::normalize(glm::dvec3(0.0, 1.0, -1.0));
  const glm::dvec3 dir_in_probe = glm::transpose(world_from_probe) * dir_in_world;
  const Expected<glm::dvec3> hit =
      intersectHorizontalPlane(world_from_probe, dir_in_probe, -1.5, 0);
  ASSERT_TRUE(hit.ok()) << hit.error().message;
  EXPECT_NEAR(hit->x, 0.0, 1e-12);
  EXPECT_NEAR(hit->y, 1.5, 1e-12);
  EXPECT_NEAR(hit->z, -1.5, 1e-12);
  const Expected<glm::dvec3> floor = floorPointInWorld(world_from_probe, dir_in_probe, 1.5, 0);
  ASSERT_TRUE(floor.ok());
  EXPECT_NEAR(floor->z, 0.0, 1e-12);
  EXPECT_NEAR(floor->y, 1.5, 1e-12);
  // The same direction flipped meets a ceiling 1 m above.
  const Expected<glm::dvec3> ceiling =
      intersectHorizontalPlane(world_from_probe, -dir_in_probe, 1.0, 1);
  ASSERT_TRUE(ceiling.ok());
  EXPECT_NEAR(ceiling->y, -1.0, 1e-12);
}

TEST(FloorPicks, NearOrAboveTheHorizonAreErrorsNamingThePick) {
  const glm::dmat3 identity(1.0);
  const glm::dvec3 grazing(0.0, std::cos(0.3 * kDeg), -std::sin(0.3 * kDeg));
  Expected<glm::dvec3> hit = intersectHorizontalPlane(identity, grazing, -1.5, 7);
  ASSERT_FALSE(hit.ok());
  EXPECT_EQ(hit.error().message,
            "pick 7 is too close to the horizon (0.3 deg) to place on the floor");
  const glm::dvec3 above(0.0, std::cos(10.0 * kDeg), std::sin(10.0 * kDeg));
  hit = intersectHorizontalPlane(identity, above, -1.5, 8);
  ASSERT_FALSE(hit.ok());
  EXPECT_TRUE(contains(hit.error().message, "pick 8 points above the horizon"))
      << hit.error().message;
  hit = intersectHorizontalPlane(identity, {0.0, 1.0, 0.0}, -1.5, 9);  // exactly parallel
  ASSERT_FALSE(hit.ok());
  EXPECT_TRUE(contains(hit.error().message, "pick 9")) << hit.error().message;
  hit = intersectHorizontalPlane(identity, glm::dvec3(0.0), -1.5, 10);
  ASSERT_FALSE(hit.ok());
  EXPECT_TRUE(contains(hit.error().message, "pick 10")) << hit.error().message;
  // 1 degree below the horizon is allowed: 1.5 m / tan(1 deg) away.
  const glm::dvec3 low(0.0, std::cos(1.0 * kDeg), -std::sin(1.0 * kDeg));
  hit = intersectHorizontalPlane(identity, low, -1.5, 11);
  ASSERT_TRUE(hit.ok()) << hit.error().message;
  EXPECT_NEAR(hit->y, 1.5 / std::tan(1.0 * kDeg), 1e-9);
}

TEST(Scale, FromTwoFloorPoints) {
  const glm::dmat3 world_from_probe = rotationZ(-12.0) * rotationX(2.0);
  const double height = 1.7;
  // Two floor points 2.5 m apart, seen from a probe 1.7 m up.
  const glm::dvec3 p(0.4, 2.0, -height), q(-1.1, 0.0, -height);
  const glm::dvec3 pick_p = glm::transpose(world_from_probe) * glm::normalize(p);
  const glm::dvec3 pick_q = glm::transpose(world_from_probe) * glm::normalize(q);
  const Expected<double> scale =
      scaleFromTwoPoints(world_from_probe, pick_p, 3, pick_q, 4, glm::length(p - q));
  ASSERT_TRUE(scale.ok()) << scale.error().message;
  EXPECT_NEAR(*scale, height, 1e-12);  // the recovered probe height
  EXPECT_NEAR(*scaleFromProbeHeight(1.7), 1.7, 0.0);
  EXPECT_FALSE(scaleFromProbeHeight(0.0).ok());
}

TEST(Scale, ZeroNegativeOrDegenerateDistancesAreErrorsNamingThePicks) {
  const glm::dmat3 identity(1.0);
  const glm::dvec3 a = glm::normalize(glm::dvec3(0.3, 1.0, -1.0));
  const glm::dvec3 b = glm::normalize(glm::dvec3(-0.5, 1.0, -0.8));
  for (double distance : {0.0, -2.0, std::nan("")}) {
    const Expected<double> scale = scaleFromTwoPoints(identity, a, 3, b, 4, distance);
    ASSERT_FALSE(scale.ok());
    EXPECT_TRUE(contains(scale.error().message, "picks 3 and 4")) << scale.error().message;
  }
  Expected<double> scale = scaleFromTwoPoints(identity, a, 3, a, 4, 1.0);
  ASSERT_FALSE(scale.ok());
  EXPECT_TRUE(contains(scale.error().message, "coincide")) << scale.error().message;
  const glm::dvec3 up = glm::normalize(glm::dvec3(0.0, 1.0, 0.5));
  scale = scaleFromTwoPoints(identity, a, 3, up, 4, 1.0);
  ASSERT_FALSE(scale.ok());
  EXPECT_TRUE(contains(scale.error().message, "pick 4")) << scale.error().message;
}

}  // namespace
}  // namespace relume
