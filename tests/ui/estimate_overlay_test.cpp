// The Estimate step's overlay (ui/estimate_overlay.h), headless: patch polygons projected into
// the view and clipped at the near plane (a patch behind the camera draws nothing, one that
// passes beside the viewer is cut, never wrapped), the fill colours of every mode for known
// values (and no NaN for a zero, infinite or NaN radiance), which patches each mode fills and in
// which order, and the important lights' outlines and rank labels.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "support/test_support.h"
#include "ui/estimate/estimate_overlay.h"

namespace relume {
namespace {

constexpr int kW = 800, kH = 600;

// A quad patch with corners counter-clockwise seen from the side its normal points to.
Patch quad(const glm::dvec3& origin, const glm::dvec3& u, const glm::dvec3& v, int material = 0) {
  Patch p;
  p.corners = {origin, origin + u, origin + u + v, origin + v};
  p.corner_count = 4;
  p.centre = origin + 0.5 * (u + v);
  p.normal = glm::normalize(glm::cross(u, v));
  p.area_m2 = glm::length(glm::cross(u, v));
  p.material = material;
  return p;
}

// The probe upright at (0, 0, 1); the default camera looks along the probe's +Y.
ProbePose pose() {
  ProbePose p;
  p.centre_in_world = glm::dvec3(0.0, 0.0, 1.0);
  return p;
}

// A wall patch 3 m ahead (y = 3), facing the probe (-Y).
Patch aheadPatch(double x = -0.25, double z = 0.75) {
  return quad({x, 3.0, z}, {0.5, 0.0, 0.0}, {0.0, 0.0, 0.5});
}

struct Scene {
  PatchSet patches;
  Observation observation;
  ReflectanceResult reflectance;
  ImportantLights lights;

  void add(const Patch& p, double visible, PatchRole role, const glm::dvec3& rho,
           const glm::dvec3& radiosity) {
    patches.patches.push_back(p);
    PatchObservation o;
    o.visible_fraction = visible;
    o.pixels = visible > 0.0 ? 10 : 0;
    observation.patches.push_back(o);
    PatchRadiometry r;
    r.role = role;
    r.reflectance = rho;
    r.radiosity = radiosity;
    reflectance.patches.push_back(r);
  }
  EstimateOverlayInput input(EstimateOverlayMode mode) const {
    EstimateOverlayInput in;
    in.width = kW;
    in.height = kH;
    in.pose = pose();
    in.patches = &patches;
    in.observation = &observation;
    in.reflectance = &reflectance;
    in.lights = &lights;
    in.options.mode = mode;
    in.options.opacity = 1.0f;
    return in;
  }
};

int channel(uint32_t colour, int k) { return static_cast<int>((colour >> (8 * k)) & 0xffu); }

TEST(EstimateOverlay, PatchAheadProjectsWhereTheCameraProjectsItsCorners) {
  const ViewCamera camera;
  const Patch p = aheadPatch();
  const OverlayPolygon poly = projectPatchPolygon(camera, kW, kH, pose(), p);
  ASSERT_EQ(poly.count, 4);
  for (int i = 0; i < 4; ++i) {
    glm::vec2 expected;
    ASSERT_TRUE(
        camera.project(glm::vec3(p.corners[i] - pose().centre_in_world), kW, kH, &expected));
    EXPECT_NEAR(poly.points[i].x, expected.x, 1e-3);
    EXPECT_NEAR(poly.points[i].y, expected.y, 1e-3);
  }
  // Centred on the view: the patch is centred on the view axis.
  const glm::vec2 mid = 0.25f * (poly.points[0] + poly.points[1] + poly.points[2] + poly.points[3]);
  EXPECT_NEAR(mid.x, kW / 2.0f, 0.5f);
  EXPECT_NEAR(mid.y, kH / 2.0f, 0.5f);
}

TEST(EstimateOverlay, PatchBehindTheCameraIsClipped) {
  const ViewCamera camera;  // looks along +Y
  // Behind the viewer (y = -3), facing it: nothing in front of the near plane.
  const Patch behind = quad({0.25, -3.0, 0.75}, {-0.5, 0.0, 0.0}, {0.0, 0.0, 0.5});
  EXPECT_EQ(projectPatchPolygon(camera, kW, kH, pose(), behind).count, 0);
  Scene scene;
  scene.add(behind, 1.0, PatchRole::kSeen, glm::dvec3(0.5), glm::dvec3(1.0));
  const EstimateOverlay overlay =
      buildEstimateOverlay(scene.input(EstimateOverlayMode::kVisibility));
  EXPECT_EQ(overlay.patches_considered, 1);  // it faces the probe...
  EXPECT_TRUE(overlay.fills.empty());        // ...but lies behind the view
}

TEST(EstimateOverlay, PatchPassingBesideTheViewerIsCutAtTheNearPlane) {
  const ViewCamera camera{0.0f, -30.0f, 90.0f};  // looking down and ahead
  // A floor patch from 2 m behind to 3 m ahead of the probe: the near plane cuts it.
  const Patch floor = quad({-0.5, -2.0, 0.0}, {1.0, 0.0, 0.0}, {0.0, 5.0, 0.0});
  const OverlayPolygon poly = projectPatchPolygon(camera, kW, kH, pose(), floor);
  ASSERT_GE(poly.count, 3);
  ASSERT_LE(poly.count, kMaxOverlayPolygonPoints);
  for (int i = 0; i < poly.count; ++i) {
    EXPECT_TRUE(std::isfinite(poly.points[i].x) && std::isfinite(poly.points[i].y));
  }
  // The far end (3 m ahead on the floor) projects where the camera puts it.
  glm::vec2 far_corner;
  ASSERT_TRUE(camera.project(glm::vec3(glm::dvec3(0.5, 3.0, 0.0) - pose().centre_in_world), kW, kH,
                             &far_corner));
  bool found = false;
  for (int i = 0; i < poly.count; ++i) {
    found = found || glm::length(poly.points[i] - far_corner) < 1e-2f;
  }
  EXPECT_TRUE(found);
  // The cut edge lies below the window (the floor right under the viewer), never above it.
  for (int i = 0; i < poly.count; ++i) EXPECT_GT(poly.points[i].y, 0.0f);
}

TEST(EstimateOverlay, ColoursForKnownValues) {
  // Reflectance: the sRGB code of the albedo (0.5 -> 0.7354 -> 188), clamped to 1.
  const uint32_t half = reflectanceColour(glm::dvec3(0.5, 0.0, 1.5), 200);
  EXPECT_EQ(channel(half, 0), 188);
  EXPECT_EQ(channel(half, 1), 0);
  EXPECT_EQ(channel(half, 2), 255);
  EXPECT_EQ(channel(half, 3), 200);
  // Radiance: tone-mapped with the view's exposure (1.0 at -1 stop is 0.5 -> 188).
  ToneMap tone;
  tone.exposure_stops = -1.0f;
  const uint32_t lit = radianceColour(glm::dvec3(1.0, 2.0, 0.0), tone);
  EXPECT_EQ(channel(lit, 0), 188);
  EXPECT_EQ(channel(lit, 1), 255);
  EXPECT_EQ(channel(lit, 2), 0);
  // Visibility: viridis' ends and middle.
  EXPECT_EQ(visibilityColour(0.0), rgba(68, 1, 84));
  EXPECT_EQ(visibilityColour(0.5), rgba(33, 145, 140));
  EXPECT_EQ(visibilityColour(1.0), rgba(253, 231, 37));
  EXPECT_EQ(visibilityColour(2.0), rgba(253, 231, 37));
}

TEST(EstimateOverlay, ZeroInfiniteAndNaNGiveBlackNotNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const ToneMap tone;
  EXPECT_EQ(radianceColour(glm::dvec3(0.0), tone), rgba(0, 0, 0));
  EXPECT_EQ(radianceColour(glm::dvec3(nan), tone), rgba(0, 0, 0));
  EXPECT_EQ(radianceColour(glm::dvec3(-1.0), tone), rgba(0, 0, 0));
  EXPECT_EQ(channel(radianceColour(glm::dvec3(inf), tone), 0), 0);  // not finite: black
  EXPECT_EQ(reflectanceColour(glm::dvec3(nan)), rgba(0, 0, 0));
  EXPECT_EQ(visibilityColour(nan), rgba(68, 1, 84));
  // A whole overlay of zero-radiance patches: finite corners, black fills.
  Scene scene;
  scene.add(aheadPatch(), 1.0, PatchRole::kSeen, glm::dvec3(0.0), glm::dvec3(0.0));
  const EstimateOverlay overlay = buildEstimateOverlay(scene.input(EstimateOverlayMode::kRadiance));
  ASSERT_EQ(overlay.fills.size(), 1u);
  EXPECT_EQ(overlay.fills[0].colour, rgba(0, 0, 0));
  for (int i = 0; i < overlay.fills[0].count; ++i) {
    EXPECT_TRUE(std::isfinite(overlay.fills[0].points[i].x));
  }
}

TEST(EstimateOverlay, EachModeFillsItsPatchesFarOnesFirst) {
  Scene scene;
  // 0: seen, far (y = 5); 1: seen, near (y = 3); 2: hidden (behind something, visible 0);
  // 3: an emitter; 4: faces away from the probe (never drawn).
  scene.add(quad({-0.5, 5.0, 0.5}, {1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}), 1.0, PatchRole::kSeen,
            glm::dvec3(0.2), glm::dvec3(1.0));
  scene.add(aheadPatch(), 0.6, PatchRole::kSeen, glm::dvec3(0.5), glm::dvec3(2.0));
  scene.add(aheadPatch(0.5), 0.0, PatchRole::kHidden, glm::dvec3(0.4), glm::dvec3(0.5));
  scene.add(aheadPatch(-1.0), 1.0, PatchRole::kEmitter, glm::dvec3(9.0), glm::dvec3(30.0));
  scene.add(quad({-0.25, 3.0, 0.75}, {0.0, 0.0, 0.5}, {0.5, 0.0, 0.0}), 1.0, PatchRole::kSeen,
            glm::dvec3(0.5), glm::dvec3(1.0));
  scene.reflectance.materials.resize(1);
  scene.reflectance.materials[0].reflectance = glm::dvec3(0.3);

  const EstimateOverlay refl = buildEstimateOverlay(scene.input(EstimateOverlayMode::kReflectance));
  // The seen ones and the emitter; the far one first.
  ASSERT_EQ(refl.fills.size(), 3u);
  EXPECT_EQ(refl.fills[0].colour, reflectanceColour(glm::dvec3(0.2)));
  EXPECT_EQ(refl.fills.back().colour == kEmitterPatchColour ||
                refl.fills[1].colour == kEmitterPatchColour,
            true);
  // Material averages instead of the patches' own values.
  EstimateOverlayInput in = scene.input(EstimateOverlayMode::kReflectance);
  in.options.per_material = true;
  const EstimateOverlay averaged = buildEstimateOverlay(in);
  EXPECT_EQ(averaged.fills[0].colour, reflectanceColour(glm::dvec3(0.3)));

  const EstimateOverlay hidden = buildEstimateOverlay(scene.input(EstimateOverlayMode::kHidden));
  ASSERT_EQ(hidden.fills.size(), 2u);  // the hidden patch and the emitter
  const EstimateOverlay vis = buildEstimateOverlay(scene.input(EstimateOverlayMode::kVisibility));
  EXPECT_EQ(vis.fills.size(), 4u);  // every patch facing the probe
  const EstimateOverlay off = buildEstimateOverlay(scene.input(EstimateOverlayMode::kOff));
  EXPECT_TRUE(off.fills.empty());
  // Opacity goes into the alpha byte.
  in = scene.input(EstimateOverlayMode::kVisibility);
  in.options.opacity = 0.5f;
  EXPECT_EQ(channel(buildEstimateOverlay(in).fills[0].colour, 3), 128);
}

TEST(EstimateOverlay, ImportantLightsAreOutlinedWithTheirRank) {
  Scene scene;
  // Two adjacent ceiling patches (facing down) make one light; a third patch is not a light.
  scene.add(quad({-0.5, 2.0, 2.5}, {0.0, 0.5, 0.0}, {0.5, 0.0, 0.0}), 1.0, PatchRole::kEmitter,
            glm::dvec3(5.0), glm::dvec3(20.0));
  scene.add(quad({0.0, 2.0, 2.5}, {0.0, 0.5, 0.0}, {0.5, 0.0, 0.0}), 1.0, PatchRole::kEmitter,
            glm::dvec3(5.0), glm::dvec3(20.0));
  scene.add(aheadPatch(), 1.0, PatchRole::kSeen, glm::dvec3(0.5), glm::dvec3(1.0));
  ImportantLight light;
  light.patches = {0, 1};
  light.centroid = glm::dvec3(0.0, 2.25, 2.5);
  light.share = 1.0;
  scene.lights.lights.push_back(light);
  EstimateOverlayInput in = scene.input(EstimateOverlayMode::kOff);
  in.camera = ViewCamera{0.0f, 30.0f, 90.0f};  // looking up at the ceiling
  EstimateOverlay overlay = buildEstimateOverlay(in);
  // Two quads sharing one edge: 6 outline edges, the shared one left out.
  EXPECT_EQ(overlay.outlines.size(), 6u);
  for (const OverlayShape& s : overlay.outlines) EXPECT_EQ(s.colour, kLightOutlineColour);
  ASSERT_EQ(overlay.labels.size(), 1u);
  EXPECT_EQ(overlay.labels[0].text, "1");
  glm::vec2 centre;
  ASSERT_TRUE(
      in.camera.project(glm::vec3(light.centroid - pose().centre_in_world), kW, kH, &centre));
  EXPECT_NEAR(overlay.labels[0].at.x, centre.x, 1e-2);
  EXPECT_NEAR(overlay.labels[0].at.y, centre.y, 1e-2);
  // Highlighted: filled, drawn over a dark band, in white.
  in.options.highlighted_light = 0;
  overlay = buildEstimateOverlay(in);
  EXPECT_EQ(overlay.fills.size(), 2u);
  EXPECT_EQ(overlay.outlines.size(), 12u);
  EXPECT_TRUE(overlay.labels[0].highlighted);
  // Hidden with show_lights off.
  in.options.show_lights = false;
  EXPECT_TRUE(buildEstimateOverlay(in).outlines.empty());
}

TEST(EstimateOverlay, MismatchedInputsDrawNothing) {
  Scene scene;
  scene.add(aheadPatch(), 1.0, PatchRole::kSeen, glm::dvec3(0.5), glm::dvec3(1.0));
  scene.observation.patches.clear();
  EXPECT_TRUE(buildEstimateOverlay(scene.input(EstimateOverlayMode::kReflectance)).fills.empty());
}

// A room's worth of patches (a 4 x 5 x 2.6 m shell in 0.1 x 0.1 m cells, about 8,800 patches):
// the time to build the overlay on the CPU, reported (not asserted).
TEST(EstimateOverlay, BuildTimeForARoomOfPatches) {
  Scene scene;
  const double step = 0.1;
  auto grid = [&](const glm::dvec3& origin, const glm::dvec3& u, const glm::dvec3& v, int nu,
                  int nv) {
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nv; ++j) {
        scene.add(quad(origin + u * (i * step) + v * (j * step), u * step, v * step), 1.0,
                  PatchRole::kSeen, glm::dvec3(0.5), glm::dvec3(1.0));
      }
    }
  };
  // Floor (normal +Z), ceiling (-Z), walls facing in.
  grid({-2.0, -2.0, 0.0}, {1, 0, 0}, {0, 1, 0}, 40, 50);
  grid({-2.0, -2.0, 2.6}, {0, 1, 0}, {1, 0, 0}, 50, 40);
  grid({-2.0, 3.0, 0.0}, {1, 0, 0}, {0, 0, 1}, 40, 26);
  grid({-2.0, -2.0, 0.0}, {0, 0, 1}, {1, 0, 0}, 26, 40);
  grid({-2.0, -2.0, 0.0}, {0, 1, 0}, {0, 0, 1}, 50, 26);
  grid({2.0, -2.0, 0.0}, {0, 0, 1}, {0, 1, 0}, 26, 50);
  ASSERT_GT(scene.patches.size(), 8000);
  EstimateOverlayInput in = scene.input(EstimateOverlayMode::kReflectance);
  EstimateOverlay overlay;
  const auto start = std::chrono::steady_clock::now();
  constexpr int kRuns = 5;
  for (int run = 0; run < kRuns; ++run) overlay = buildEstimateOverlay(in);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      kRuns;
  EXPECT_EQ(overlay.patches_considered, scene.patches.size());  // all face the inside
  EXPECT_GT(overlay.fills.size(), 1000u);
  EXPECT_LT(overlay.fills.size(), static_cast<size_t>(scene.patches.size()));  // some behind
  test::reportMeasured("estimate_overlay_build_ms_8800_patches", ms);
}

}  // namespace
}  // namespace relume
