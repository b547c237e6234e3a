// Image statistics and bilinear sampling (reconstruct/base/image.h).
#include "reconstruct/base/image.h"

#include <cmath>

#include <gtest/gtest.h>

namespace relume {
namespace {

TEST(ImageStats, AbsoluteAndRobustRange) {
  // 10000 pixels between 1 and 16 (4 stops), plus 3 outliers far outside: the absolute range
  // sees them, the robust range does not.
  Image image(100, 101, glm::vec3(1.0f));
  for (int x = 0; x < 100; ++x) {
    for (int y = 0; y < 50; ++y) image.at(x, y) = glm::vec3(16.0f);
  }
  image.at(0, 100) = glm::vec3(1e-4f);
  image.at(1, 100) = glm::vec3(1e4f);
  image.at(2, 100) = glm::vec3(0.0f);
  const ImageStats stats = computeStats(image);
  EXPECT_EQ(stats.black_pixels, 1u);
  EXPECT_NEAR(stats.dynamic_range, 1e8, 1e3);
  EXPECT_NEAR(stats.robust_range_stops, 4.0, 1e-5);
  EXPECT_NEAR(stats.max_luminance, 1e4f, 1.0f);
}

TEST(ImageStats, ConstantAndEmptyImages) {
  EXPECT_NEAR(computeStats(Image(4, 4, glm::vec3(0.5f))).robust_range_stops, 0.0, 1e-9);
  EXPECT_EQ(computeStats(Image(4, 4)).black_pixels, 16u);
  EXPECT_EQ(computeStats(Image()).black_pixels, 0u);
}

TEST(SampleBilinear, InterpolatesWrapsAndClamps) {
  Image image(4, 2);
  for (int x = 0; x < 4; ++x) {
    image.at(x, 0) = glm::vec3(static_cast<float>(x));
    image.at(x, 1) = glm::vec3(static_cast<float>(x) + 10.0f);
  }
  EXPECT_FLOAT_EQ(sampleBilinear(image, 1.5f, 0.5f, false).r, 1.0f);  // a pixel centre
  EXPECT_FLOAT_EQ(sampleBilinear(image, 2.0f, 1.0f, false).r, 6.5f);  // between four centres
  EXPECT_FLOAT_EQ(sampleBilinear(image, 4.0f, 0.5f, true).r, 1.5f);   // across the seam: 3 and 0
  EXPECT_FLOAT_EQ(sampleBilinear(image, 4.0f, 0.5f, false).r, 3.0f);  // clamped
  EXPECT_FLOAT_EQ(sampleBilinear(image, 0.5f, -5.0f, true).r, 0.0f);  // clamped in y
}

}  // namespace
}  // namespace relume
