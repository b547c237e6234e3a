// Probe mappings (reconstruct/probe/probe_mapping.h): known directions of every format, round trips
// pixel -> direction -> pixel and direction -> pixel -> direction (also with a rotated
// probe_from_mapping, near the ball rim, the seam and the poles), the perspective mirror ball
// against its analytic silhouette and its orthographic limit, and the geometry checks.
#include "reconstruct/probe/probe_mapping.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "support/test_support.h"

namespace relume {
namespace {

constexpr double kPi = 3.14159265358979323846;

double angleBetween(glm::vec3 a, glm::vec3 b) {
  const glm::dvec3 da = glm::normalize(glm::dvec3(a)), db = glm::normalize(glm::dvec3(b));
  return 2.0 * std::asin(std::min(1.0, 0.5 * glm::length(da - db)));
}

void expectDirNear(std::optional<glm::vec3> actual, glm::vec3 expected, double tol_rad) {
  ASSERT_TRUE(actual.has_value());
  EXPECT_LT(angleBetween(*actual, expected), tol_rad)
      << "got (" << actual->x << ", " << actual->y << ", " << actual->z << ")";
}

// Rodrigues rotation about a unit axis.
glm::mat3 rotation(glm::vec3 axis, float angle_deg) {
  axis = glm::normalize(axis);
  const float a = angle_deg * static_cast<float>(kPi) / 180.0f, c = std::cos(a), s = std::sin(a);
  glm::mat3 m;
  for (int col = 0; col < 3; ++col) {
    glm::vec3 e(0.0f);
    e[col] = 1.0f;
    m[col] = e * c + glm::cross(axis, e) * s + axis * glm::dot(axis, e) * (1.0f - c);
  }
  return m;
}

ProbeGeometry ball(ProbeMapping mapping, int w, int h, BallCircle circle, float fov = 20.0f) {
  ProbeGeometry g;
  g.mapping = mapping;
  g.width = w;
  g.height = h;
  g.circle = circle;
  g.camera_fov_y_deg = fov;
  return g;
}

ProbeGeometry plain(ProbeMapping mapping, int w, int h) {
  ProbeGeometry g;
  g.mapping = mapping;
  g.width = w;
  g.height = h;
  return g;
}

// Uniform random unit directions.
std::vector<glm::vec3> randomDirections(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<glm::vec3> dirs;
  while (static_cast<int>(dirs.size()) < count) {
    // One draw per statement: the order in which arguments are evaluated differs between
    // compilers, and the directions must not.
    glm::vec3 d;
    for (int k = 0; k < 3; ++k) d[k] = n(rng);
    if (glm::length(d) > 1e-3f) dirs.push_back(glm::normalize(d));
  }
  return dirs;
}

TEST(ProbeMapping, NamesRoundTrip) {
  for (ProbeMapping m : {ProbeMapping::kEquirect, ProbeMapping::kMirrorBallOrthographic,
                         ProbeMapping::kMirrorBallPerspective, ProbeMapping::kAngularMap,
                         ProbeMapping::kCubeCross}) {
    const auto parsed = parseMapping(mappingName(m));
    ASSERT_TRUE(parsed.has_value()) << mappingName(m);
    EXPECT_EQ(*parsed, m);
  }
  EXPECT_STREQ(mappingName(ProbeMapping::kMirrorBallPerspective), "mirrorball-perspective");
  EXPECT_EQ(parseMapping("MirrorBall"), ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(parseMapping("latlong"), ProbeMapping::kEquirect);
  EXPECT_FALSE(parseMapping("fisheye").has_value());
  EXPECT_FALSE(parseMapping("").has_value());
}

TEST(ProbeMapping, OrthographicBallKnownDirections) {
  const ProbeGeometry g =
      plain(ProbeMapping::kMirrorBallOrthographic, 200, 200);          // r 100 at centre
  expectDirNear(directionFromPixel(g, {100, 100}), {0, -1, 0}, 1e-6);  // reflects the camera
  const float k = 100.0f * std::sqrt(0.5f);  // normal at 45 degrees: reflects at 90 degrees
  expectDirNear(directionFromPixel(g, {100 + k, 100}), {1, 0, 0}, 1e-5);
  expectDirNear(directionFromPixel(g, {100 - k, 100}), {-1, 0, 0}, 1e-5);
  expectDirNear(directionFromPixel(g, {100, 100 - k}), {0, 0, 1}, 1e-5);  // image up is +Z
  // The rim approaches the blind spot +Y: at r = 1 - 1e-6 within 0.2 degrees of it.
  const auto rim = directionFromPixel(g, {100 + 100 * (1 - 1e-6f), 100});
  ASSERT_TRUE(rim.has_value());
  EXPECT_LT(angleBetween(*rim, {0, 1, 0}), 0.2 * kPi / 180);
  test::reportMeasured("ortho_rim_angle_to_plus_y_deg", angleBetween(*rim, {0, 1, 0}) * 180 / kPi);
  EXPECT_FALSE(directionFromPixel(g, {100, 100 - 100.5f}).has_value());  // outside the disc
  // Inverse: the analytic n = normalize(r + v).
  const auto c = pixelFromDirection(g, {0, -1, 0});
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->x, 100.0f, 1e-4f);
  EXPECT_NEAR(c->y, 100.0f, 1e-4f);
  const auto right = pixelFromDirection(g, {1, 0, 0});
  ASSERT_TRUE(right.has_value());
  EXPECT_NEAR(right->x, 100 + k, 1e-3f);
  EXPECT_NEAR(right->y, 100.0f, 1e-3f);
  EXPECT_FALSE(pixelFromDirection(g, {0, 1, 0}).has_value());  // the whole rim: undefined
}

TEST(ProbeMapping, AngularMapKnownDirections) {
  const ProbeGeometry g = plain(ProbeMapping::kAngularMap, 200, 200);
  expectDirNear(directionFromPixel(g, {100, 100}), {0, -1, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {150, 100}), {1, 0, 0}, 1e-5);  // r = 0.5: 90 degrees
  expectDirNear(directionFromPixel(g, {100, 50}), {0, 0, 1}, 1e-5);
  expectDirNear(directionFromPixel(g, {50, 100}), {-1, 0, 0}, 1e-5);
  expectDirNear(directionFromPixel(g, {100, 100 + 99.99f}), {0, 1, 0}, 1e-3);  // rim: +Y
  // r = 0.25 along +X: 45 degrees from -Y towards +X.
  expectDirNear(directionFromPixel(g, {125, 100}), glm::normalize(glm::vec3(1, -1, 0)), 1e-5);
  const auto p = pixelFromDirection(g, glm::normalize(glm::vec3(0, -1, -1)));  // 45 deg down
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 100.0f, 1e-3f);
  EXPECT_NEAR(p->y, 125.0f, 1e-3f);
}

TEST(ProbeMapping, CubeCrossFaceCentres) {
  const ProbeGeometry g = plain(ProbeMapping::kCubeCross, 400, 300);  // faces of 100 px
  expectDirNear(directionFromPixel(g, {150, 150}), {0, 1, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {250, 150}), {1, 0, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {50, 150}), {-1, 0, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {350, 150}), {0, -1, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {150, 50}), {0, 0, 1}, 1e-6);
  expectDirNear(directionFromPixel(g, {150, 250}), {0, 0, -1}, 1e-6);
  // Orientation: on the forward face image right is +X and image up is +Z.
  expectDirNear(directionFromPixel(g, {200, 150}), glm::normalize(glm::vec3(1, 1, 0)), 1e-6);
  expectDirNear(directionFromPixel(g, {150, 100}), glm::normalize(glm::vec3(0, 1, 1)), 1e-6);
  // Shared edges: +Z's bottom edge is +Y's top edge; -Y's right edge wraps to -X's left edge.
  expectDirNear(directionFromPixel(g, {150, 99.999f}), glm::normalize(glm::vec3(0, 1, 1)), 1e-4);
  expectDirNear(directionFromPixel(g, {399.999f, 150}), glm::normalize(glm::vec3(-1, -1, 0)), 1e-4);
  expectDirNear(directionFromPixel(g, {0.001f, 150}), glm::normalize(glm::vec3(-1, -1, 0)), 1e-4);
  // Unused cells are not part of the mapping.
  EXPECT_FALSE(directionFromPixel(g, {50, 50}).has_value());
  EXPECT_FALSE(directionFromPixel(g, {350, 250}).has_value());
  EXPECT_FALSE(directionFromPixel(g, {-1, 150}).has_value());
}

TEST(ProbeMapping, EquirectMatchesLatLongConvention) {
  const ProbeGeometry g = plain(ProbeMapping::kEquirect, 360, 180);
  expectDirNear(directionFromPixel(g, {180, 90}), {0, 1, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {270, 90}), {1, 0, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {0, 90}), {0, -1, 0}, 1e-6);
  expectDirNear(directionFromPixel(g, {10, 0}), {0, 0, 1}, 1e-6);
}

// Pixel -> direction -> pixel on a grid over the valid region, and direction -> pixel ->
// direction over random directions, for every mapping, plain and rotated.
struct RoundTripCase {
  std::string name;
  ProbeGeometry geometry;
  double max_disc_radius;  // balls/discs: sample pixels up to this fraction of the radius
};

std::vector<RoundTripCase> roundTripCases() {
  std::vector<RoundTripCase> cases;
  const BallCircle centred{{128, 128}, 120};
  const BallCircle off{{180.5f, 100.25f}, 70.0f};
  cases.push_back({"equirect", plain(ProbeMapping::kEquirect, 256, 128), 0});
  cases.push_back(
      {"mirrorball", ball(ProbeMapping::kMirrorBallOrthographic, 256, 256, centred), 0.999});
  cases.push_back(
      {"mirrorball_off", ball(ProbeMapping::kMirrorBallOrthographic, 256, 256, off), 0.999});
  cases.push_back(
      {"persp10", ball(ProbeMapping::kMirrorBallPerspective, 256, 256, centred, 10), 0.999});
  cases.push_back(
      {"persp40", ball(ProbeMapping::kMirrorBallPerspective, 256, 256, centred, 40), 0.999});
  cases.push_back(
      {"persp40_off", ball(ProbeMapping::kMirrorBallPerspective, 320, 240, off, 40), 0.99});
  cases.push_back({"angular", ball(ProbeMapping::kAngularMap, 256, 256, centred), 0.999});
  cases.push_back({"cubecross", plain(ProbeMapping::kCubeCross, 256, 192), 0});
  const size_t plain_count = cases.size();
  for (size_t i = 0; i < plain_count; ++i) {
    RoundTripCase rotated = cases[i];
    rotated.name += "_rotated";
    rotated.geometry.probe_from_mapping = rotation({0.3f, -0.5f, 0.8f}, 37.0f);
    cases.push_back(rotated);
  }
  return cases;
}

TEST(ProbeMapping, PixelDirectionPixelRoundTrips) {
  for (const RoundTripCase& rc : roundTripCases()) {
    const ProbeGeometry& g = rc.geometry;
    ASSERT_EQ(g.check(), "") << rc.name;
    const BallCircle circle = g.effectiveCircle();
    double worst = 0.0;
    int tested = 0;
    // Grid points plus points on the rim, the seam (x = 0, W) and the poles (y = 0, H).
    std::vector<glm::vec2> pixels;
    for (int j = 0; j <= 40; ++j)
      for (int i = 0; i <= 40; ++i)
        pixels.push_back({g.width * (i + 0.013f) / 40.5f, g.height * (j + 0.017f) / 40.5f});
    if (rc.max_disc_radius > 0) {
      for (int k = 0; k < 360; ++k) {
        const float a = k * static_cast<float>(kPi) / 180.0f;
        for (double f : {0.9, 0.99, rc.max_disc_radius})
          pixels.push_back(circle.centre + static_cast<float>(f) * circle.radius *
                                               glm::vec2(std::cos(a), std::sin(a)));
      }
    } else {
      for (int k = 0; k <= 100; ++k) {
        pixels.push_back({0.01f, g.height * k / 100.0f});
        pixels.push_back({g.width - 0.01f, g.height * k / 100.0f});
        pixels.push_back({g.width * k / 100.0f, 0.01f});
        pixels.push_back({g.width * k / 100.0f, g.height - 0.01f});
      }
    }
    for (glm::vec2 p : pixels) {
      if (rc.max_disc_radius > 0 &&
          glm::length(p - circle.centre) > rc.max_disc_radius * circle.radius + 1e-3)
        continue;
      const auto d = directionFromPixel(g, p);
      if (!d) continue;  // outside the mapping (cross cells, perspective silhouette)
      const auto back = pixelFromDirection(g, *d);
      ASSERT_TRUE(back.has_value()) << rc.name << " at " << p.x << "," << p.y;
      double err = glm::length(glm::dvec2(*back) - glm::dvec2(p));
      if (g.mapping == ProbeMapping::kEquirect) {
        err = std::hypot(std::remainder(back->x - p.x, g.width), back->y - p.y);  // seam wraps
        // At the poles every column is the same direction.
        if (p.y < 0.02f || p.y > g.height - 0.02f) err = std::abs(back->y - p.y);
      }
      if (g.mapping == ProbeMapping::kCubeCross && err > 1e-2) {
        // On a shared edge or corner the direction has an image on each face: same direction.
        const auto again = directionFromPixel(g, *back);
        ASSERT_TRUE(again.has_value()) << rc.name;
        if (angleBetween(*again, *d) < 1e-5) err = 0.0;
      }
      worst = std::max(worst, err);
      ++tested;
    }
    EXPECT_GT(tested, 500) << rc.name;
    // Float directions (6e-8) magnified by the rim's stretch (dr/dangle up to ~R/(2 cos) px).
    EXPECT_LT(worst, 2e-2) << rc.name;
    test::reportMeasured("pixel_roundtrip_max_px_" + rc.name, worst);
  }
}

TEST(ProbeMapping, DirectionPixelDirectionRoundTrips) {
  const std::vector<glm::vec3> dirs = randomDirections(3000, 7);
  for (const RoundTripCase& rc : roundTripCases()) {
    const ProbeGeometry& g = rc.geometry;
    std::vector<glm::vec3> tested_dirs = dirs;
    // Seam and poles of the native frame, and directions close to the ball's rim.
    for (int k = 0; k < 100; ++k) {
      const float t = k / 100.0f * 2.0f * static_cast<float>(kPi);
      tested_dirs.push_back(g.probe_from_mapping * glm::normalize(glm::vec3(1e-4f * std::cos(t), -1,
                                                                            1e-4f * std::sin(t))));
      tested_dirs.push_back(g.probe_from_mapping *
                            glm::normalize(glm::vec3(std::cos(t), std::sin(t), 200.0f)));
      tested_dirs.push_back(g.probe_from_mapping *
                            glm::normalize(glm::vec3(std::cos(t), std::sin(t), -200.0f)));
      tested_dirs.push_back(g.probe_from_mapping *
                            glm::normalize(glm::vec3(0.05f * std::cos(t), 1, 0.05f * std::sin(t))));
    }
    // Next to the perspective ball's hidden cone: its float pixel fell a hair outside the
    // silhouette, so the pixel mapped to no direction (found by a clang build's random draws).
    tested_dirs.push_back(glm::vec3(0.040970325f, 0.946332097f, -0.320588648f));
    double worst = 0.0;
    int tested = 0;
    for (glm::vec3 d : tested_dirs) {
      const auto p = pixelFromDirection(g, d);
      if (!p) continue;
      const auto back = directionFromPixel(g, *p);
      ASSERT_TRUE(back.has_value())
          << rc.name << ": direction (" << d.x << ", " << d.y << ", " << d.z << ") maps to pixel ("
          << p->x << ", " << p->y << "), which maps to no direction";
      worst = std::max(worst, angleBetween(*back, d));
      ++tested;
    }
    EXPECT_GT(tested, 2000) << rc.name;
    // Radians. Dominated by the perspective ball next to its hidden cone, where the silhouette
    // turns a float pixel's rounding (1e-5 px) into a large angle; elsewhere ~1e-5.
    EXPECT_LT(worst, 1e-3) << rc.name;
    test::reportMeasured("direction_roundtrip_max_rad_" + rc.name, worst);
  }
}

TEST(ProbeMapping, PerspectiveBallSilhouetteAndHiddenCone) {
  for (float fov : {10.0f, 40.0f}) {
    const BallCircle c{{128, 128}, 100};
    const ProbeGeometry g = ball(ProbeMapping::kMirrorBallPerspective, 256, 256, c, fov);
    const double focal = 128.0 / std::tan(fov * kPi / 360.0);
    const double alpha = std::atan(100.0 / focal);  // the ball's angular radius
    expectDirNear(directionFromPixel(g, {128, 128}), {0, -1, 0}, 1e-6);
    // A centred ball's silhouette is the circle; a ray grazing it continues unchanged, so just
    // inside the rim the ball shows the pixel's own ray direction.
    for (int k = 0; k < 8; ++k) {
      const double a = k * kPi / 4;
      const glm::vec2 rim =
          c.centre + glm::vec2(std::cos(a), std::sin(a)) * (c.radius * (1 - 1e-7f));
      const glm::vec3 ray = glm::normalize(glm::vec3(rim.x - 128, focal, -(rim.y - 128)));
      expectDirNear(directionFromPixel(g, rim), ray, 2e-3);
      EXPECT_FALSE(
          directionFromPixel(g, c.centre + glm::vec2(std::cos(a), std::sin(a)) * (c.radius + 0.05f))
              .has_value());
    }
    // Directions within alpha of +Y are hidden behind the ball; just outside they are shown, at
    // the rim.
    for (int k = 0; k < 16; ++k) {
      const double t = k * kPi / 8;
      auto at = [&](double from_y) {
        return glm::vec3(std::sin(from_y) * std::cos(t), std::cos(from_y),
                         std::sin(from_y) * std::sin(t));
      };
      EXPECT_FALSE(pixelFromDirection(g, at(alpha * 0.99)).has_value()) << fov;
      const auto p = pixelFromDirection(g, at(alpha * 1.01));
      ASSERT_TRUE(p.has_value()) << fov;
      EXPECT_NEAR(glm::length(*p - c.centre), c.radius, 1.0f) << fov;
    }
    test::reportMeasured("perspective_fov" + std::to_string(static_cast<int>(fov)) + "_alpha_deg",
                         alpha * 180 / kPi);
  }
}

TEST(ProbeMapping, PerspectiveApproachesOrthographic) {
  const BallCircle c{{128, 128}, 100};
  const ProbeGeometry ortho = ball(ProbeMapping::kMirrorBallOrthographic, 256, 256, c);
  double previous = INFINITY;
  for (float fov : {40.0f, 10.0f, 2.0f, 0.25f}) {
    const ProbeGeometry persp = ball(ProbeMapping::kMirrorBallPerspective, 256, 256, c, fov);
    double worst = 0.0;
    for (int j = 0; j <= 30; ++j) {
      for (int i = 0; i <= 30; ++i) {
        const glm::vec2 p(28 + 200 * i / 30.0f, 28 + 200 * j / 30.0f);
        if (glm::length(p - c.centre) > 0.9f * c.radius) continue;
        const auto a = directionFromPixel(ortho, p), b = directionFromPixel(persp, p);
        ASSERT_TRUE(a && b);
        worst = std::max(worst, angleBetween(*a, *b));
      }
    }
    EXPECT_LT(worst, previous) << fov;
    previous = worst;
    test::reportMeasured("perspective_vs_ortho_max_rad_fov" + std::to_string(fov), worst);
  }
  EXPECT_LT(previous, 5e-3);  // at 0.25 degrees the two agree to a few milliradians
}

TEST(ProbeMapping, InvalidGeometryGivesMessages) {
  using ::testing::HasSubstr;
  ProbeGeometry g = ball(ProbeMapping::kMirrorBallOrthographic, 640, 480, {{320, 240}, 0});
  EXPECT_THAT(g.check(), HasSubstr("mirror ball circle radius 0 px"));
  EXPECT_FALSE(pixelFromDirection(g, {0, -1, 0}).has_value());
  EXPECT_FALSE(directionFromPixel(g, {320, 240}).has_value());
  g.circle = BallCircle{{700, 240}, 50};
  EXPECT_THAT(g.check(), HasSubstr("outside the 640x480 image"));
  g.mapping = ProbeMapping::kAngularMap;
  g.circle = BallCircle{{300, 200}, -3};
  EXPECT_THAT(g.check(), HasSubstr("angular map disc radius -3 px"));
  g = ball(ProbeMapping::kMirrorBallPerspective, 640, 480, {{320, 240}, 100}, 0.0f);
  EXPECT_THAT(g.check(), HasSubstr("camera field of view 0 degrees"));
  g = plain(ProbeMapping::kCubeCross, 640, 400);
  EXPECT_THAT(g.check(), HasSubstr("cube cross must be 4s x 3s"));
  g = plain(ProbeMapping::kEquirect, 0, 10);
  EXPECT_THAT(g.check(), HasSubstr("0x10"));
  g = plain(ProbeMapping::kEquirect, 64, 32);
  g.probe_from_mapping = glm::mat3(2.0f);
  EXPECT_THAT(g.check(), HasSubstr("not a rotation"));
  g.probe_from_mapping = glm::mat3(-1.0f);  // a reflection
  EXPECT_THAT(g.check(), HasSubstr("not a rotation"));
  g = ball(ProbeMapping::kMirrorBallOrthographic, 64, 64, {{32, 32}, 30});
  g.blind_spot_deg = 180.0f;
  EXPECT_THAT(g.check(), HasSubstr("blind spot"));
  // Valid ones are empty; the default disc is the largest centred one.
  EXPECT_EQ(plain(ProbeMapping::kCubeCross, 640, 480).check(), "");
  const ProbeGeometry d = plain(ProbeMapping::kMirrorBallOrthographic, 640, 480);
  EXPECT_EQ(d.check(), "");
  EXPECT_EQ(d.effectiveCircle(), (BallCircle{{320, 240}, 240}));
}

}  // namespace
}  // namespace relume
