// The `relume` subcommands, run through runCommand with stdout/stderr captured: conversions
// checked against analytic maps, views on GL and on the CPU, info as text and JSON, the
// standard views, and every error path (exit code and a message naming the file or option).
// Everything runs headless (EGL surfaceless or the CPU fallback); no DISPLAY is needed.
#include "app/cli.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <nlohmann/json.hpp>

#include "app/cli_args.h"
#include "app/cli_probe.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_mapping.h"
#include "reconstruct/probe/view_camera.h"
#include "support/run_cli.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

using test::runCli;
using test::RunResult;

std::string str(const fs::path& p) { return p.string(); }

// A smooth, strictly positive radiance field, so resampling errors stay small and analytic.
glm::vec3 field(glm::vec3 dir) {
  return glm::vec3(1.0f + 0.5f * dir.x, 1.0f + 0.5f * dir.y, 1.0f + 0.5f * dir.z);
}

Image makeLatLong(int width, int height) {
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x)
      image.at(x, y) = field(latlong::directionFromPixel(x, y, width, height));
  }
  return image;
}

fs::path writeFixture(const fs::path& path, const Image& image) {
  EXPECT_TRUE(writeExr(path, image).ok()) << str(path);
  return path;
}

LoadedImage readBack(const fs::path& path) {
  Expected<LoadedImage> loaded = readImage(path);
  EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : loaded.error().message);
  return loaded.ok() ? std::move(loaded).value() : LoadedImage{};
}

// Largest channel difference between a lat-long map and the analytic field, over the pixels
// whose direction passes `keep`.
template <class Keep>
float maxFieldError(const Image& map, Keep keep) {
  float worst = 0.0f;
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const glm::vec3 dir = latlong::directionFromPixel(x, y, map.width, map.height);
      if (!keep(dir)) continue;
      const glm::vec3 d = glm::abs(map.at(x, y) - field(dir));
      worst = std::max({worst, d.x, d.y, d.z});
    }
  }
  return worst;
}

// ---- convert ---------------------------------------------------------------------------------

TEST(CliConvert, EquirectResampledToOtherSizesMatchesTheField) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(128, 64));
  for (const auto& [w, h] : {std::pair{64, 32}, std::pair{256, 128}, std::pair{96, 40}}) {
    const fs::path out = dir / ("out" + std::to_string(w) + ".exr");
    const RunResult r = runCli({"convert", str(in), str(out), "--width", std::to_string(w),
                                "--height", std::to_string(h)});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("mapping: equirect (guessed: the image is 2:1)"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find(std::to_string(w) + " x " + std::to_string(h)), std::string::npos);
    const LoadedImage loaded = readBack(out);
    ASSERT_EQ(loaded.image.width, w);
    ASSERT_EQ(loaded.image.height, h);
    EXPECT_EQ(loaded.details.find("RGBA") != std::string::npos, true) << loaded.details;
    // The field varies by 0.5 per radian; a pixel of the 64-wide map spans 0.1 rad, so
    // footprint averaging and bilinear taps stay within 0.02 of the centre value.
    const float err = maxFieldError(loaded.image, [](glm::vec3) { return true; });
    EXPECT_LT(err, 0.02f) << w << " x " << h;
    RecordProperty("max_error_" + std::to_string(w), std::to_string(err));
  }
}

TEST(CliConvert, ConfidenceSeparateAndSharpenedOfAConstantMap) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", Image(64, 32, glm::vec3(0.25f, 0.5f, 1.0f)));
  const RunResult r =
      runCli({"convert", str(in), str(dir / "out.exr"), "--confidence", str(dir / "conf.exr"),
              "--sharpened", str(dir / "sharp.exr"), "--sharpen", "0.8"});
  ASSERT_EQ(r.code, 0) << r.err;
  // With --confidence the main EXR is RGB only; the confidence of an equirect is 1.
  EXPECT_EQ(readBack(dir / "out.exr").details.find("RGBA"), std::string::npos);
  const LoadedImage conf = readBack(dir / "conf.exr");
  ASSERT_EQ(conf.image.width, 64);
  for (const glm::vec3& p : conf.image.pixels) ASSERT_NEAR(p.x, 1.0f, 1e-5f);
  // The Laplacian of a constant is zero: sharpening leaves it unchanged.
  const LoadedImage sharp = readBack(dir / "sharp.exr");
  ASSERT_EQ(sharp.image.width, 64);
  for (const glm::vec3& p : sharp.image.pixels) {
    ASSERT_NEAR(p.x, 0.25f, 1e-3f);
    ASSERT_NEAR(p.z, 1.0f, 4e-3f);
  }
  EXPECT_NE(r.out.find("conf.exr"), std::string::npos);
  EXPECT_NE(r.out.find("sharp.exr"), std::string::npos);
}

TEST(CliConvert, MirrorBallBackToLatLongOutsideTheBlindSpot) {
  const fs::path dir = test::outputDir();
  ProbeGeometry ball;
  ball.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball.width = ball.height = 256;
  const fs::path in = writeFixture(dir / "ball.exr", latLongToProbe(makeLatLong(512, 256), ball));
  const fs::path out = dir / "latlong.exr";
  const fs::path conf = dir / "conf.exr";
  // No --mapping: a square image is guessed as a mirror ball (circle detected or inscribed).
  const RunResult r = runCli({"convert", str(in), str(out), "--width", "128", "--confidence",
                              str(conf), "--blind-spot", "20"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("mapping: mirrorball (guessed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("circle:"), std::string::npos) << r.out;
  const LoadedImage map = readBack(out);
  ASSERT_EQ(map.image.width, 128);
  ASSERT_EQ(map.image.height, 64);
  // Away from the stretched rim (more than 50 degrees from the blind spot +Y) the ball is sampled
  // finely: error below 0.03 of a field in [0.5, 1.5].
  const float err = maxFieldError(map.image, [](glm::vec3 d) {
    return std::acos(std::clamp(d.y, -1.0f, 1.0f)) > glm::radians(50.0f);
  });
  EXPECT_LT(err, 0.03f);
  RecordProperty("max_error", std::to_string(err));
  // The confidence is 0 straight behind the ball and high facing the camera (-Y).
  const LoadedImage c = readBack(conf);
  const glm::vec2 behind = latlong::pixelFromDirection({0, 1, 0}, 128, 64);
  const glm::vec2 facing = latlong::pixelFromDirection({0, -1, 0.01f}, 128, 64);
  EXPECT_LT(c.image.at(int(behind.x), int(behind.y)).x, 0.01f);
  EXPECT_GT(c.image.at(int(facing.x) % 128, int(facing.y)).x, 0.5f);
}

// The circle: detected by default, also when the mapping is given (as the window does), or the
// inscribed disc on request.
TEST(CliConvert, TheCircleIsDetectedUnlessInscribedIsAsked) {
  const fs::path dir = test::outputDir();
  ProbeGeometry ball;
  ball.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball.width = ball.height = 256;
  ball.circle = BallCircle{{128.0f, 128.0f}, 100.0f};
  const fs::path in = writeFixture(dir / "ball.exr", latLongToProbe(makeLatLong(512, 256), ball));
  const RunResult detected =
      runCli({"convert", str(in), str(dir / "a.exr"), "--mapping", "mirrorball"});
  ASSERT_EQ(detected.code, 0) << detected.err;
  EXPECT_NE(detected.out.find("(detected)"), std::string::npos) << detected.out;
  // The map is twice the detected ball's diameter wide (400 for r = 100; detection within 2 px).
  const size_t at = detected.out.find("converted to a ");
  ASSERT_NE(at, std::string::npos) << detected.out;
  const int width = std::stoi(detected.out.substr(at + 15));
  EXPECT_NEAR(width, 400, 8) << detected.out;
  const RunResult inscribed = runCli(
      {"convert", str(in), str(dir / "b.exr"), "--mapping", "mirrorball", "--circle", "inscribed"});
  ASSERT_EQ(inscribed.code, 0) << inscribed.err;
  EXPECT_NE(inscribed.out.find("radius 128.0 (the inscribed circle)"), std::string::npos)
      << inscribed.out;
}

TEST(CliConvert, RotationTurnsTheMapByYaw) {
  // probe_from_mapping for a yaw of 90 degrees takes forward (+Y) to the right (+X).
  const glm::mat3 r = probeFromMappingAngles(90, 0, 0);
  EXPECT_LT(glm::length(r * glm::vec3(0, 1, 0) - glm::vec3(1, 0, 0)), 1e-6f);
  const glm::mat3 p = probeFromMappingAngles(0, 90, 0);
  EXPECT_LT(glm::length(p * glm::vec3(0, 1, 0) - glm::vec3(0, 0, 1)), 1e-6f);
  const glm::mat3 roll = probeFromMappingAngles(0, 0, 90);
  EXPECT_LT(glm::length(roll * glm::vec3(0, 0, 1) - glm::vec3(1, 0, 0)), 1e-6f);

  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(128, 64));
  const RunResult run_result =
      runCli({"convert", str(in), str(dir / "out.exr"), "--rotate", "90,0,0"});
  ASSERT_EQ(run_result.code, 0) << run_result.err;
  const LoadedImage out = readBack(dir / "out.exr");
  ASSERT_EQ(out.image.width, 128);  // the default keeps an equirect's width
  // Output pixel looking along dir_in_probe shows the field at dir_in_mapping = R^T dir.
  float worst = 0.0f;
  for (int y = 0; y < out.image.height; ++y) {
    for (int x = 0; x < out.image.width; ++x) {
      const glm::vec3 dir_in_probe = latlong::directionFromPixel(x, y, 128, 64);
      const glm::vec3 d = glm::abs(out.image.at(x, y) - field(glm::transpose(r) * dir_in_probe));
      worst = std::max({worst, d.x, d.y, d.z});
    }
  }
  EXPECT_LT(worst, 0.02f);
}

TEST(CliConvert, ToCubeCrossHasFaceCentresOfTheField) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(128, 64));
  const RunResult r =
      runCli({"convert", str(in), str(dir / "cross.exr"), "--to", "cubecross", "--face", "16"});
  ASSERT_EQ(r.code, 0) << r.err;
  const LoadedImage cross = readBack(dir / "cross.exr");
  ASSERT_EQ(cross.image.width, 64);
  ASSERT_EQ(cross.image.height, 48);
  // Cell (column, row) centre -> face: (1,1) +Y forward, (1,0) +Z up, (2,1) +X, (0,1) -X.
  const auto centre = [&](int column, int row) {
    return (cross.image.at(column * 16 + 7, row * 16 + 7) +
            cross.image.at(column * 16 + 8, row * 16 + 8)) *
           0.5f;
  };
  const auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 0.03f; };
  EXPECT_TRUE(near(centre(1, 1), field({0, 1, 0})));
  EXPECT_TRUE(near(centre(1, 0), field({0, 0, 1})));
  EXPECT_TRUE(near(centre(1, 2), field({0, 0, -1})));
  EXPECT_TRUE(near(centre(2, 1), field({1, 0, 0})));
  EXPECT_TRUE(near(centre(0, 1), field({-1, 0, 0})));
  EXPECT_TRUE(near(centre(3, 1), field({0, -1, 0})));
}

TEST(CliConvert, EightBitSourceIsConvertedWithAWarning) {
  const fs::path dir = test::outputDir();
  ASSERT_TRUE(writePng(dir / "in.png", makeLatLong(64, 32)).ok());
  const RunResult r = runCli({"convert", str(dir / "in.png"), str(dir / "out.exr")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: 8-bit source: clipped lamps and windows make light estimates "
                       "unreliable"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(readBack(dir / "out.exr").image.width, 64);
  const RunResult info = runCli({"info", str(dir / "in.png")});
  EXPECT_NE(info.out.find("low dynamic range: yes"), std::string::npos) << info.out;
}

// ---- view ------------------------------------------------------------------------------------

TEST(CliView, ConstantMapGivesAConstantExrAndAPngOfTheRightSize) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", Image(64, 32, glm::vec3(0.25f, 0.5f, 2.0f)));
  const RunResult exr = runCli({"view", str(in), str(dir / "v.exr"), "--size", "40x30", "--yaw",
                                "33", "--pitch", "-20", "--fov", "100"});
  ASSERT_EQ(exr.code, 0) << exr.err;
  EXPECT_NE(exr.out.find("renderer:"), std::string::npos) << exr.out;
  const LoadedImage v = readBack(dir / "v.exr");
  ASSERT_EQ(v.image.width, 40);
  ASSERT_EQ(v.image.height, 30);
  for (const glm::vec3& p : v.image.pixels) {
    ASSERT_NEAR(p.x, 0.25f, 1e-3f);
    ASSERT_NEAR(p.y, 0.5f, 2e-3f);
    ASSERT_NEAR(p.z, 2.0f, 8e-3f);
  }
  const RunResult png =
      runCli({"view", str(in), str(dir / "v.png"), "--size", "24x12", "--exposure", "1"});
  ASSERT_EQ(png.code, 0) << png.err;
  const LoadedImage p = readBack(dir / "v.png");
  EXPECT_TRUE(p.low_dynamic_range);
  ASSERT_EQ(p.image.width, 24);
  ASSERT_EQ(p.image.height, 12);
  // Exposure +1 stop: 0.25 -> 0.5 linear, sRGB-coded to 8 bits and decoded (+-0.5 code).
  EXPECT_NEAR(p.image.at(5, 5).x, 0.5f, 0.01f);
  EXPECT_NEAR(p.image.at(5, 5).z, 1.0f, 1e-3f);  // 4.0 clips to white
}

// Without --exposure a PNG starts at the automatic exposure: the view's key to middle grey.
TEST(CliView, APngStartsAtTheAutomaticExposure) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", Image(64, 32, glm::vec3(0.02f)));
  const RunResult png =
      runCli({"view", str(in), str(dir / "v.png"), "--size", "24x12", "--fov", "80"});
  ASSERT_EQ(png.code, 0) << png.err;
  EXPECT_NE(png.out.find("exposure: auto +3.17 stops"), std::string::npos) << png.out;
  // The exposure line leaves the output's number format alone (it once made this "8e+01").
  EXPECT_NE(png.out.find("fov 80)"), std::string::npos) << png.out;
  const LoadedImage p = readBack(dir / "v.png");
  EXPECT_NEAR(luminance(p.image.at(5, 5)), 0.18f, 0.01f);  // middle grey, +-1 code
  // The views share one exposure: the panorama's.
  const RunResult views = runCli({"views", str(dir / "views"), str(in), "--size", "16x16"});
  ASSERT_EQ(views.code, 0) << views.err;
  EXPECT_NE(views.out.find("exposure: auto +3.17 stops (the key of the panorama"),
            std::string::npos)
      << views.out;
}

TEST(CliView, GlAndCpuAgree) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(256, 128));
  const std::vector<std::string> view = {"--size",  "48x32", "--yaw", "-40",
                                         "--pitch", "25",    "--fov", "60"};
  std::vector<std::string> gl = {"view", str(in), str(dir / "gl.exr")};
  std::vector<std::string> cpu = {"view", str(in), str(dir / "cpu.exr"), "--cpu"};
  gl.insert(gl.end(), view.begin(), view.end());
  cpu.insert(cpu.end(), view.begin(), view.end());
  const RunResult g = runCli(gl), c = runCli(cpu);
  ASSERT_EQ(g.code, 0) << g.err;
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("CPU reference renderer (--cpu)"), std::string::npos) << c.out;
  const size_t note = g.out.find("renderer:");
  std::cout << "[ info     ] " << g.out.substr(note, g.out.find('\n', note) + 1 - note);
  // Magnified smooth field (a map pixel spans 1.4 degrees, a view pixel 1.9): both renderers
  // sample the same rays bilinearly; mean relative difference below 0.5%, max below 0.02.
  EXPECT_TRUE(test::imagesNear(readBack(dir / "gl.exr").image, readBack(dir / "cpu.exr").image,
                               5e-3, 0.02, "gl_vs_cpu"));
  // And both show the field along the view's rays.
  ViewCamera camera{-40.0f, 25.0f, 60.0f};
  const LoadedImage cpu_image = readBack(dir / "cpu.exr");
  const glm::vec3 centre_dir = camera.rayDirection({24.0f, 16.0f}, 48, 32);
  const glm::vec3 centre = (cpu_image.image.at(23, 15) + cpu_image.image.at(24, 16) +
                            cpu_image.image.at(23, 16) + cpu_image.image.at(24, 15)) *
                           0.25f;
  EXPECT_LT(glm::length(centre - field(centre_dir)), 0.02f);
}

// ---- info ------------------------------------------------------------------------------------

// 8 x 4 grey 0.5 with one 8.0 pixel, one NaN pixel and one negative pixel.
fs::path writeInfoFixture(const fs::path& dir) {
  Image image(8, 4, glm::vec3(0.5f));
  image.at(1, 1) = glm::vec3(8.0f);
  image.at(2, 2) = glm::vec3(std::numeric_limits<float>::quiet_NaN());
  image.at(3, 3) = glm::vec3(-1.0f);
  return writeFixture(dir / "info.exr", image);
}

TEST(CliInfo, TextNamesFormatSizeRangeRepairsAndMapping) {
  const fs::path in = writeInfoFixture(test::outputDir());
  const RunResult r = runCli({"info", str(in)});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* expected :
       {"format: OpenEXR (float RGB", "size: 8 x 4", "max 8", "(4.0 stops)", "2 black pixels",
        "repaired 3 NaN, 0 Inf, 3 negative", "low dynamic range: no",
        "mapping: equirect (guessed: the image is 2:1)"}) {
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
  }
}

TEST(CliInfo, JsonHasTheFields) {
  const fs::path in = writeInfoFixture(test::outputDir());
  const RunResult r = runCli({"info", str(in), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["file"], str(in));
  EXPECT_EQ(j["format"], formatName(ImageFormat::kExr));
  EXPECT_EQ(j["width"], 8);
  EXPECT_EQ(j["height"], 4);
  EXPECT_EQ(j["low_dynamic_range"], false);
  EXPECT_NEAR(j["luminance"]["min"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(j["luminance"]["max"].get<double>(), 8.0, 1e-6);
  // Mean over all 32 pixels after repair: (29 * 0.5 + 8) / 32.
  EXPECT_NEAR(j["luminance"]["mean"].get<double>(), (29 * 0.5 + 8) / 32.0, 1e-5);
  EXPECT_NEAR(j["dynamic_range"].get<double>(), 16.0, 1e-4);
  EXPECT_NEAR(j["dynamic_range_stops"].get<double>(), 4.0, 1e-5);
  EXPECT_EQ(j["black_pixels"], 2);
  EXPECT_EQ(j["repairs"]["nan"], 3);
  EXPECT_EQ(j["repairs"]["inf"], 0);
  EXPECT_EQ(j["repairs"]["negative"], 3);
  EXPECT_NEAR(j["repairs"]["most_negative"].get<double>(), -1.0, 1e-6);
  EXPECT_EQ(j["mapping"]["guess"], "equirect");
  EXPECT_FALSE(j["mapping"].contains("circle"));
}

TEST(CliInfo, SquareImageIsGuessedAMirrorBall) {
  const fs::path dir = test::outputDir();
  ProbeGeometry ball;
  ball.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball.width = ball.height = 128;
  ball.circle = BallCircle{{64.0f, 64.0f}, 60.0f};
  const fs::path in = writeFixture(dir / "ball.exr", latLongToProbe(makeLatLong(256, 128), ball));
  const RunResult r = runCli({"info", str(in), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mapping"]["guess"], "mirrorball");
  ASSERT_TRUE(j["mapping"].contains("circle_detected"));
  ASSERT_TRUE(j["mapping"].contains("circle"));
  if (j["mapping"]["circle_detected"].get<bool>()) {
    // A detected disc is the ball: within 2 pixels of centre and radius.
    EXPECT_NEAR(j["mapping"]["circle"]["cx"].get<double>(), 64.0, 2.0);
    EXPECT_NEAR(j["mapping"]["circle"]["cy"].get<double>(), 64.0, 2.0);
    EXPECT_NEAR(j["mapping"]["circle"]["radius"].get<double>(), 60.0, 2.0);
  } else {
    EXPECT_NEAR(j["mapping"]["circle"]["radius"].get<double>(), 64.0, 1e-3);  // inscribed
  }
  const RunResult text = runCli({"info", str(in)});
  EXPECT_NE(text.out.find("mapping: mirrorball (guessed: the image is not 2:1 or 4:3)"),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("circle: centre"), std::string::npos) << text.out;
}

// The guesser as it is: exactly 4:3 is a cube cross, which has no circle.
TEST(CliInfo, AFourByThreeImageIsACubeCross) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "cross.exr", Image(64, 48, glm::vec3(0.5f)));
  const RunResult r = runCli({"info", str(in)});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("mapping: cubecross (guessed: the image is 4:3)"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("circle"), std::string::npos) << r.out;
}

// An 8-bit photograph's range counts from what 8 bits resolve: never above a real HDR's. The
// sample tone mapped to an 8-bit PNG once said 15.5 stops (codes of 1 in its shadows), more than
// four of the five real HDR probes.
TEST(CliInfo, AnEightBitImageIsNotReportedInMoreStopsThanEightBitsHold) {
  const fs::path dir = test::outputDir();
  const fs::path png = dir / "interior.png";
  ASSERT_EQ(runCli({"convert", test::samplePath("probes/interior.exr").string(), str(png)}).code,
            0);
  const RunResult ldr = runCli({"info", str(png), "--json"});
  ASSERT_EQ(ldr.code, 0) << ldr.err;
  const nlohmann::json j = nlohmann::json::parse(ldr.out);
  EXPECT_TRUE(j["low_dynamic_range"].get<bool>());
  const double max_stops = std::log2(1.0 / ldrResolvedFloor());
  EXPECT_NEAR(max_stops, 8.2, 0.1);
  EXPECT_LE(j["dynamic_range_stops"].get<double>(), max_stops + 1e-6);
  EXPECT_LE(j["robust_range_stops"].get<double>(), max_stops + 1e-6);
  const RunResult hdr =
      runCli({"info", test::samplePath("probes/interior.exr").string(), "--json"});
  const nlohmann::json h = nlohmann::json::parse(hdr.out);
  EXPECT_GT(h["robust_range_stops"].get<double>(), j["robust_range_stops"].get<double>() + 5.0);
}

// ---- views -----------------------------------------------------------------------------------

const std::vector<std::string> kViewFiles = {
    "front.png", "front.exr", "right.png", "right.exr", "back.png", "back.exr",    "left.png",
    "left.exr",  "up.png",    "up.exr",    "down.png",  "down.exr", "latlong.png", "latlong.exr"};

TEST(CliViews, SmallMapWritesTheStandardViews) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(256, 128));
  const fs::path folder = dir / "views" / "nested";  // created
  // The files and sizes through the default renderer (GL when a context can be made).
  const RunResult r = runCli({"views", str(folder), str(in), "--size", "32x18"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(str(folder)), std::string::npos) << r.out;
  for (const std::string& name : kViewFiles) {
    EXPECT_TRUE(fs::is_regular_file(folder / name)) << name;
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  }
  const LoadedImage up = readBack(folder / "up.exr");
  ASSERT_EQ(up.image.width, 32);
  ASSERT_EQ(up.image.height, 18);
  // The view directions, on the CPU reference renderer (see GlMatchesCpuAtThePoles for GL).
  const RunResult cpu = runCli({"views", str(folder), str(in), "--size", "32x18", "--cpu"});
  ASSERT_EQ(cpu.code, 0) << cpu.err;
  // The centre of the up view looks at the zenith, of the down view at the nadir, of the right
  // view along +X: the mean of the 4 centre pixels is the field there within 0.03 (a map pixel
  // spans 1.4 degrees, a view pixel 5).
  const auto centre = [&](const char* name) {
    const Image view = readBack(folder / name).image;
    return (view.at(15, 8) + view.at(16, 8) + view.at(15, 9) + view.at(16, 9)) * 0.25f;
  };
  EXPECT_LT(glm::length(centre("up.exr") - field({0, 0, 1})), 0.03f);
  EXPECT_LT(glm::length(centre("down.exr") - field({0, 0, -1})), 0.03f);
  EXPECT_LT(glm::length(centre("right.exr") - field({1, 0, 0})), 0.03f);
  EXPECT_LT(glm::length(centre("back.exr") - field({0, -1, 0})), 0.03f);
  EXPECT_LT(glm::length(centre("left.exr") - field({-1, 0, 0})), 0.03f);
  EXPECT_LT(glm::length(centre("front.exr") - field({0, 1, 0})), 0.03f);
  EXPECT_EQ(readBack(folder / "latlong.exr").image.width, 256);
}

// Disabled: the GL panorama pass (render/panorama_renderer.cpp) shows wrong texels within a
// pixel or two of the nadir (e.g. (0.86, 0.76, 1.40) where the field is (1, 1, 0.5)) on Mesa
// llvmpipe 22.3.6; enable once it is fixed.
TEST(CliViews, GlMatchesCpuAtThePoles) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(256, 128));
  std::vector<std::pair<Image, Image>> images;  // GL, CPU
  for (const char* pitch : {"90", "-90"}) {
    const RunResult g = runCli(
        {"view", str(in), str(dir / "gl.exr"), "--size", "32x18", "--fov", "90", "--pitch", pitch});
    const RunResult c = runCli({"view", str(in), str(dir / "cpu.exr"), "--size", "32x18", "--fov",
                                "90", "--pitch", pitch, "--cpu"});
    ASSERT_EQ(g.code, 0) << g.err;
    ASSERT_EQ(c.code, 0) << c.err;
    images.push_back({readBack(dir / "gl.exr").image, readBack(dir / "cpu.exr").image});
  }
  // Compared last: a failing imagesNear empties the test's output folder.
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_TRUE(test::imagesNear(images[i].first, images[i].second, 5e-3, 0.03,
                                 i == 0 ? "pole_up" : "pole_down"));
  }
}

TEST(CliViews, RenderSampleViewsFindsTheBundledSample) {
  const fs::path sample = test::samplePath("probes/interior.exr");
  if (!fs::exists(sample)) GTEST_SKIP() << "no bundled sample at " << str(sample);
  const fs::path folder = test::outputDir() / "sample";
  // Through the command, to keep the views small; IN left out: the sample is searched for from
  // the executable's folder upwards (the test executable lives inside the source tree's build).
  const RunResult r = runCli({"views", str(folder), "--size", "48x27"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("interior.exr"), std::string::npos) << r.out;
  for (const std::string& name : kViewFiles)
    EXPECT_TRUE(fs::is_regular_file(folder / name)) << name;
}

TEST(CliViews, RenderSampleViewsApiWritesFullSizeViews) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", Image(32, 16, glm::vec3(0.3f)));
  ::testing::internal::CaptureStdout();
  const int code = cli::renderSampleViews(in, dir / "out");
  const std::string out = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(code, 0);
  EXPECT_NE(out.find(str(dir / "out")), std::string::npos);
  const LoadedImage front = readBack(dir / "out" / "front.exr");
  EXPECT_EQ(front.image.width, 960);
  EXPECT_EQ(front.image.height, 540);
  EXPECT_NEAR(front.image.at(480, 270).x, 0.3f, 1e-3f);
}

// ---- help and errors -------------------------------------------------------------------------

TEST(CliHelp, EveryCommandHasUsage) {
  EXPECT_TRUE(cli::isCommand("convert"));
  EXPECT_TRUE(cli::isCommand("views"));
  EXPECT_TRUE(cli::isCommand("--help"));
  EXPECT_FALSE(cli::isCommand("--width"));
  EXPECT_FALSE(cli::isCommand("probe.exr"));
  EXPECT_TRUE(cli::isCommand("solve"));
  for (const char* command : {"convert", "view", "info", "views", "solve"}) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{command, "--help"}, {command, "-h"}, {"help", command}}) {
      const RunResult r = runCli(args);
      EXPECT_EQ(r.code, 0);
      EXPECT_NE(r.out.find(std::string("usage: relume ") + command), std::string::npos) << r.out;
    }
  }
  for (const char* help : {"help", "--help", "-h"}) {
    const RunResult r = runCli({help});
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("convert IN OUT"), std::string::npos);
  }
  const RunResult r = runCli({"help", "frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos);
}

struct ErrorCase {
  std::vector<std::string> args;  // "IN" is replaced by a valid probe, "DIR" by the folder
  int code;
  std::string message;  // must appear on stderr
};

TEST(CliErrors, ExitCodesAndMessagesNameTheProblem) {
  const fs::path dir = test::outputDir();
  const fs::path in = writeFixture(dir / "in.exr", makeLatLong(32, 16));
  const fs::path square = writeFixture(dir / "square.exr", Image(32, 32, glm::vec3(1.0f)));
  {
    std::ofstream garbage(dir / "garbage.exr", std::ios::binary);
    garbage << "this is not an image";
  }
  const std::string d = str(dir);
  const std::vector<ErrorCase> cases = {
      // Usage errors: exit 2.
      {{"frobnicate"}, 2, "unknown command 'frobnicate'"},
      {{"convert", "IN", d + "/o.exr", "--bogus"}, 2, "unknown option '--bogus'"},
      {{"convert", "IN", d + "/o.exr", "--width"}, 2, "--width: missing value"},
      {{"convert", "IN", d + "/o.exr", "--width", "--height", "5"}, 2, "--width: missing value"},
      {{"convert", "IN", d + "/o.exr", "--width", "abc"},
       2,
       "--width: expected a positive integer, got 'abc'"},
      {{"convert", "IN", d + "/o.exr", "--width=-4"}, 2, "--width: expected a positive integer"},
      {{"convert", "IN", d + "/o.exr", "--height", "12.5"}, 2, "--height: expected a positive"},
      {{"convert", "IN", d + "/o.exr", "--circle", "1,2"}, 2, "--circle: expected 3 comma"},
      {{"convert", "IN", d + "/o.exr", "--rotate", "1,x,3"}, 2, "--rotate: expected 3"},
      {{"convert", "IN", d + "/o.exr", "--mapping", "fisheye"}, 2, "--mapping: expected"},
      {{"convert", "IN", d + "/o.exr", "--sharpen", "0.3"}, 2, "--sharpen needs --sharpened"},
      {{"convert", "IN", d + "/o.exr", "--face", "8"}, 2, "--face needs --to"},
      {{"convert", "IN", d + "/o.exr", "--circle", "1,1,1", "--detect-circle"}, 2, "exclude"},
      {{"convert", "IN", d + "/o.jpg"}, 2, "o.jpg': unsupported extension '.jpg'"},
      {{"convert", "IN"}, 2, "missing arguments: expected IN OUT"},
      {{"convert", "IN", d + "/o.exr", "extra"}, 2, "unexpected argument 'extra'"},
      {{"convert", "IN", d + "/o.exr", "--detect-circle=yes"}, 2, "--detect-circle: takes no"},
      // --fov is a view's everywhere; the ball camera's is --camera-fov, convert included.
      {{"convert", "IN", d + "/o.exr", "--fov", "20"}, 2, "the ball camera's is --camera-fov"},
      {{"convert", "IN", d + "/o.exr", "--camera-fov", "0"}, 2, "--camera-fov: expected a"},
      {{"convert", "IN", d + "/o.exr", "--circle", "1,1,1", "--circle", "detect"}, 2, "exclude"},
      {{"view", "IN", d + "/v.png", "--size", "10y5"}, 2, "--size: expected WIDTHxHEIGHT"},
      {{"view", "IN", d + "/v.png", "--yaw", "left"}, 2, "--yaw: expected a number, got 'left'"},
      {{"view", "IN", d + "/v.png", "--fov", "0"}, 2, "--fov: expected a positive number"},
      {{"view", "IN", d + "/v.png", "--fov", "175"}, 2, "--fov"},
      {{"view", "IN", d + "/v.png", "--gamma", "2.2", "--srgb"}, 2, "exclude"},
      {{"info"}, 2, "missing arguments: expected IN"},
      {{"info", "IN", "--jsn"}, 2, "unknown option '--jsn'"},
      {{"views"}, 2, "missing arguments: expected OUTDIR"},
      // Failures: exit 1, naming the file.
      {{"convert", d + "/missing.exr", d + "/o.exr"}, 1, "missing.exr"},
      {{"convert", d + "/garbage.exr", d + "/o.exr"}, 1, "garbage.exr"},
      {{"info", d + "/garbage.exr"}, 1, "garbage.exr"},
      {{"view", d + "/missing.exr", d + "/v.exr"}, 1, "missing.exr"},
      {{"views", d + "/views", d + "/missing.exr"}, 1, "missing.exr"},
      {{"convert", str(square), d + "/o.exr", "--mapping", "mirrorball", "--circle", "500,500,10"},
       1,
       "lies outside the 32 x 32 image"},
      {{"convert", "IN", d + "/o.exr", "--circle", "8,8,4"}, 1, "read as equirect"},
      {{"convert", "IN", d + "/no/such/folder/o.exr"}, 1, "o.exr"},
      {{"convert", str(square), d + "/o.exr", "--mapping", "cubecross"}, 1, "4:3"},
  };
  for (ErrorCase c : cases) {
    for (std::string& arg : c.args) {
      if (arg == "IN") arg = str(in);
    }
    const RunResult r = runCli(c.args);
    std::string joined;
    for (const std::string& arg : c.args) joined += arg + " ";
    EXPECT_EQ(r.code, c.code) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos)
        << joined << "\nexpected '" << c.message << "' in:\n"
        << r.err;
    EXPECT_NE(r.err.find("relume "), std::string::npos) << joined;
  }
  EXPECT_FALSE(fs::exists(dir / "o.exr"));  // nothing half-written by the failures
}

TEST(CliErrors, NoArgumentsIsAUsageError) {
  const RunResult r = runCli({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage: relume"), std::string::npos);
}

TEST(CliArgs, NumberParsersAreStrict) {
  EXPECT_EQ(cli::parsePositiveInt("--w", "512"), 512);
  EXPECT_THROW(cli::parsePositiveInt("--w", "0"), cli::UsageError);
  EXPECT_THROW(cli::parsePositiveInt("--w", "5x"), cli::UsageError);
  EXPECT_THROW(cli::parsePositiveInt("--w", "99999999999"), cli::UsageError);
  EXPECT_FLOAT_EQ(cli::parseFloat("--yaw", "-30.5"), -30.5f);
  EXPECT_FLOAT_EQ(cli::parseFloat("--yaw", "+2"), 2.0f);
  EXPECT_THROW(cli::parseFloat("--yaw", "nan"), cli::UsageError);
  EXPECT_THROW(cli::parseFloat("--yaw", "inf"), cli::UsageError);
  EXPECT_THROW(cli::parseFloat("--yaw", ""), cli::UsageError);
  const std::vector<float> v = cli::parseFloatList("--circle", "512,384.5,300", 3);
  EXPECT_EQ(v, (std::vector<float>{512.0f, 384.5f, 300.0f}));
  EXPECT_THROW(cli::parseFloatList("--circle", "1,2,", 3), cli::UsageError);
  EXPECT_THROW(cli::parseFloatList("--circle", "1,2,3,4", 3), cli::UsageError);
  EXPECT_EQ(cli::parseSize("--size", "960x540"), glm::ivec2(960, 540));
  EXPECT_THROW(cli::parseSize("--size", "960x"), cli::UsageError);
  EXPECT_THROW(cli::parseSize("--size", "-1x5"), cli::UsageError);
  EXPECT_TRUE(cli::looksLikeOption("--width"));
  EXPECT_FALSE(cli::looksLikeOption("-30"));
  EXPECT_FALSE(cli::looksLikeOption("in.exr"));
}

// The executable as a new user runs it, in `dir`, without a display.
RunResult runWithoutDisplay(const std::vector<std::string>& args, const fs::path& dir) {
  std::string command = "cd '" + dir.string() + "' && env -u DISPLAY -u WAYLAND_DISPLAY '" +
                        std::string(RELUME_BINARY) + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  command += " >stdout.txt 2>stderr.txt";
  RunResult r;
  const int status = std::system(command.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::readBytes(dir / "stdout.txt");
  r.err = test::readBytes(dir / "stderr.txt");
  return r;
}

// A mistyped command is named as one (exit 2, with the nearest command), not opened as a probe.
TEST(CliMain, AMistypedCommandIsAnUnknownCommand) {
  const fs::path dir = test::outputDir();
  const RunResult r = runWithoutDisplay({"veiw", "in.exr", "out.png"}, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("unknown command 'veiw' (did you mean 'view'?)"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("cannot open the window"), std::string::npos) << r.err;
  EXPECT_EQ(cli::nearestCommand("covnert"), "convert");
  EXPECT_EQ(cli::nearestCommand("estimat"), "estimate");
  EXPECT_EQ(cli::nearestCommand("frobnicate"), "");
  // `relume help` lists every command of the table.
  const RunResult help = runCli({"help"});
  for (const char* name : {"convert", "view", "info", "views", "solve", "estimate", "help"}) {
    EXPECT_NE(help.out.find(std::string("  ") + name + " "), std::string::npos) << name;
  }
}

// `relume PROBE` without a display renders PROBE's standard views, as plain `relume` does for
// the sample, instead of only saying that there is no window.
TEST(CliMain, AProbeWithoutADisplayRendersItsViews) {
  const fs::path dir = test::outputDir();
  const RunResult r = runWithoutDisplay({test::samplePath("probes/interior.exr").string()}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("cannot open the window"), std::string::npos) << r.err;
  for (const char* view : {"front", "right", "back", "left", "up", "down", "latlong"}) {
    EXPECT_TRUE(fs::exists(dir / "relume-views" / (std::string(view) + ".png"))) << view;
  }
  // A probe that does not open is an error naming it.
  const RunResult missing = runWithoutDisplay({(dir / "missing.exr").string()}, dir);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("missing.exr"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace relume
