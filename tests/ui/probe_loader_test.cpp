#include "ui/probe_loader.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "support/test_support.h"

namespace relume {
namespace {

TEST(ProbeLoader, GuessesTheMappingFromTheShape) {
  EXPECT_EQ(guessMapping(1024, 512), ProbeMapping::kEquirect);
  EXPECT_EQ(guessMapping(1200, 900), ProbeMapping::kCubeCross);
  EXPECT_EQ(guessMapping(800, 800), ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(guessMapping(1000, 300), ProbeMapping::kMirrorBallOrthographic);  // a cropped photo
  // Positive yaw turns right: forward (+Y) goes to +X, as in the view camera and the CLI.
  EXPECT_LT(
      glm::length(probeFromMappingAngles(90.0f, 0, 0) * glm::vec3(0, 1, 0) - glm::vec3(1, 0, 0)),
      1e-6f);
}

TEST(ProbeLoader, OrientationIsARotation) {
  const glm::mat3 r = probeFromMappingAngles(30.0f, -20.0f, 10.0f);
  const glm::mat3 should_be_identity = glm::transpose(r) * r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(should_be_identity[i][j], i == j ? 1.0f : 0.0f, 1e-6f);
  }
  // Yaw is about +Z (up): it keeps the zenith; roll is about +Y (forward): it keeps forward.
  EXPECT_LT(
      glm::length(probeFromMappingAngles(40.0f, 0, 0) * glm::vec3(0, 0, 1) - glm::vec3(0, 0, 1)),
      1e-6f);
  EXPECT_LT(
      glm::length(probeFromMappingAngles(0, 0, 40.0f) * glm::vec3(0, 1, 0) - glm::vec3(0, 1, 0)),
      1e-6f);
  EXPECT_EQ(probeFromMappingAngles(0, 0, 0), glm::mat3(1.0f));
}

TEST(ProbeLoader, LoadsTheSampleAsIs) {
  ProbeSelection selection;
  selection.path = test::samplePath("probes/interior.exr").string();
  JobControl control;
  Expected<LoadedProbe> loaded = loadProbe(selection, &control);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->geometry.mapping, ProbeMapping::kEquirect);
  EXPECT_EQ(loaded->probe_width, 1024);
  EXPECT_EQ(loaded->env.radiance.width, 1024);  // the equirect fast path keeps the size
  EXPECT_EQ(loaded->env.radiance.height, 512);
  EXPECT_FALSE(loaded->low_dynamic_range);
  EXPECT_GT(loaded->stats.dynamic_range_stops, 4.0);  // an HDR interior
  EXPECT_FLOAT_EQ(control.progress(), 1.0f);
}

TEST(ProbeLoader, CancelledLoadSaysSo) {
  ProbeSelection selection;
  selection.path = test::samplePath("probes/interior.exr").string();
  JobControl control;
  control.cancel();
  Expected<LoadedProbe> loaded = loadProbe(selection, &control);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().message, "cancelled");
}

// A mirror-ball photograph made from the sample: auto mapping (square image), ball detection,
// conversion with progress, the requested output width.
TEST(ProbeLoader, ConvertsAMirrorBall) {
  Expected<LoadedImage> sample = readImage(test::samplePath("probes/interior.exr"));
  ASSERT_TRUE(sample.ok()) << sample.error().message;
  ProbeGeometry ball;
  ball.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball.width = ball.height = 256;
  ball.circle = BallCircle{{128.0f, 128.0f}, 110.0f};
  const Image photo = latLongToProbe(sample->image, ball);
  const auto path = test::outputDir() / "ball.exr";
  ASSERT_TRUE(writeExr(path, photo).ok());

  ProbeSelection selection;
  selection.path = path.string();
  selection.mapping.output_width = 256;
  JobControl control;
  Expected<LoadedProbe> loaded = loadProbe(selection, &control);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->geometry.mapping, ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(loaded->env.radiance.width, 256);
  EXPECT_EQ(loaded->env.radiance.height, 128);
  EXPECT_FLOAT_EQ(control.progress(), 1.0f);
  ASSERT_TRUE(loaded->geometry.circle.has_value()) << loaded->notes;
  // Detection tolerance: 2 px on a 110 px ball.
  EXPECT_NEAR(loaded->geometry.circle->centre.x, 128.0f, 2.0f);
  EXPECT_NEAR(loaded->geometry.circle->centre.y, 128.0f, 2.0f);
  EXPECT_NEAR(loaded->geometry.circle->radius, 110.0f, 2.0f);
}

TEST(ProbeLoader, MissingFileIsAnErrorNamingIt) {
  ProbeSelection selection;
  selection.path = "/no/such/probe.exr";
  Expected<LoadedProbe> loaded = loadProbe(selection, nullptr);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("probe.exr"), std::string::npos);
}

TEST(ProbeLoader, BadManualCircleIsAnError) {
  ProbeSelection selection;
  selection.path = test::samplePath("probes/interior.exr").string();
  selection.mapping.auto_mapping = false;
  selection.mapping.mapping = ProbeMapping::kMirrorBallOrthographic;
  selection.mapping.auto_circle = false;
  selection.mapping.circle.radius = 0.0f;
  Expected<LoadedProbe> loaded = loadProbe(selection, nullptr);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("interior.exr"), std::string::npos)
      << loaded.error().message;
}

}  // namespace
}  // namespace relume
