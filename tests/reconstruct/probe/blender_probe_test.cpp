// Mirror-ball conversion against a ground truth nobody here wrote (DESIGN.md section 5): Blender
// Cycles renders of one closed room seen in a chrome ball by an orthographic and by a perspective
// camera, and by an equirectangular camera at the ball's centre with the ball hidden from camera
// rays (tools/blender/make_probe_fixtures.py; frames and parameters in probe_fixtures.json).
//
// The converted maps are compared with the panorama where the conversion's confidence is > 0.5,
// on averages over 64 x 32 cells (5.6 degrees, 16 x 16 panorama pixels), solid-angle weighted: the
// ball reflects from its surface while the panorama looks from its centre, a parallax of up to 3.5
// degrees (mean 1.9, see the sidecar), which moves sharp edges by a few pixels; it is most of the
// remaining error, concentrated near the rim (measurements in tools/blender/README.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <nlohmann/json.hpp>

#include "reconstruct/base/image.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_mapping.h"
#include "support/test_support.h"

namespace relume {
namespace {

using nlohmann::json;

constexpr int kCellsAcross = 64;          // comparison grid: 64 x 32 cells of 5.6 degrees
constexpr float kConfidenceFloor = 0.5f;  // compare only where the conversion is trusted
// Tolerances, from the measured errors (printed by each test) with a margin for the render's
// sample noise and for reasonable changes in the filtering of the conversion.
// Measured with the exact circles: orthographic 0.042 / 0.151, perspective 0.046 / 0.149 (mean
// relative / RMS log). The orthographic model on the perspective photograph gives 0.17 / 0.38 and
// fails both. Most of the error is parallax, near the rim: a ball 5 times smaller halves the
// mean error and cuts the RMS log error to 0.044 (tools/blender/README.md).
constexpr double kMeanRelativeTolerance = 0.08;  // mean |L - L_true| / L_true over cells
constexpr double kRmsLogTolerance = 0.22;        // RMS of ln(L / L_true) over cells
constexpr double kMinCoverage = 0.60;            // fraction of the sphere compared
// With a detected circle. Near the rim the mapping is steep, so a circle 1 px too small costs
// about +0.017 / +0.058 and 2 px +0.039 / +0.117 (measured on the perspective photograph); these
// tolerances allow the detection tolerance below.
constexpr float kCircleTolerancePx = 1.5f;  // the silhouette's edge is sharp (1.5 px filter)
constexpr double kDetectedMeanRelativeTolerance = 0.10;
constexpr double kDetectedRmsLogTolerance = 0.32;

struct Fixtures {
  json sidecar;
  Image ortho;
  Image perspective;
  Image equirect;
  glm::mat3 probe_from_mapping{1.0f};
};

Image load(const std::string& name) {
  const auto loaded = readImage(test::fixturePath("blender/" + name));
  if (!loaded.ok()) throw std::runtime_error(loaded.error().message);
  return loaded->image;
}

// Loaded once: every test reads the same three renders.
const Fixtures& fixtures() {
  static const Fixtures loaded = [] {
    Fixtures f;
    std::ifstream in(test::fixturePath("blender/probe_fixtures.json"));
    f.sidecar = json::parse(in);
    f.ortho = load(f.sidecar["mirror_ortho"]["file"].get<std::string>());
    f.perspective = load(f.sidecar["mirror_perspective"]["file"].get<std::string>());
    f.equirect = load(f.sidecar["equirect"]["file"].get<std::string>());
    // The ball reflects a known fraction of the light (a user calibrates this once per ball).
    const float reflectance = f.sidecar["sphere"]["reflectance"].get<float>();
    for (Image* ball : {&f.ortho, &f.perspective}) {
      for (glm::vec3& p : ball->pixels) p /= reflectance;
    }
    // The sidecar gives the mirror ball's native axes (image right, view direction, image up)
    // in the probe frame: they are the columns of probe_from_mapping.
    const json& columns = f.sidecar["frames"]["probe_from_mapping_columns"];
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) f.probe_from_mapping[c][r] = columns[c][r].get<float>();
    }
    return f;
  }();
  return loaded;
}

BallCircle circleOf(const json& camera) {
  BallCircle circle;
  circle.centre = {camera["circle"]["centre"][0].get<float>(),
                   camera["circle"]["centre"][1].get<float>()};
  circle.radius = camera["circle"]["radius"].get<float>();
  return circle;
}

ProbeGeometry orthoGeometry(const Image& image, const BallCircle& circle) {
  ProbeGeometry g;
  g.mapping = ProbeMapping::kMirrorBallOrthographic;
  g.width = image.width;
  g.height = image.height;
  g.circle = circle;
  g.probe_from_mapping = fixtures().probe_from_mapping;
  return g;
}

ProbeGeometry perspectiveGeometry(const Image& image, const BallCircle& circle) {
  ProbeGeometry g = orthoGeometry(image, circle);
  g.mapping = ProbeMapping::kMirrorBallPerspective;
  g.camera_fov_y_deg = fixtures().sidecar["mirror_perspective"]["fov_y_deg"].get<float>();
  return g;
}

// Converts to the panorama's size, or `downscale` times smaller.
EnvironmentMap convert(const Image& probe, const ProbeGeometry& geometry, int downscale = 1) {
  ConvertOptions options;
  options.width = fixtures().equirect.width / downscale;
  options.height = fixtures().equirect.height / downscale;
  auto map = convertToLatLong(probe, geometry, options);
  if (!map.ok()) throw std::runtime_error(map.error().message);
  return std::move(*map);
}

// The perspective photograph converted with the exact circle, shared by two tests.
const EnvironmentMap& perspectiveMap() {
  static const EnvironmentMap map = [] {
    const Fixtures& f = fixtures();
    return convert(f.perspective,
                   perspectiveGeometry(f.perspective, circleOf(f.sidecar["mirror_perspective"])));
  }();
  return map;
}

// Cell averages of a lat-long map: radiance, and the smallest confidence in the cell.
struct Cells {
  int width = 0;
  int height = 0;
  std::vector<float> luminance;
  std::vector<float> min_confidence;
};

Cells cellsOf(const Image& image, const ScalarImage* confidence) {
  const int cell = image.width / kCellsAcross;  // pixels per cell side
  Cells cells;
  cells.width = kCellsAcross;
  cells.height = image.height / cell;
  cells.luminance.assign(static_cast<size_t>(cells.width) * cells.height, 0.0f);
  cells.min_confidence.assign(cells.luminance.size(), 1.0f);
  for (int cy = 0; cy < cells.height; ++cy) {
    for (int cx = 0; cx < cells.width; ++cx) {
      double sum = 0.0;
      float min_conf = 1.0f;
      for (int y = cy * cell; y < (cy + 1) * cell; ++y) {
        for (int x = cx * cell; x < (cx + 1) * cell; ++x) {
          sum += luminance(image.at(x, y));
          if (confidence) min_conf = std::min(min_conf, confidence->at(x, y));
        }
      }
      const size_t i = static_cast<size_t>(cy) * cells.width + cx;
      cells.luminance[i] = static_cast<float>(sum / (cell * cell));
      cells.min_confidence[i] = min_conf;
    }
  }
  return cells;
}

struct MapError {
  double mean_relative = 0.0;  // solid-angle weighted mean of |L - L_true| / L_true
  double rms_log = 0.0;        // solid-angle weighted RMS of ln(L / L_true)
  double coverage = 0.0;       // fraction of the sphere's solid angle compared
  std::string str() const {
    char text[128];
    std::snprintf(text, sizeof text, "mean relative %.4f, RMS log %.4f, coverage %.3f",
                  mean_relative, rms_log, coverage);
    return text;
  }
};

// Compares a converted map with the truth where `mask` (cell confidences) is above the floor.
// `column_shift` (cells) rotates the truth about +Z and `mirror` flips it left-right: used to
// show that a wrong frame would fail.
MapError compare(const Cells& converted, const Cells& mask, const Cells& truth,
                 int column_shift = 0, bool mirror = false) {
  double weight_sum = 0.0, total_weight = 0.0, rel = 0.0, log_sq = 0.0;
  constexpr float kFloor = 1e-3f;
  for (int cy = 0; cy < truth.height; ++cy) {
    const double weight = std::cos(std::numbers::pi * (0.5 - (cy + 0.5) / truth.height));
    for (int cx = 0; cx < truth.width; ++cx) {
      total_weight += weight;
      const size_t i = static_cast<size_t>(cy) * truth.width + cx;
      if (mask.min_confidence[i] <= kConfidenceFloor) continue;
      int tx = mirror ? truth.width - 1 - cx : cx;
      tx = ((tx + column_shift) % truth.width + truth.width) % truth.width;
      const double t =
          std::max(truth.luminance[static_cast<size_t>(cy) * truth.width + tx], kFloor);
      const double c = std::max(converted.luminance[i], kFloor);
      rel += weight * std::abs(c - t) / t;
      log_sq += weight * std::pow(std::log(c / t), 2);
      weight_sum += weight;
    }
  }
  MapError e;
  if (weight_sum > 0.0) {
    e.mean_relative = rel / weight_sum;
    e.rms_log = std::sqrt(log_sq / weight_sum);
  }
  e.coverage = weight_sum / total_weight;
  return e;
}

// Cells where both masks are trusted, for head-to-head comparisons on the same directions.
Cells intersectMasks(const Cells& a, const Cells& b) {
  Cells m = a;
  for (size_t i = 0; i < m.min_confidence.size(); ++i) {
    m.min_confidence[i] = std::min(a.min_confidence[i], b.min_confidence[i]);
  }
  return m;
}

// Writes the converted map, its confidence and the truth for a person to look at.
void writeDebug(const std::filesystem::path& dir, const std::string& name,
                const EnvironmentMap& map) {
  (void)writeExr(dir / (name + "_converted.exr"), map.radiance, &map.confidence);
  (void)writeExr(dir / "truth.exr", fixtures().equirect);
  (void)writePng(dir / (name + "_converted.png"), map.radiance);
  (void)writePng(dir / "truth.png", fixtures().equirect);
  std::printf("debug images in %s\n", dir.string().c_str());
}

void expectWithinTolerance(const MapError& e, const std::string& what,
                           double mean_relative_tolerance = kMeanRelativeTolerance,
                           double rms_log_tolerance = kRmsLogTolerance) {
  EXPECT_LE(e.mean_relative, mean_relative_tolerance) << what << ": " << e.str();
  EXPECT_LE(e.rms_log, rms_log_tolerance) << what << ": " << e.str();
  EXPECT_GE(e.coverage, kMinCoverage) << what << ": " << e.str();
}

// Checks that need none of the conversion code: the sidecar, the renders' sizes, and the frame
// bookkeeping read off the panorama and the ball directly.
TEST(BlenderProbe, FixturesAgreeWithSidecar) {
  const Fixtures& f = fixtures();
  EXPECT_EQ(f.ortho.width, f.sidecar["mirror_ortho"]["width"].get<int>());
  EXPECT_EQ(f.ortho.height, f.sidecar["mirror_ortho"]["height"].get<int>());
  EXPECT_EQ(f.perspective.width, f.sidecar["mirror_perspective"]["width"].get<int>());
  EXPECT_EQ(f.equirect.width, f.sidecar["equirect"]["width"].get<int>());
  EXPECT_EQ(f.equirect.height, f.sidecar["equirect"]["height"].get<int>());
  EXPECT_EQ(f.equirect.width, 2 * f.equirect.height);
  // probe_from_mapping is a rotation.
  const glm::mat3& m = f.probe_from_mapping;
  EXPECT_NEAR(glm::determinant(m), 1.0f, 1e-5f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(glm::length(m[c]), 1.0f, 1e-5f);

  // The window's and the lamp's centres, seen from the ball's centre, are bright in the
  // panorama at latlong::pixelFromDirection: the probe frame is Blender's world frame.
  const json& sphere = f.sidecar["sphere"];
  const glm::vec3 centre(sphere["centre"][0].get<float>(), sphere["centre"][1].get<float>(),
                         sphere["centre"][2].get<float>());
  int emitters = 0;
  for (const json& rect : f.sidecar["room"]["rects"]) {
    if (rect["kind"] != "emit") continue;
    const int axis = rect["axis"].get<int>();
    glm::vec3 point(0.0f);
    const int a_axis = axis == 0 ? 1 : 0, b_axis = axis == 2 ? 1 : 2;
    point[axis] = rect["coord"].get<float>();
    // A quarter of the way in: the window's centre is behind the mullions' cross.
    point[a_axis] = 0.75f * rect["a"][0].get<float>() + 0.25f * rect["a"][1].get<float>();
    point[b_axis] = 0.75f * rect["b"][0].get<float>() + 0.25f * rect["b"][1].get<float>();
    const glm::vec2 px =
        latlong::pixelFromDirection(point - centre, f.equirect.width, f.equirect.height);
    const float seen = luminance(f.equirect.at(static_cast<int>(px.x), static_cast<int>(px.y)));
    const float emitted = rect["strength"].get<float>() * 0.5f;  // colour luminance > 0.5
    EXPECT_GT(seen, emitted) << rect["name"] << " at pixel " << px.x << "," << px.y;
    ++emitters;
  }
  EXPECT_EQ(emitters, 2);

  // The ball's centre pixel reflects native -Y, back along the view: the picture's blue inner
  // panel on the west wall (probe -X), which the panorama shows at u = 0.25 on the horizon.
  const glm::vec3 back = -f.probe_from_mapping[1];
  EXPECT_NEAR(back.x, -1.0f, 1e-5f);
  const glm::vec3 ball_centre = f.ortho.at(f.ortho.width / 2, f.ortho.height / 2);
  const glm::vec2 px = latlong::pixelFromDirection(back, f.equirect.width, f.equirect.height);
  const glm::vec3 pano = f.equirect.at(static_cast<int>(px.x), static_cast<int>(px.y));
  EXPECT_GT(ball_centre.b, 2.0f * ball_centre.r) << "ball centre is not the blue panel";
  EXPECT_GT(pano.b, 2.0f * pano.r) << "panorama at -X is not the blue panel";
  EXPECT_NEAR(luminance(ball_centre) / luminance(pano), 1.0f, 0.15f);
}

TEST(BlenderProbe, OrthographicBallMatchesPanorama) {
  const Fixtures& f = fixtures();
  const auto map = convert(f.ortho, orthoGeometry(f.ortho, circleOf(f.sidecar["mirror_ortho"])));
  const Cells converted = cellsOf(map.radiance, &map.confidence);
  const Cells truth = cellsOf(f.equirect, nullptr);
  const MapError e = compare(converted, converted, truth);
  std::printf("orthographic photo, orthographic model: %s\n", e.str().c_str());
  expectWithinTolerance(e, "orthographic");

  // The same comparison with a wrong frame fails clearly: a 90-degree yaw (the camera's view
  // taken along +Y instead of +X) and a mirrored panorama.
  const MapError yawed = compare(converted, converted, truth, truth.width / 4);
  const MapError mirrored = compare(converted, converted, truth, 0, true);
  std::printf("  with a 90-degree yaw: %s\n  mirrored: %s\n", yawed.str().c_str(),
              mirrored.str().c_str());
  EXPECT_GT(yawed.rms_log, 3.0 * e.rms_log);
  EXPECT_GT(mirrored.rms_log, 3.0 * e.rms_log);
  if (HasFailure()) writeDebug(test::outputDir(), "ortho", map);
}

TEST(BlenderProbe, PerspectiveBallMatchesPanorama) {
  const Fixtures& f = fixtures();
  const EnvironmentMap& map = perspectiveMap();
  const Cells converted = cellsOf(map.radiance, &map.confidence);
  const Cells truth = cellsOf(f.equirect, nullptr);
  const MapError e = compare(converted, converted, truth);
  std::printf("perspective photo, perspective model: %s\n", e.str().c_str());
  expectWithinTolerance(e, "perspective");
  if (HasFailure()) writeDebug(test::outputDir(), "perspective", map);
}

// The point: a real photograph is taken from a finite distance, and treating it as
// orthographic distorts the map visibly. On the same directions, the perspective model is closer
// to the truth than the orthographic one.
TEST(BlenderProbe, PerspectiveModelBeatsOrthographicOnPerspectivePhoto) {
  const Fixtures& f = fixtures();
  const BallCircle circle = circleOf(f.sidecar["mirror_perspective"]);
  const EnvironmentMap& persp = perspectiveMap();
  const auto ortho = convert(f.perspective, orthoGeometry(f.perspective, circle));
  const Cells persp_cells = cellsOf(persp.radiance, &persp.confidence);
  const Cells ortho_cells = cellsOf(ortho.radiance, &ortho.confidence);
  const Cells mask = intersectMasks(persp_cells, ortho_cells);
  const Cells truth = cellsOf(f.equirect, nullptr);
  const MapError persp_error = compare(persp_cells, mask, truth);
  const MapError ortho_error = compare(ortho_cells, mask, truth);
  std::printf(
      "perspective photo on common directions:\n  perspective model: %s\n"
      "  orthographic model: %s\n",
      persp_error.str().c_str(), ortho_error.str().c_str());
  EXPECT_LT(persp_error.mean_relative, 0.8 * ortho_error.mean_relative);
  EXPECT_LT(persp_error.rms_log, 0.8 * ortho_error.rms_log);
  if (HasFailure()) {
    const auto dir = test::outputDir();
    writeDebug(dir, "perspective", persp);
    writeDebug(dir, "orthographic_model", ortho);
  }
}

// detectBallCircle finds the silhouette the sidecar computed analytically, and the conversion
// with the detected circle is as good as with the exact one.
TEST(BlenderProbe, DetectedCircleMatchesGroundTruth) {
  const Fixtures& f = fixtures();
  struct Case {
    const char* name;
    const Image* image;
    bool perspective;
  };
  for (const Case& c :
       {Case{"mirror_ortho", &f.ortho, false}, Case{"mirror_perspective", &f.perspective, true}}) {
    SCOPED_TRACE(c.name);
    const BallCircle exact = circleOf(f.sidecar[c.name]);
    const auto detected = detectBallCircle(*c.image);
    if (!detected) {
      ADD_FAILURE() << "no circle detected in " << c.name;
      continue;
    }
    std::printf("%s: detected circle (%.2f, %.2f) r %.2f, exact (%.2f, %.2f) r %.2f\n", c.name,
                detected->centre.x, detected->centre.y, detected->radius, exact.centre.x,
                exact.centre.y, exact.radius);
    EXPECT_NEAR(detected->centre.x, exact.centre.x, kCircleTolerancePx);
    EXPECT_NEAR(detected->centre.y, exact.centre.y, kCircleTolerancePx);
    EXPECT_NEAR(detected->radius, exact.radius, kCircleTolerancePx);
    const ProbeGeometry geometry = c.perspective ? perspectiveGeometry(*c.image, *detected)
                                                 : orthoGeometry(*c.image, *detected);
    // Half size: the comparison grid is the same and the detected circle is what is tested.
    const auto map = convert(*c.image, geometry, 2);
    const Cells converted = cellsOf(map.radiance, &map.confidence);
    const MapError e = compare(converted, converted, cellsOf(f.equirect, nullptr));
    std::printf("  with the detected circle: %s\n", e.str().c_str());
    expectWithinTolerance(e, std::string(c.name) + " with detected circle",
                          kDetectedMeanRelativeTolerance, kDetectedRmsLogTolerance);
    if (HasFailure()) writeDebug(test::outputDir(), c.name, map);
  }
}

}  // namespace
}  // namespace relume
