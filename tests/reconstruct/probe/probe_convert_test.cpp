// Probe conversion (reconstruct/probe/probe_mapping.h): an analytic environment rendered into every
// probe format and converted back, anti-aliasing against the exact area average, smooth
// magnification, seam and pole continuity, the confidence channel, cancel and progress, mirror
// ball detection on a synthetic photograph, and Laplacian sharpening.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_mapping.h"
#include "support/test_support.h"

namespace relume {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A smooth sky plus three bright lamps (lobes about 8 degrees wide), in the probe frame.
glm::vec3 analyticRadiance(glm::dvec3 d) {
  glm::dvec3 c(0.4 + 0.2 * d.z + 0.1 * d.x, 0.35 + 0.15 * d.y * d.z + 0.1 * d.z,
               0.5 + 0.25 * d.z - 0.1 * d.x * d.y);
  struct Lamp {
    glm::dvec3 dir, rgb;
  };
  const Lamp lamps[] = {{glm::normalize(glm::dvec3(0.3, 0.5, 0.8)), {8, 7, 5}},
                        {glm::normalize(glm::dvec3(-0.7, -0.3, 0.4)), {3, 4, 6}},
                        {glm::normalize(glm::dvec3(0.6, -0.6, -0.3)), {5, 3, 2}}};
  for (const Lamp& l : lamps) c += l.rgb * std::exp((glm::dot(d, l.dir) - 1.0) / 0.01);
  return glm::vec3(c);
}

// Lat-long image of a function, each pixel the average of n x n point samples.
template <class F>
Image latLongOf(F f, int w, int h, int n) {
  Image img(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      glm::dvec3 sum(0.0);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          sum += glm::dvec3(f(glm::dvec3(
              latlong::directionFromUv({(x + (i + 0.5f) / n) / w, (y + (j + 0.5f) / n) / h}))));
      img.at(x, y) = glm::vec3(sum / double(n * n));
    }
  }
  return img;
}

ProbeGeometry geometryOf(ProbeMapping m, int w, int h, std::optional<BallCircle> circle = {},
                         float fov = 20.0f) {
  ProbeGeometry g;
  g.mapping = m;
  g.width = w;
  g.height = h;
  g.circle = circle;
  g.camera_fov_y_deg = fov;
  return g;
}

ConvertOptions outputSize(int w, int samples = 8) {
  ConvertOptions o;
  o.width = w;
  o.max_samples_per_axis = samples;
  return o;
}

double angleBetween(glm::dvec3 a, glm::dvec3 b) {
  return 2.0 * std::asin(std::min(1.0, 0.5 * glm::length(glm::normalize(a) - glm::normalize(b))));
}

// Rendered analytic probe -> lat-long, compared with the analytic map where confidence > 0.5.
TEST(ProbeConvert, AnalyticEnvironmentRoundTripsThroughEveryMapping) {
  const Image source = latLongOf(analyticRadiance, 512, 256, 2);
  const Image reference = latLongOf(analyticRadiance, 128, 64, 4);
  struct Case {
    std::string name;
    ProbeGeometry geometry;
    double mean_tolerance, max_tolerance;  // relative, per channel
  };
  ProbeGeometry rotated_equirect = geometryOf(ProbeMapping::kEquirect, 256, 128);
  // The source's seam then runs through the output's +X: both seams are crossed.
  rotated_equirect.probe_from_mapping =
      glm::mat3(glm::vec3(0, -1, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, 1));
  const std::vector<Case> cases = {
      // Max errors sit on the flanks of a lamp in the ball's outer, compressed zone.
      {"mirrorball", geometryOf(ProbeMapping::kMirrorBallOrthographic, 256, 256), 0.005, 0.06},
      {"mirrorball_perspective",
       geometryOf(ProbeMapping::kMirrorBallPerspective, 256, 256, BallCircle{{136, 120}, 110},
                  30.0f),
       0.005, 0.10},
      {"angular", geometryOf(ProbeMapping::kAngularMap, 256, 256), 0.005, 0.04},
      {"cubecross", geometryOf(ProbeMapping::kCubeCross, 256, 192), 0.005, 0.03},
      {"equirect_rotated", rotated_equirect, 0.001, 0.005},
  };
  for (const Case& c : cases) {
    const Image probe = latLongToProbe(source, c.geometry);
    const auto env = convertToLatLong(probe, c.geometry, outputSize(128));
    ASSERT_TRUE(env.ok()) << c.name << ": " << env.error().message;
    ASSERT_EQ(env->radiance.width, 128);
    ASSERT_EQ(env->radiance.height, 64);
    double sum = 0.0, worst = 0.0;
    int count = 0;
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 128; ++x) {
        if (env->confidence.at(x, y) <= 0.5f) continue;
        for (int ch = 0; ch < 3; ++ch) {
          const double want = reference.at(x, y)[ch];
          const double rel = std::abs(env->radiance.at(x, y)[ch] - want) / want;
          sum += rel;
          worst = std::max(worst, rel);
          ++count;
        }
      }
    }
    const double mean = sum / std::max(1, count);
    // Balls see most of the sphere with confidence > 0.5; the rest see all of it.
    EXPECT_GT(count, 3 * 128 * 64 * 0.6) << c.name;
    EXPECT_LT(mean, c.mean_tolerance) << c.name;
    EXPECT_LT(worst, c.max_tolerance) << c.name;
    test::reportMeasured(c.name + "_mean_relative_error", mean);
    test::reportMeasured(c.name + "_max_relative_error", worst);
  }
}

TEST(ProbeConvert, MinificationMatchesAreaAverage) {
  // A checker of 3-pixel squares: period not dividing the 16-pixel footprint, so every output
  // pixel has its own exact area average.
  constexpr int kW = 1024, kH = 512, kOut = 64;
  Image checker(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) checker.at(x, y) = glm::vec3(((x / 3 + y / 3) % 2) ? 1.0f : 0.0f);
  const ProbeGeometry g = geometryOf(ProbeMapping::kEquirect, kW, kH);
  const auto filtered = convertToLatLong(checker, g, outputSize(kOut));
  const auto naive = convertToLatLong(checker, g, outputSize(kOut, 1));  // point sampled
  ASSERT_TRUE(filtered.ok() && naive.ok());
  const int block = kW / kOut;
  double err_filtered = 0.0, err_naive = 0.0, max_filtered = 0.0;
  for (int y = 0; y < kOut / 2; ++y) {
    for (int x = 0; x < kOut; ++x) {
      double exact = 0.0;  // uniform in (u, v) over the output pixel, as the filter integrates
      for (int j = 0; j < block; ++j)
        for (int i = 0; i < block; ++i) exact += checker.at(x * block + i, y * block + j).x;
      exact /= block * block;
      const double ef = std::abs(filtered->radiance.at(x, y).x - exact);
      err_filtered += ef;
      max_filtered = std::max(max_filtered, ef);
      err_naive += std::abs(naive->radiance.at(x, y).x - exact);
    }
  }
  err_filtered /= kOut * kOut / 2;
  err_naive /= kOut * kOut / 2;
  EXPECT_LT(max_filtered, 0.02);
  EXPECT_GT(err_naive, 10 * err_filtered + 0.1);  // point sampling aliases
  test::reportMeasured("minify_mean_abs_error_filtered", err_filtered);
  test::reportMeasured("minify_max_abs_error_filtered", max_filtered);
  test::reportMeasured("minify_mean_abs_error_point_sampled", err_naive);
}

TEST(ProbeConvert, MinifyingABallDoesNotAlias) {
  // Fine stripes on a mirror ball, converted to a small map: each output pixel's value is the
  // mean of the stripes (0.5), not a random pick of one.
  const ProbeGeometry g = geometryOf(ProbeMapping::kMirrorBallOrthographic, 512, 512);
  Image stripes(512, 512);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) stripes.at(x, y) = glm::vec3(((x + y) / 2) % 2 ? 1.0f : 0.0f);
  const auto filtered = convertToLatLong(stripes, g, outputSize(32));
  const auto naive = convertToLatLong(stripes, g, outputSize(32, 1));
  ASSERT_TRUE(filtered.ok() && naive.ok());
  double dev_filtered = 0.0, dev_naive = 0.0;
  int n = 0;
  for (int y = 2; y < 14; ++y) {
    for (int x = 0; x < 32; ++x) {
      const glm::dvec3 d(latlong::directionFromPixel(x, y, 32, 16));
      if (angleBetween(d, {0, -1, 0}) > 100 * kPi / 180) continue;  // well inside the ball
      dev_filtered = std::max(dev_filtered, std::abs(filtered->radiance.at(x, y).x - 0.5));
      dev_naive = std::max(dev_naive, std::abs(naive->radiance.at(x, y).x - 0.5));
      ++n;
    }
  }
  EXPECT_GT(n, 50);
  EXPECT_LT(dev_filtered, 0.1);
  EXPECT_GT(dev_naive, 0.3);
  test::reportMeasured("ball_minify_max_deviation_filtered", dev_filtered);
  test::reportMeasured("ball_minify_max_deviation_point_sampled", dev_naive);
}

TEST(ProbeConvert, MagnificationIsSmooth) {
  auto smooth = [](glm::dvec3 d) {
    return glm::vec3(static_cast<float>(1.0 + 0.5 * d.x + 0.3 * d.y * d.z + 0.4 * d.z));
  };
  constexpr int kCoarse = 32, kFine = 256;  // 8x magnification
  const Image coarse = latLongOf(smooth, kCoarse, kCoarse / 2, 1);
  const auto fine = convertToLatLong(
      coarse, geometryOf(ProbeMapping::kEquirect, kCoarse, kCoarse / 2), outputSize(kFine));
  ASSERT_TRUE(fine.ok());
  double coarse_step = 0.0, fine_step = 0.0, nearest_step = 0.0, worst_error = 0.0;
  for (int y = 0; y < kCoarse / 2; ++y)
    for (int x = 0; x < kCoarse; ++x)
      coarse_step = std::max(
          coarse_step, double(std::abs(coarse.at((x + 1) % kCoarse, y).x - coarse.at(x, y).x)));
  for (int y = 4; y < kFine / 2 - 4; ++y) {
    for (int x = 0; x < kFine; ++x) {
      const float here = fine->radiance.at(x, y).x;
      fine_step =
          std::max(fine_step, double(std::abs(fine->radiance.at((x + 1) % kFine, y).x - here)));
      fine_step = std::max(fine_step, double(std::abs(fine->radiance.at(x, y + 1).x - here)));
      // What nearest-neighbour (blocky) magnification would give.
      const int cx = x * kCoarse / kFine, cy = y * kCoarse / kFine;
      const int nx = (x + 1) % kFine * kCoarse / kFine;
      nearest_step =
          std::max(nearest_step, double(std::abs(coarse.at(nx, cy).x - coarse.at(cx, cy).x)));
      const float exact = smooth(glm::dvec3(latlong::directionFromPixel(x, y, kFine, kFine / 2))).x;
      worst_error = std::max(worst_error, double(std::abs(here - exact)));
    }
  }
  // Bilinear magnification spreads each coarse step over 8 output pixels; blocks would not.
  EXPECT_LT(fine_step, 0.25 * coarse_step);
  EXPECT_NEAR(nearest_step, coarse_step, 0.2 * coarse_step);
  // Linear interpolation error of this function at a 11.25-degree spacing.
  EXPECT_LT(worst_error, 0.03);
  test::reportMeasured("magnify_max_adjacent_step", fine_step);
  test::reportMeasured("magnify_coarse_max_step", coarse_step);
  test::reportMeasured("magnify_max_abs_error", worst_error);
}

TEST(ProbeConvert, SeamAndPolesHaveNoOutliers) {
  const Image source = latLongOf(analyticRadiance, 512, 256, 2);
  const ProbeGeometry g = geometryOf(ProbeMapping::kMirrorBallOrthographic, 256, 256);
  const auto env = convertToLatLong(latLongToProbe(source, g), g, outputSize(128));
  ASSERT_TRUE(env.ok());
  const Image& r = env->radiance;
  // Seam: the step from the last column to the first is no bigger than steps inside the map.
  double worst_seam_ratio = 0.0;
  for (int y = 8; y < 56; ++y) {
    double inner = 1e-6;
    for (int x = 0; x + 1 < 128; ++x)
      inner = std::max(inner, double(glm::length(r.at(x + 1, y) - r.at(x, y))));
    const double seam = glm::length(r.at(0, y) - r.at(127, y));
    worst_seam_ratio = std::max(worst_seam_ratio, seam / inner);
  }
  EXPECT_LT(worst_seam_ratio, 1.0);
  // Poles: the top and bottom rows (within 1.4 degrees of a pole) match the analytic map, and
  // no step from the next row is bigger than between the next rows.
  const Image reference = latLongOf(analyticRadiance, 128, 64, 4);
  double worst_spread = 0.0, worst_pole_step = 0.0;
  for (int y : {0, 63}) {
    const int in = y == 0 ? 1 : 62, in2 = y == 0 ? 2 : 61;
    double step = 0.0, inner_step = 1e-6;
    for (int x = 0; x < 128; ++x) {
      worst_spread = std::max(worst_spread, double(glm::length(r.at(x, y) - reference.at(x, y)) /
                                                   glm::length(reference.at(x, y))));
      step = std::max(step, double(glm::length(r.at(x, y) - r.at(x, in))));
      inner_step = std::max(inner_step, double(glm::length(r.at(x, in) - r.at(x, in2))));
    }
    worst_pole_step = std::max(worst_pole_step, step / inner_step);
  }
  EXPECT_LT(worst_spread, 0.005);
  EXPECT_LT(worst_pole_step, 1.5);
  test::reportMeasured("seam_step_over_max_inner_step", worst_seam_ratio);
  test::reportMeasured("pole_row_max_relative_error", worst_spread);
  test::reportMeasured("pole_step_over_next_step", worst_pole_step);
}

TEST(ProbeConvert, ConfidenceFollowsTheBall) {
  // A small ball (radius 45 px) into a 256x128 map: the ball's centre density (R/2 = 22.5
  // px/rad) is below the output's (40.7), so confidence is the ball's own relative density:
  // analytically cos(psi/2) at the angle psi from -Y (the rim stretches radially), times the
  // ramp over the last 2.5 pixels inside the rim.
  const ProbeGeometry g =
      geometryOf(ProbeMapping::kMirrorBallOrthographic, 96, 96, BallCircle{{48, 48}, 45});
  const Image probe(96, 96, glm::vec3(1.0f));
  const auto env = convertToLatLong(probe, g, outputSize(256));
  ASSERT_TRUE(env.ok());
  const double blind = g.blind_spot_deg * kPi / 180;
  const double margin = 2.0 * kPi / 128;  // two output rows
  double worst_density_error = 0.0, centre = 0.0;
  int blind_pixels = 0;
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 256; ++x) {
      const glm::dvec3 d(latlong::directionFromPixel(x, y, 256, 128));
      const float c = env->confidence.at(x, y);
      ASSERT_GE(c, 0.0f);
      ASSERT_LE(c, 1.0f);
      const double from_front = angleBetween(d, {0, -1, 0});
      if (angleBetween(d, {0, 1, 0}) < blind - margin) {
        EXPECT_EQ(c, 0.0f) << x << "," << y;
        ++blind_pixels;
      } else if (angleBetween(d, {0, 1, 0}) > blind + margin) {
        // Radial density cos(psi/2), ramped over the 2.5 pixels inside the rim.
        const double rim_px = 45.0 * (1.0 - std::sin(from_front / 2));
        const double expected =
            std::cos(from_front / 2) * std::clamp((rim_px - 0.5) / 2.0, 0.0, 1.0);
        worst_density_error = std::max(worst_density_error, std::abs(c - expected));
      }
      if (from_front < 2 * kPi / 180) centre = std::max(centre, double(c));
    }
  }
  EXPECT_GT(blind_pixels, 100);
  EXPECT_GT(centre, 0.999);
  EXPECT_LT(worst_density_error, 0.03);
  test::reportMeasured("confidence_at_ball_centre", centre);
  test::reportMeasured("confidence_vs_cos_half_angle_max_error", worst_density_error);

  // A big ball into a small map: sampled as densely as the map needs almost everywhere.
  const ProbeGeometry big = geometryOf(ProbeMapping::kMirrorBallOrthographic, 256, 256);
  const auto small = convertToLatLong(Image(256, 256, glm::vec3(1.0f)), big, outputSize(64));
  ASSERT_TRUE(small.ok());
  const glm::vec2 front = latlong::pixelFromDirection({0, -1, 0}, 64, 32);
  EXPECT_FLOAT_EQ(small->confidence.at(static_cast<int>(front.x) % 64, 16), 1.0f);
  const glm::vec2 side = latlong::pixelFromDirection({1, 0, 0}, 64, 32);
  EXPECT_FLOAT_EQ(small->confidence.at(static_cast<int>(side.x), 16), 1.0f);
  EXPECT_EQ(small->confidence.at(32, 16), 0.0f);  // +Y: the blind spot
}

TEST(ProbeConvert, CancelAndProgress) {
  const ProbeGeometry g = geometryOf(ProbeMapping::kAngularMap, 128, 128);
  const Image probe(128, 128, glm::vec3(0.5f));
  std::vector<float> reports;
  std::mutex mutex;
  ConvertOptions options = outputSize(128);
  options.on_progress = [&](float f) {
    std::lock_guard<std::mutex> lock(mutex);
    reports.push_back(f);
  };
  ASSERT_TRUE(convertToLatLong(probe, g, options).ok());
  ASSERT_FALSE(reports.empty());
  EXPECT_FLOAT_EQ(reports.back(), 1.0f);
  EXPECT_TRUE(std::is_sorted(reports.begin(), reports.end()));
  EXPECT_GT(reports.front(), 0.0f);

  std::atomic<bool> cancel{true};
  options.on_progress = nullptr;
  options.cancel = &cancel;
  auto result = convertToLatLong(probe, g, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message, "conversion cancelled");

  // Cancelled part way, from the progress callback.
  cancel = false;
  float last = 0.0f;
  options.on_progress = [&](float f) {
    last = std::max(last, f);
    if (f >= 0.3f) cancel = true;
  };
  result = convertToLatLong(probe, g, options);
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.error().message, ::testing::HasSubstr("cancelled"));
  EXPECT_LT(last, 1.0f);
}

TEST(ProbeConvert, BadInputGivesErrors) {
  using ::testing::HasSubstr;
  const Image probe(640, 480, glm::vec3(1.0f));
  auto r = convertToLatLong(probe, geometryOf(ProbeMapping::kMirrorBallOrthographic, 640, 480,
                                              BallCircle{{320, 240}, 0}));
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("mirror ball circle radius 0 px"));
  r = convertToLatLong(probe, geometryOf(ProbeMapping::kMirrorBallOrthographic, 640, 480,
                                         BallCircle{{-50, 240}, 40}));
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("outside the 640x480 image"));
  r = convertToLatLong(probe, geometryOf(ProbeMapping::kEquirect, 320, 240));
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("640x480"));
  ConvertOptions bad;
  bad.width = 0;
  r = convertToLatLong(probe, geometryOf(ProbeMapping::kEquirect, 640, 480), bad);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("invalid conversion options"));
  r = convertToLatLong(Image(), geometryOf(ProbeMapping::kEquirect, 640, 480));
  ASSERT_FALSE(r.ok());
  EXPECT_THROW(latLongToProbe(Image(8, 4), geometryOf(ProbeMapping::kCubeCross, 10, 10)),
               PreconditionError);
}

// A synthetic photograph: a ball rendered from the analytic environment, off centre, on a noisy
// textured background, with an anti-aliased edge.
Image syntheticBallPhoto(BallCircle circle, int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-0.08f, 0.08f);
  Image photo(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float texture = 0.25f + 0.1f * std::sin(x * 0.21f) * std::cos(y * 0.13f) +
                            0.08f * ((x / 17 + y / 11) % 2);
      // One draw per statement (argument order differs between compilers).
      const float r = noise(rng), g = noise(rng), b = noise(rng);
      photo.at(x, y) = glm::vec3(texture + r, texture * 0.9f + g, texture * 0.8f + b);
    }
  }
  const ProbeGeometry g = geometryOf(ProbeMapping::kMirrorBallOrthographic, w, h, circle);
  const Image ball = latLongToProbe(latLongOf(analyticRadiance, 256, 128, 1), g);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int inside = 0;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          inside += glm::length(glm::vec2(x + (i + 0.5f) / 4, y + (j + 0.5f) / 4) -
                                circle.centre) <= circle.radius;
      const float alpha = inside / 16.0f;
      photo.at(x, y) = ball.at(x, y) + (1.0f - alpha) * photo.at(x, y);
    }
  }
  return photo;
}

TEST(ProbeConvert, DetectsBallCircle) {
  double worst_centre = 0.0, worst_radius = 0.0;
  for (const BallCircle truth :
       {BallCircle{{190.3f, 105.7f}, 62.4f}, BallCircle{{120.8f, 130.2f}, 88.1f}}) {
    const Image photo = syntheticBallPhoto(truth, 320, 240, 3);
    const auto found = detectBallCircle(photo);
    ASSERT_TRUE(found.has_value());
    const double dc = glm::length(found->centre - truth.centre);
    const double dr = std::abs(found->radius - truth.radius);
    EXPECT_LT(dc, 1.5) << found->centre.x << "," << found->centre.y;
    EXPECT_LT(dr, 1.5) << found->radius;
    worst_centre = std::max(worst_centre, dc);
    worst_radius = std::max(worst_radius, dr);
  }
  test::reportMeasured("detect_centre_error_px", worst_centre);
  test::reportMeasured("detect_radius_error_px", worst_radius);
  // No ball: noise and texture only.
  Image noise(320, 240);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (glm::vec3& p : noise.pixels) p = glm::vec3(u(rng));
  EXPECT_FALSE(detectBallCircle(noise).has_value());
  EXPECT_FALSE(detectBallCircle(Image(320, 240, glm::vec3(0.3f))).has_value());
  EXPECT_FALSE(detectBallCircle(Image()).has_value());
}

TEST(ProbeConvert, DetectsBallRenderedFromTheRealSample) {
  // The bundled interior probe as a mirror ball on black: real, busy reflections at the rim.
  const auto sample = readImage(test::samplePath("probes/interior.exr"));
  ASSERT_TRUE(sample.ok()) << sample.error().message;
  const BallCircle truth{{215.5f, 140.25f}, 120.0f};
  const ProbeGeometry g = geometryOf(ProbeMapping::kMirrorBallOrthographic, 400, 300, truth);
  const auto found = detectBallCircle(latLongToProbe(sample->image, g));
  ASSERT_TRUE(found.has_value());
  const double dc = glm::length(found->centre - truth.centre);
  const double dr = std::abs(found->radius - truth.radius);
  EXPECT_LT(dc, 1.5);
  EXPECT_LT(dr, 1.5);
  test::reportMeasured("detect_real_sample_centre_error_px", dc);
  test::reportMeasured("detect_real_sample_radius_error_px", dr);
}

double localContrast(const Image& img) {
  double sum = 0.0;
  for (int y = 1; y + 1 < img.height; ++y)
    for (int x = 1; x + 1 < img.width; ++x)
      sum += std::abs(4 * img.at(x, y).g - img.at(x - 1, y).g - img.at(x + 1, y).g -
                      img.at(x, y - 1).g - img.at(x, y + 1).g);
  return sum;
}

TEST(ProbeConvert, LaplacianSharpenRaisesContrastKeepsMean) {
  Image img = latLongOf(
      [](glm::dvec3 d) {
        return glm::vec3(static_cast<float>(1.0 + 0.3 * std::sin(9 * d.x) * std::cos(7 * d.z)),
                         static_cast<float>(0.8 + 0.2 * std::cos(11 * d.y)), 0.5f);
      },
      128, 64, 1);
  img.at(10, 10) = glm::vec3(0.0f);    // black
  img.at(20, 20) = glm::vec3(-0.01f);  // lossy-compression ringing
  img.at(30, 30) = glm::vec3(200.0f);  // a lamp
  img.at(40, 40) = glm::vec3(NAN, 1.0f, INFINITY);
  const Image out = laplacianSharpen(img, 0.5f);
  ASSERT_EQ(out.width, 128);
  ASSERT_EQ(out.height, 64);
  double mean_in = 0.0, mean_out = 0.0;
  for (size_t i = 0; i < out.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(out.pixels[i][c])) << i;
      ASSERT_GE(out.pixels[i][c], 0.0f) << i;
    }
    if (i != 30 * 128 + 30 && i != 40 * 128 + 40) {
      mean_in += img.pixels[i].g;
      mean_out += out.pixels[i].g;
    }
  }
  const double mean_change = std::abs(mean_out / mean_in - 1.0);
  const double contrast_gain = localContrast(out) / localContrast(img);
  EXPECT_LT(mean_change, 0.03);
  EXPECT_GT(contrast_gain, 1.5);
  // The seam is an ordinary neighbour: a map that is constant across it stays constant there.
  const Image flat = laplacianSharpen(Image(16, 8, glm::vec3(2.0f)), 1.0f);
  for (const glm::vec3& p : flat.pixels) EXPECT_NEAR(p.x, 2.0f, 1e-4f);
  test::reportMeasured("sharpen_relative_mean_change", mean_change);
  test::reportMeasured("sharpen_local_contrast_gain", contrast_gain);
}

}  // namespace
}  // namespace relume
