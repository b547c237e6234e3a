#include "reconstruct/probe/probe_source.h"

#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include <glm/geometric.hpp>

#include "support/probe_fixtures.h"
#include "support/test_support.h"

namespace relume {
namespace {

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) out += line + "\n";
  return out;
}

TEST(ProbeSource, GuessesTheMappingFromTheShape) {
  EXPECT_EQ(guessMapping(1024, 512), ProbeMapping::kEquirect);
  EXPECT_EQ(guessMapping(1200, 900), ProbeMapping::kCubeCross);
  EXPECT_EQ(guessMapping(800, 800), ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(guessMapping(1000, 300), ProbeMapping::kMirrorBallOrthographic);  // a cropped photo
  // Positive yaw turns right: forward (+Y) goes to +X, as in the view camera and the CLI.
  EXPECT_LT(
      glm::length(probeFromMappingAngles(90.0f, 0, 0) * glm::vec3(0, 1, 0) - glm::vec3(1, 0, 0)),
      1e-6f);
}

TEST(ProbeSource, OrientationIsARotation) {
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
  // The float rotation is the double one, rounded.
  const glm::dmat3 d = rotationFromYawPitchRoll(30.0, -20.0, 10.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(r[i][j], static_cast<float>(d[i][j]));
  }
}

TEST(ProbeSource, CheckNamesTheFieldThatIsWrong) {
  ProbeSource source;
  EXPECT_EQ(source.check(), "no probe file given");
  source.path = "probe.exr";
  EXPECT_EQ(source.check(), "");
  source.circle = BallCircle{{10.0f, 10.0f}, 0.0f};
  EXPECT_EQ(source.check(), "circle: the radius must be positive");
  source.circle->radius = 5.0f;
  source.mapping = ProbeMapping::kEquirect;
  EXPECT_EQ(source.check(), "circle: applies to mirror balls and angular maps, not equirect");
  source.circle.reset();
  source.camera_fov_y_deg = 180.0f;
  EXPECT_NE(source.check().find("camera field of view"), std::string::npos);
  source.camera_fov_y_deg = 20.0f;
  source.yaw_deg = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(source.check().find("orientation"), std::string::npos);
  source.yaw_deg = 0.0f;
  source.latlong_width = -1;
  EXPECT_NE(source.check().find("lat-long width"), std::string::npos);
}

TEST(ProbeSource, LoadsTheSampleAsIs) {
  ProbeSource source;
  source.path = test::samplePath("probes/interior.exr");
  double last_fraction = -1.0;
  Expected<LoadedProbe> loaded = loadProbe(source, [&](double fraction, std::string_view) {
    EXPECT_GE(fraction, last_fraction);
    last_fraction = fraction;
    return true;
  });
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->geometry.mapping, ProbeMapping::kEquirect);
  EXPECT_EQ(loaded->image_width, 1024);
  EXPECT_EQ(loaded->map.radiance.width, 1024);  // the equirect fast path keeps the size
  EXPECT_EQ(loaded->map.radiance.height, 512);
  EXPECT_FALSE(loaded->low_dynamic_range);
  EXPECT_GT(loaded->stats.dynamic_range_stops, 4.0);  // an HDR interior
  EXPECT_DOUBLE_EQ(last_fraction, 1.0);
  EXPECT_EQ(joined(loaded->notes), "mapping: equirect (guessed: the image is 2:1)\n");
  // The window starts at this exposure: the panorama's key, weighted by solid angle.
  EXPECT_EQ(loaded->auto_exposure.exposure_stops,
            autoExposure(loaded->map.radiance, true).exposure_stops);
  EXPECT_NEAR(loaded->auto_exposure.exposure_stops, -0.35f, 0.05f);
}

TEST(ProbeSource, CancelledLoadSaysSo) {
  ProbeSource source;
  source.path = test::samplePath("probes/interior.exr");
  std::atomic<bool> cancel{true};
  Expected<LoadedProbe> loaded = loadProbe(source, {}, &cancel);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().message, kCancelledMessage);
}

// A progress function that answers false stops the conversion itself (from its worker threads),
// not only the steps between.
TEST(ProbeSource, RefusedProgressStopsTheConversion) {
  ProbeSource source;
  source.path = test::writeBallPhoto(test::outputDir());
  source.latlong_width = 2048;
  int calls_while_converting = 0;
  Expected<LoadedProbe> loaded = loadProbe(source, [&](double fraction, std::string_view stage) {
    if (stage != "converting to lat-long" || fraction <= 0.1) return true;
    ++calls_while_converting;
    return false;
  });
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().message, kCancelledMessage);
  EXPECT_GE(calls_while_converting, 1);
}

// Auto mapping (a square image), ball detection, the requested width.
TEST(ProbeSource, ConvertsAMirrorBall) {
  ProbeSource source;
  source.path = test::writeBallPhoto(test::outputDir());
  source.latlong_width = 256;
  Expected<LoadedProbe> loaded = loadProbe(source);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->geometry.mapping, ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(loaded->map.radiance.width, 256);
  EXPECT_EQ(loaded->map.radiance.height, 128);
  ASSERT_TRUE(loaded->geometry.circle.has_value()) << joined(loaded->notes);
  // Detection tolerance: 2 px on a 110 px ball.
  EXPECT_NEAR(loaded->geometry.circle->centre.x, 128.0f, 2.0f);
  EXPECT_NEAR(loaded->geometry.circle->centre.y, 128.0f, 2.0f);
  EXPECT_NEAR(loaded->geometry.circle->radius, 110.0f, 2.0f);
  EXPECT_NE(joined(loaded->notes).find("(detected)"), std::string::npos) << joined(loaded->notes);
}

// The default size: twice the ball's diameter, for every front end alike.
TEST(ProbeSource, DefaultWidthIsTwiceTheBallsDiameter) {
  ProbeSource source;
  source.path = test::writeBallPhoto(test::outputDir());
  source.mapping = ProbeMapping::kMirrorBallOrthographic;
  source.circle = test::kBallPhotoCircle;
  Expected<LoadedProbe> loaded = loadProbe(source);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->map.radiance.width, 440);
  EXPECT_EQ(loaded->map.radiance.height, 220);
  source.latlong_height = 100;  // a height alone: the width is twice it
  EXPECT_EQ(latLongSize(source, loaded->geometry), std::make_pair(200, 100));
}

// What a project stores reopens the same map, bit for bit, with nothing detected again.
TEST(ProbeSource, TheResolvedSourceReopensTheSameMap) {
  ProbeSource source;
  source.path = test::writeBallPhoto(test::outputDir());
  source.yaw_deg = 30.0f;
  Expected<LoadedProbe> first = loadProbe(source);
  ASSERT_TRUE(first.ok()) << first.error().message;
  const ProbeSource resolved = resolvedSource(*first);
  EXPECT_EQ(resolved.mapping, ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(resolved.circle, first->geometry.circle);
  EXPECT_FALSE(resolved.detect_circle);
  EXPECT_EQ(resolved.latlong_width, first->map.radiance.width);
  Expected<LoadedProbe> again = loadProbe(resolved);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->geometry, first->geometry);
  EXPECT_EQ(again->map.radiance.pixels, first->map.radiance.pixels);
  EXPECT_EQ(again->map.confidence.values, first->map.confidence.values);
  EXPECT_EQ(joined(again->notes).find("detected"), std::string::npos) << joined(again->notes);
}

TEST(ProbeSource, MissingFileIsAnErrorNamingIt) {
  ProbeSource source;
  source.path = "/no/such/probe.exr";
  Expected<LoadedProbe> loaded = loadProbe(source);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("probe.exr"), std::string::npos);
}

TEST(ProbeSource, BadCirclesAreErrorsNamingTheFile) {
  ProbeSource source;
  source.path = test::samplePath("probes/interior.exr");
  source.mapping = ProbeMapping::kMirrorBallOrthographic;
  source.circle = BallCircle{{10.0f, 10.0f}, 0.0f};
  Expected<LoadedProbe> loaded = loadProbe(source);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("interior.exr: circle"), std::string::npos)
      << loaded.error().message;
  source.circle = BallCircle{{5000.0f, 10.0f}, 50.0f};
  loaded = loadProbe(source);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("lies outside the 1024 x 512 image"), std::string::npos)
      << loaded.error().message;
  // A circle on an image guessed as an equirect.
  source.mapping.reset();
  source.circle = BallCircle{{100.0f, 100.0f}, 50.0f};
  loaded = loadProbe(source);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("read as equirect"), std::string::npos)
      << loaded.error().message;
}

}  // namespace
}  // namespace relume
