// The lat-long convention (reconstruct/probe/latlong.h): known directions, round trips over the
// whole sphere including the seam and the poles, and solid angles that sum to 4*pi.
#include "reconstruct/probe/latlong.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace relume {
namespace {

void expectDirNear(glm::vec3 a, glm::vec3 b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(LatLong, KnownDirections) {
  expectDirNear(latlong::directionFromUv({0.5f, 0.5f}), {0, 1, 0}, 1e-6f);    // centre: forward
  expectDirNear(latlong::directionFromUv({0.75f, 0.5f}), {1, 0, 0}, 1e-6f);   // right: +X
  expectDirNear(latlong::directionFromUv({0.25f, 0.5f}), {-1, 0, 0}, 1e-6f);  // left: -X
  expectDirNear(latlong::directionFromUv({0.0f, 0.5f}), {0, -1, 0}, 1e-6f);   // seam: behind
  expectDirNear(latlong::directionFromUv({1.0f, 0.5f}), {0, -1, 0}, 1e-6f);
  expectDirNear(latlong::directionFromUv({0.3f, 0.0f}), {0, 0, 1}, 1e-6f);   // top row: zenith
  expectDirNear(latlong::directionFromUv({0.3f, 1.0f}), {0, 0, -1}, 1e-6f);  // nadir
}

TEST(LatLong, PixelRoundTripEverywhere) {
  for (int w : {4, 7, 64, 2048}) {
    const int h = std::max(2, w / 2);
    for (int y = 0; y < h; y += std::max(1, h / 37)) {
      for (int x = 0; x < w; x += std::max(1, w / 41)) {
        const glm::vec3 d = latlong::directionFromPixel(x, y, w, h);
        EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
        const glm::vec2 p = latlong::pixelFromDirection(d, w, h);
        EXPECT_NEAR(p.x, x + 0.5f, 2e-3f * w / 64 + 1e-4f) << w << " " << x << "," << y;
        EXPECT_NEAR(p.y, y + 0.5f, 2e-3f * h / 32 + 1e-4f) << w << " " << x << "," << y;
      }
    }
  }
}

TEST(LatLong, SeamAndPolesAreWellDefined) {
  // Just either side of the seam: u near 0 and near 1, never outside [0,1).
  const glm::vec2 left = latlong::uvFromDirection({-1e-7f, -1.0f, 0.0f});
  const glm::vec2 right = latlong::uvFromDirection({1e-7f, -1.0f, 0.0f});
  EXPECT_GE(left.x, 0.0f);
  EXPECT_LT(left.x, 1.0f);
  EXPECT_GE(right.x, 0.0f);
  EXPECT_LT(right.x, 1.0f);
  EXPECT_NEAR(std::min(left.x, 1.0f - left.x), 0.0f, 1e-6f);
  // Exactly at the poles longitude is undefined: u = 0.5 by convention, v exactly 0 or 1.
  EXPECT_EQ(latlong::uvFromDirection({0, 0, 1}), glm::vec2(0.5f, 0.0f));
  EXPECT_EQ(latlong::uvFromDirection({0, 0, -2}), glm::vec2(0.5f, 1.0f));
  // Non-unit input gives the same answer as unit input.
  const glm::vec2 a = latlong::uvFromDirection({3, 4, 5});
  const glm::vec2 b = latlong::uvFromDirection(glm::normalize(glm::vec3(3, 4, 5)));
  EXPECT_NEAR(a.x, b.x, 1e-6f);
  EXPECT_NEAR(a.y, b.y, 1e-6f);
}

TEST(LatLong, SolidAnglesSumToSphere) {
  for (int h : {1, 3, 512}) {
    const int w = 2 * h;
    double total = 0.0;
    for (int y = 0; y < h; ++y) total += latlong::pixelSolidAngle(y, w, h) * w;
    EXPECT_NEAR(total, 4.0 * M_PI, 1e-9);
  }
}

}  // namespace
}  // namespace relume
