// The loupe's magnified view (render/zoom_view.h): its camera is centred on exactly the
// direction ViewCamera::rayDirection gives for the cursor (what a pick records), also at the lat-
// long seam and the poles, where ViewCamera's pitch clamp leaves a residual that is reported and
// compensated; rendered headless, a sharp feature at the pick direction lands on the crosshair.
#include "render/zoom_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/trigonometric.hpp>

#include "reconstruct/probe/latlong.h"
#include "render/gl_context.h"
#include "support/renderer_fixture.h"
#include "support/test_support.h"

namespace relume {
namespace {

constexpr glm::ivec2 kViewport(1280, 720);  // the window's default size

glm::vec3 directionAt(float azimuth_deg, float elevation_deg) {
  const float az = glm::radians(azimuth_deg), el = glm::radians(elevation_deg);
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

double angleDeg(glm::vec3 a, glm::vec3 b) {
  const glm::dvec3 da = glm::normalize(glm::dvec3(a)), db = glm::normalize(glm::dvec3(b));
  return glm::degrees(std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db)));
}

glm::vec3 forwardOf(const ViewCamera& camera) { return -camera.probeFromView()[2]; }

// ---- The look-at camera (no GL) ----

// Away from the poles the camera looks exactly along the direction: yaw and pitch invert
// ViewCamera's forward.
TEST(LookAtCamera, LooksAlongTheDirection) {
  double worst = 0.0;
  for (float az = -180.0f; az <= 180.0f; az += 7.5f) {
    for (float el = -89.8f; el <= 89.8f; el += 4.99f) {
      const glm::vec3 d = directionAt(az, el);
      float error = -1.0f;
      const ViewCamera camera = lookAtCamera(3.0f * d, 9.0f, 0.0f, &error);
      EXPECT_EQ(camera.fov_y_deg, 9.0f);
      worst = std::max(worst, angleDeg(forwardOf(camera), d));
      EXPECT_LT(error, 1e-4f) << az << " " << el;
    }
  }
  test::reportMeasured("look_at_max_error_deg", worst);
  EXPECT_LT(worst, 1e-4);
}

// Within 0.1 degree of a pole the pitch clamp (+-89.9) keeps the camera 90 - |elevation| away:
// the camera looks at the direction's azimuth, so the direction is straight up (zenith) or down
// (nadir) in the image, and the error is reported.
TEST(LookAtCamera, ClampedPitchAtThePolesIsReported) {
  struct Case {
    float az, el;
  };
  for (const Case c :
       {Case{30.0f, 89.95f}, Case{-170.0f, 89.99f}, Case{100.0f, -89.93f}, Case{0.0f, 89.91f}}) {
    const glm::vec3 d = directionAt(c.az, c.el);
    float error = -1.0f;
    const ViewCamera camera = lookAtCamera(d, 5.0f, 0.0f, &error);
    EXPECT_NEAR(camera.yaw_deg, c.az, 0.05f) << c.el;
    EXPECT_FLOAT_EQ(camera.pitch_deg, c.el > 0 ? 89.9f : -89.9f);
    EXPECT_NEAR(error, std::abs(c.el) - 89.9f, 2e-3f) << c.az << " " << c.el;
    EXPECT_NEAR(angleDeg(forwardOf(camera), d), error, 1e-3);
    // In the view frame (x right, y up) the direction is above (zenith) or below the centre.
    const glm::vec3 v = glm::transpose(camera.probeFromView()) * d;
    EXPECT_NEAR(v.x / -v.z, 0.0f, 1e-5f);
    EXPECT_GT((c.el > 0 ? v.y : -v.y) / -v.z, 0.0f);
  }
  // Exactly at a pole the azimuth is undefined: the caller's yaw keeps the view's orientation.
  for (float pole_yaw : {0.0f, 47.0f, -135.0f}) {
    float error = -1.0f;
    const ViewCamera up = lookAtCamera({0, 0, 1}, 5.0f, pole_yaw, &error);
    EXPECT_EQ(up.yaw_deg, pole_yaw);
    EXPECT_NEAR(error, 0.1f, 1e-3f);
    const ViewCamera down = lookAtCamera({0, 0, -2}, 5.0f, pole_yaw);
    EXPECT_EQ(down.yaw_deg, pole_yaw);
    EXPECT_FLOAT_EQ(down.pitch_deg, -89.9f);
  }
  EXPECT_THROW(lookAtCamera({0, 0, 0}, 5.0f, 0.0f), PreconditionError);
}

// ---- The zoom frame (no GL) ----

// The magnification is what was asked for (magnified pixels per view pixel at the cursor) and
// the pick lands on the image centre. Where the 1-degree fov limit of ViewCamera would cap the
// zoom, the image is enlarged instead, up to kMaxZoomImagePx; beyond that the lower zoom is
// reported.
TEST(ZoomFrame, MagnifiesAroundThePick) {
  const ViewCamera main{25.0f, 15.0f, 70.0f};
  for (float zoom : {2.0f, 4.0f, 8.0f, 16.0f}) {
    for (glm::vec2 cursor : {glm::vec2(640, 360), glm::vec2(20.5f, 700.25f), glm::vec2(1200, 40)}) {
      const ZoomFrame f = zoomFrameAt(main, cursor, kViewport, zoom, 201);
      EXPECT_NEAR(angleDeg(f.pick_dir, main.rayDirection(cursor, kViewport.x, kViewport.y)), 0.0,
                  1e-6);
      EXPECT_GE(f.size_px, 201);
      EXPECT_GE(f.camera.fov_y_deg, 1.0f);
      EXPECT_NEAR(f.pick_px.x, 0.5f * f.size_px, 1e-2f);
      EXPECT_NEAR(f.pick_px.y, 0.5f * f.size_px, 1e-2f);
      EXPECT_LT(f.centre_error_deg, 1e-4f);
      // The perspective's stretch away from the view centre is anisotropic: the mean scale is
      // the zoom, each axis within 25 % of it at the corners of a 70-degree view.
      EXPECT_NEAR(f.zoom, zoom, 0.01f * zoom) << zoom << " at " << cursor.x << "," << cursor.y;
      EXPECT_NEAR(glm::length(f.jacobian_x), zoom, 0.25f * zoom);
      EXPECT_NEAR(glm::length(f.jacobian_y), zoom, 0.25f * zoom);
    }
  }
  // At the view centre the magnified view is the main view scaled: no roll, no shear.
  const ZoomFrame centre = zoomFrameAt(main, {640, 360}, kViewport, 4.0f, 201);
  EXPECT_EQ(centre.size_px, 201);
  EXPECT_NEAR(centre.jacobian_x.x, 4.0f, 1e-3f);
  EXPECT_NEAR(centre.jacobian_y.y, 4.0f, 1e-3f);
  EXPECT_NEAR(centre.jacobian_x.y, 0.0f, 1e-3f);
  EXPECT_NEAR(centre.jacobian_y.x, 0.0f, 1e-3f);
  EXPECT_NEAR(centre.roll_deg, 0.0f, 1e-2f);

  // The narrowest main view (10 degrees) at 16x needs a 0.3-degree loupe: a larger image at 1
  // degree keeps the zoom.
  const ZoomFrame narrow = zoomFrameAt({0.0f, 0.0f, 10.0f}, {640, 360}, kViewport, 16.0f, 291);
  EXPECT_NEAR(narrow.camera.fov_y_deg, 1.0f, 1e-3f);
  EXPECT_GT(narrow.size_px, 1000);
  EXPECT_NEAR(narrow.zoom, 16.0f, 0.1f);
  test::reportMeasured("narrow_16x_image_px", narrow.size_px);
  // A huge viewport at 16x would need 6000 pixels: capped, and the zoom achieved says so.
  const ZoomFrame capped = zoomFrameAt({0.0f, 0.0f, 10.0f}, {2000, 2000}, {4000, 4000}, 16.0f, 291);
  EXPECT_EQ(capped.size_px, kMaxZoomImagePx);
  EXPECT_FLOAT_EQ(capped.camera.fov_y_deg, 1.0f);
  EXPECT_LT(capped.zoom, 8.0f);
  EXPECT_GT(capped.zoom, 2.0f);
  // A caller's larger minimum wins over the cap.
  EXPECT_EQ(zoomFrameAt(main, {640, 360}, kViewport, 2.0f, 3000).size_px, 3000);
  EXPECT_THROW(zoomFrameAt(main, {0, 0}, kViewport, 0.5f, 100), PreconditionError);
  EXPECT_THROW(zoomFrameAt(main, {0, 0}, kViewport, 4.0f, 0), PreconditionError);
}

// The angle (clockwise on screen, y down) from screen direction a to b.
float screenAngleDeg(glm::vec2 a, glm::vec2 b) {
  return glm::degrees(std::atan2(a.x * b.y - a.y * b.x, glm::dot(a, b)));
}

// The screen direction (y down) in which the image of the great circle through `p` with tangent
// `r` leaves p's pixel: the derivative of the perspective division (x/-z, -y/-z).
glm::vec2 screenTangent(const ViewCamera& camera, glm::vec3 p, glm::vec3 r) {
  const glm::mat3 view_from_probe = glm::transpose(camera.probeFromView());
  const glm::vec3 q = view_from_probe * p, t = view_from_probe * r;
  return {(t.x * -q.z + q.x * t.z) / (q.z * q.z), -(t.y * -q.z + q.y * t.z) / (q.z * q.z)};
}

// roll_deg: how much the roll-free magnified view is turned against the main view at the cursor.
// Ground truth from the projection's derivative: in the magnified view the vertical through the
// pick is vertical and the horizontal through it (the camera's right axis) horizontal; the main
// view slants the two by different angles (perspective shears away from its centre). The roll,
// the rotation closest to the Jacobian, lies between them, and is zero on the main view's centre
// column (180 degrees past the zenith).
TEST(ZoomFrame, RollLiesBetweenTheMainViewsSlants) {
  double worst_outside = 0.0, largest_roll = 0.0;
  for (const ViewCamera main : {ViewCamera{0.0f, 30.0f, 70.0f}, ViewCamera{-80.0f, 55.0f, 90.0f},
                                ViewCamera{140.0f, -40.0f, 60.0f}}) {
    for (float x = 40.0f; x < 1280.0f; x += 200.0f) {
      for (float y = 40.0f; y < 720.0f; y += 160.0f) {
        const glm::vec2 cursor(x, y);
        const ZoomFrame f = zoomFrameAt(main, cursor, kViewport, 8.0f, 201);
        const glm::mat3 axes = f.camera.probeFromView();  // right, up, back
        const float slant_vertical =
            screenAngleDeg({0, -1}, screenTangent(main, f.pick_dir, axes[1]));
        const float slant_horizontal =
            screenAngleDeg({1, 0}, screenTangent(main, f.pick_dir, axes[0]));
        // The main view is the magnified one turned by the slants; the magnified view is the
        // main one turned by minus them.
        const float lo = std::min(-slant_vertical, -slant_horizontal);
        const float hi = std::max(-slant_vertical, -slant_horizontal);
        const double outside = std::max({0.0f, lo - f.roll_deg, f.roll_deg - hi});
        worst_outside = std::max(worst_outside, outside);
        largest_roll = std::max(largest_roll, std::abs(double{f.roll_deg}));
        EXPECT_LT(outside, 0.05) << main.yaw_deg << " " << x << "," << y << " roll " << f.roll_deg
                                 << " slants " << -slant_vertical << " " << -slant_horizontal;
      }
      // On the centre column the magnified camera has the main view's yaw (no roll), or, above
      // the zenith (pitch 55 + 45 degrees of half fov), the opposite yaw (upside down).
      const ZoomFrame column = zoomFrameAt(main, {640.0f, x * 0.5f + 20.0f}, kViewport, 8.0f, 201);
      const bool flipped =
          std::abs(std::remainder(column.camera.yaw_deg - main.yaw_deg, 360.0f)) > 90.0f;
      EXPECT_NEAR(std::abs(column.roll_deg), flipped ? 180.0f : 0.0f, 0.02f) << x;
    }
  }
  test::reportMeasured("roll_outside_slants_max_deg", worst_outside);
  test::reportMeasured("roll_largest_deg", largest_roll);
  EXPECT_GT(largest_roll, 10.0);  // the cases do exercise a roll
}

// ---- Rendered, headless ----

constexpr float kFeatureSigmaDeg = 0.3f;  // 1.7 texels of the 2048 x 1024 map
constexpr float kBackground = 0.1f;

/// A dark map with one sharp Gaussian spot at `feature`: continuous across the seam and the poles.
Image featureMap(glm::vec3 feature) {
  constexpr int kW = 2048, kH = 1024;
  Image map(kW, kH);
  const glm::vec3 f = glm::normalize(feature);
  const float inv_two_sigma2 =
      1.0f / (2.0f * glm::radians(kFeatureSigmaDeg) * glm::radians(kFeatureSigmaDeg));
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const glm::vec3 d = latlong::directionFromPixel(x, y, kW, kH);
      map.at(x, y) = glm::vec3(kBackground);
      if (glm::dot(d, f) < 0.99f) continue;  // over 8 degrees (27 sigma) away: nothing
      const float a = static_cast<float>(glm::radians(angleDeg(d, f)));
      map.at(x, y) += glm::vec3(4.0f * std::exp(-a * a * inv_two_sigma2));
    }
  }
  return map;
}

/// The spot's centroid (above the background) in a window around `guess`, re-centred until it
/// settles: a window centred on the guess rather than the spot would bias the result towards it.
glm::dvec2 spotCentroid(const Image& image, glm::vec2 guess, double radius) {
  glm::dvec2 c(guess);
  for (int iteration = 0; iteration < 6; ++iteration) {
    glm::dvec2 sum(0.0);
    double weight = 0.0;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const glm::dvec2 p(x + 0.5, y + 0.5);
        if (glm::length(p - c) > radius) continue;
        const double w = std::max(0.0, static_cast<double>(image.at(x, y).x) - kBackground);
        sum += w * p;
        weight += w;
      }
    }
    if (weight <= 0.0) return glm::dvec2(-1e9);
    c = sum / weight;
  }
  return c;
}

class ZoomViewTest : public test::PanoramaRendererFixture {};

struct SpotCase {
  const char* name;
  glm::vec3 feature;
  ViewCamera main;  // the view the user picks in; the feature is somewhere in it
  float zoom;
};

// The pick under a cursor that points at a sharp feature: the magnified view, rendered by the
// GL pass, shows the feature's centroid at the crosshair (pick_px) within a fraction of a
// magnified pixel; the crosshair is the image centre except near the poles, where it is the
// reported offset.
TEST_F(ZoomViewTest, FeatureUnderTheCursorIsAtTheCrosshair) {
  const SpotCase cases[] = {
      {"ahead-2x", directionAt(20.0f, 10.0f), {5.0f, 0.0f, 70.0f}, 2.0f},
      {"ahead-4x", directionAt(20.0f, 10.0f), {5.0f, 0.0f, 70.0f}, 4.0f},
      {"corner-8x", directionAt(-131.0f, 47.0f), {-110.0f, 30.0f, 80.0f}, 8.0f},
      {"wide-16x", directionAt(63.0f, -25.0f), {40.0f, -5.0f, 120.0f}, 16.0f},
      {"seam-8x", directionAt(180.0f, 0.0f), {160.0f, 5.0f, 70.0f}, 8.0f},
      {"seam-up-4x", directionAt(-179.97f, 35.0f), {170.0f, 20.0f, 70.0f}, 4.0f},
      {"zenith-8x", glm::vec3(0, 0, 1), {30.0f, 60.0f, 90.0f}, 8.0f},
      {"near-zenith-16x", directionAt(-150.0f, 89.95f), {30.0f, 60.0f, 90.0f}, 16.0f},
      {"nadir-4x", glm::vec3(0, 0, -1), {-100.0f, -70.0f, 70.0f}, 4.0f},
      {"near-nadir-8x", directionAt(75.0f, -89.97f), {-100.0f, -70.0f, 70.0f}, 8.0f},
  };
  constexpr int kSize = 256;
  ZoomView zoom_view(ColorFormat::kRgba32F);
  double worst = 0.0;
  for (const SpotCase& c : cases) {
    ASSERT_TRUE(renderer_->setEnvironment(featureMap(c.feature)).ok());
    glm::vec2 cursor(0.0f);
    ASSERT_TRUE(c.main.project(c.feature, kViewport.x, kViewport.y, &cursor)) << c.name;
    ASSERT_TRUE(cursor.x > 0 && cursor.y > 0 && cursor.x < kViewport.x && cursor.y < kViewport.y)
        << c.name << " cursor " << cursor.x << "," << cursor.y;
    const ZoomFrame frame = zoomFrameAt(c.main, cursor, kViewport, c.zoom, kSize);
    ASSERT_LT(angleDeg(frame.pick_dir, c.feature), 1e-4) << c.name;

    PanoramaView view;
    view.camera = frame.camera;
    view.tone_map = false;
    const uint32_t texture = zoom_view.render(*renderer_, view, kSize, kSize);
    EXPECT_EQ(takeGlErrors("zoom view"), "") << c.name;
    ASSERT_NE(texture, 0u);
    ASSERT_NE(zoom_view.target(), nullptr);
    EXPECT_EQ(zoom_view.target()->colorTexture(), texture);
    const Image image = zoom_view.target()->readback();

    const double sigma_px = glm::radians(kFeatureSigmaDeg) * frame.camera.focalPixels(kSize);
    const double radius = std::min(3.5 * sigma_px, 0.5 * kSize - 4.0);
    const glm::dvec2 centroid = spotCentroid(image, frame.pick_px, radius);
    const double error = glm::length(centroid - glm::dvec2(frame.pick_px));
    const double off_centre = glm::length(frame.pick_px - glm::vec2(0.5f * kSize));
    std::printf(
        "%-16s zoom %5.2f  spot sigma %5.1f px  crosshair off centre %6.2f px (%.3f deg)"
        "  spot - crosshair %.3f px\n",
        c.name, frame.zoom, sigma_px, off_centre, frame.centre_error_deg, error);
    worst = std::max(worst, error);
    EXPECT_LT(error, 0.15) << c.name;
    // The crosshair is the centre unless the pitch clamp moved the camera.
    const double expected_off =
        glm::radians(static_cast<double>(frame.centre_error_deg)) * frame.camera.focalPixels(kSize);
    EXPECT_NEAR(off_centre, expected_off, 0.02 + 0.01 * expected_off) << c.name;
    if (std::abs(c.feature.z) < 0.99f) {
      EXPECT_LT(off_centre, 0.01) << c.name;
    }
  }
  test::reportMeasured("spot_to_crosshair_max_px", worst);
}

/// Spots on a Fibonacci sphere, about 14 degrees apart: more than any magnified view below spans.
std::vector<glm::vec3> fibonacciSpots(int count) {
  std::vector<glm::vec3> spots;
  const float golden = glm::pi<float>() * (3.0f - std::sqrt(5.0f));
  for (int i = 0; i < count; ++i) {
    const float z = 1.0f - 2.0f * (i + 0.5f) / count;
    const float r = std::sqrt(1.0f - z * z);
    spots.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
  }
  return spots;
}

// Many picks at once: a map of 200 sharp spots; random main views (yaw, pitch, fov over the
// viewer's range) and random cursors put on a spot, at random zooms. Every spot lands on the
// crosshair, within the same fraction of a magnified pixel.
TEST_F(ZoomViewTest, RandomPicksLandOnTheCrosshair) {
  constexpr int kW = 2048, kH = 1024, kSpots = 200, kSize = 256, kPicks = 40;
  const std::vector<glm::vec3> spots = fibonacciSpots(kSpots);
  Image map(kW, kH);
  const float inv_two_sigma2 =
      1.0f / (2.0f * glm::radians(kFeatureSigmaDeg) * glm::radians(kFeatureSigmaDeg));
  const float near_z = std::sin(glm::radians(8.0f * kFeatureSigmaDeg));
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const glm::vec3 d = latlong::directionFromPixel(x, y, kW, kH);
      float value = kBackground;
      for (const glm::vec3& s : spots) {
        if (std::abs(s.z - d.z) > near_z) continue;  // too far to matter
        const float c = glm::dot(s, d);
        if (c < 0.99f) continue;
        const float a = std::atan2(glm::length(glm::cross(s, d)), c);
        value += 4.0f * std::exp(-a * a * inv_two_sigma2);
      }
      map.at(x, y) = glm::vec3(value);
    }
  }
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());

  std::mt19937 rng(20261214);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  ZoomView zoom_view(ColorFormat::kRgba32F);
  double worst = 0.0, sum = 0.0;
  int done = 0;
  for (int attempt = 0; done < kPicks && attempt < 2000; ++attempt) {
    const glm::vec3 spot = spots[static_cast<size_t>(unit(rng) * (kSpots - 1))];
    const float zoom = std::exp2(std::floor(1.0f + 4.0f * unit(rng) * 0.999f));  // 2,4,8,16
    // A main view that has the spot somewhere inside it, away from the border by 2 pixels.
    ViewCamera main;
    main.fov_y_deg = 10.0f + 110.0f * unit(rng);
    main.yaw_deg = glm::degrees(std::atan2(spot.x, spot.y)) + (unit(rng) - 0.5f) * main.fov_y_deg;
    main.pitch_deg =
        std::clamp(glm::degrees(std::asin(spot.z)) + (unit(rng) - 0.5f) * 0.8f * main.fov_y_deg,
                   -89.9f, 89.9f);
    glm::vec2 cursor(0.0f);
    if (!main.project(spot, kViewport.x, kViewport.y, &cursor)) continue;
    if (cursor.x < 2 || cursor.y < 2 || cursor.x > kViewport.x - 2 || cursor.y > kViewport.y - 2) {
      continue;
    }
    const ZoomFrame frame = zoomFrameAt(main, cursor, kViewport, zoom, kSize);
    const double sigma_px =
        glm::radians(kFeatureSigmaDeg) * frame.camera.focalPixels(frame.size_px);
    if (sigma_px < 4.0 || sigma_px > 30.0 || frame.size_px != kSize) continue;  // measurable

    PanoramaView view;
    view.camera = frame.camera;
    view.tone_map = false;
    zoom_view.render(*renderer_, view, kSize, kSize);
    const Image image = zoom_view.target()->readback();
    const glm::dvec2 centroid = spotCentroid(image, frame.pick_px, 3.5 * sigma_px);
    const double error = glm::length(centroid - glm::dvec2(frame.pick_px));
    worst = std::max(worst, error);
    sum += error;
    ++done;
    EXPECT_LT(error, 0.15) << "pick " << done << ": spot " << spot.x << "," << spot.y << ","
                           << spot.z << " view " << main.yaw_deg << "/" << main.pitch_deg << "/"
                           << main.fov_y_deg << " cursor " << cursor.x << "," << cursor.y
                           << " zoom " << zoom;
  }
  EXPECT_EQ(done, kPicks);
  EXPECT_EQ(takeGlErrors("zoom view"), "");
  test::reportMeasured("random_picks_spot_to_crosshair_max_px", worst);
  test::reportMeasured("random_picks_spot_to_crosshair_mean_px", done > 0 ? sum / done : 0.0);
}

// The view is drawn into the owned target and the caller's framebuffer and viewport are restored
// (the loupe renders while the window's frame is being built); the target is reused while the size
// stays and replaced when it changes.
TEST_F(ZoomViewTest, RestoresStateAndReusesTheTarget) {
  ASSERT_TRUE(renderer_->setEnvironment(featureMap({0, 1, 0})).ok());
  RenderTarget outer(64, 48);
  outer.bind();
  glViewport(3, 4, 50, 40);
  ZoomView zoom_view;
  PanoramaView view;
  view.camera = ViewCamera{0.0f, 0.0f, 5.0f};
  const uint32_t first = zoom_view.render(*renderer_, view, 120, 120);
  const RenderTarget* target = zoom_view.target();
  GLint framebuffer = 0, viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &framebuffer);
  glGetIntegerv(GL_VIEWPORT, viewport);
  EXPECT_NE(framebuffer, 0);
  EXPECT_EQ(viewport[0], 3);
  EXPECT_EQ(viewport[1], 4);
  EXPECT_EQ(viewport[2], 50);
  EXPECT_EQ(viewport[3], 40);
  EXPECT_EQ(zoom_view.render(*renderer_, view, 120, 120), first);
  EXPECT_EQ(zoom_view.target(), target);
  zoom_view.render(*renderer_, view, 90, 60);
  EXPECT_EQ(zoom_view.target()->width(), 90);
  EXPECT_EQ(zoom_view.target()->height(), 60);
  // Tone-mapped into RGBA8: the spot at the centre is bright, the background dark.
  const Image image = zoom_view.target()->readback();
  EXPECT_GT(image.at(45, 30).x, 0.9f);
  EXPECT_LT(image.at(2, 2).x, 0.5f);
  EXPECT_EQ(takeGlErrors("zoom view"), "");
  EXPECT_THROW(zoom_view.render(*renderer_, view, 0, 10), PreconditionError);
}

}  // namespace
}  // namespace relume
