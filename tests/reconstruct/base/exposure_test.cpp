#include "reconstruct/base/exposure.h"

#include <gtest/gtest.h>

#include <cmath>

namespace relume {
namespace {

// A uniform image: its key is its luminance, brought exactly to middle grey.
TEST(AutoExposure, BringsTheKeyToMiddleGrey) {
  const AutoExposure a = autoExposure(Image(32, 16, glm::vec3(0.02f)));
  EXPECT_NEAR(a.key, 0.02, 1e-6);
  EXPECT_NEAR(a.exposure_stops, std::log2(0.18 / 0.02), 1e-5);
  EXPECT_EQ(a.clipped_fraction, 0.0);
}

// Lamps (fewer than the brightest 1 %) and black borders do not move the key.
TEST(AutoExposure, LampsAndBlackPixelsDoNotMoveTheKey) {
  Image image(100, 100, glm::vec3(0.5f));
  for (int x = 0; x < 50; ++x) image.at(x, 0) = glm::vec3(1e5f);    // lamps: 0.5 % of it
  for (int x = 0; x < 100; ++x) image.at(x, 99) = glm::vec3(0.0f);  // a black border
  const AutoExposure a = autoExposure(image);
  EXPECT_NEAR(a.key, 0.5, 1e-4);
  EXPECT_NEAR(a.clipped_fraction, 0.005, 1e-9);  // the lamps clip at that exposure
}

// A dark probe (Debevec's Grace is one) gets a positive exposure, a bright one a negative.
TEST(AutoExposure, DarkImagesAreBrightenedBrightOnesDarkened) {
  EXPECT_GT(autoExposure(Image(8, 4, glm::vec3(0.001f))).exposure_stops, 7.0f);
  EXPECT_LT(autoExposure(Image(8, 4, glm::vec3(40.0f))).exposure_stops, -7.0f);
}

// A lat-long map weights rows by solid angle: a bright polar cap counts for little.
TEST(AutoExposure, LatLongRowsAreWeightedBySolidAngle) {
  Image image(64, 32, glm::vec3(0.1f));
  for (int y = 0; y < 4; ++y) {  // the top 4 rows: 22.5 degrees around the zenith
    for (int x = 0; x < 64; ++x) image.at(x, y) = glm::vec3(10.0f);
  }
  const double flat = autoExposure(image, false).key;
  const double weighted = autoExposure(image, true).key;
  EXPECT_LT(weighted, flat);
  // The cap's share of the sphere, (1 - cos 22.5 deg) / 2 = 3.8 %; the key leaves out the
  // darkest and the brightest 1 %.
  const double cap = (1.0 - std::cos(22.5 * 3.14159265358979 / 180.0)) / 2.0;
  const double expected =
      ((1.0 - cap - 0.01) * std::log(0.1) + (cap - 0.01) * std::log(10.0)) / 0.98;
  EXPECT_NEAR(std::log(weighted), expected, 0.01);
}

TEST(AutoExposure, NoLightMeansExposureZero) {
  EXPECT_EQ(autoExposure(Image(8, 4)).exposure_stops, 0.0f);
  EXPECT_EQ(autoExposure(Image()).exposure_stops, 0.0f);
}

}  // namespace
}  // namespace relume
