// Render mode's passes (render/augment_renderer.h) on a room whose radiometry is set by hand, so
// every expected value is analytic: one small ceiling light of known radiance and area, known
// reflectances, and an irradiance volume that is constant (all light) and zero (without the
// important light).
#include "render/augment_renderer.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <epoxy/gl.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_scene.h"
#include "render/render_target.h"
#include "support/radiometry_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

using test::addRect;

constexpr float kPhoto = 1.0f;     // the photograph's radiance everywhere
constexpr float kRho = 0.5f;       // every real surface's reflectance
constexpr float kAllLight = 2.0f;  // the volume's irradiance from all light, any normal
const glm::vec3 kLightCentre(-1.5f, 0.0f, 3.0f);
constexpr float kLightArea = 0.0004f;  // 2 x 2 cm
constexpr float kLightRadiance = 20000.0f;
const glm::vec3 kProbe(1.5f, 0.0f, 1.2f);

// A 4 x 4 x 3 m room, x and y in [-2, 2]; a tall real pillar x in [-0.2, 0.2], y in [1.2, 1.6]
// (real shadows); materials: floor 0, walls 1, ceiling 2, lamp 3.
RoomMesh testRoom() {
  RoomMesh room;
  for (const char* m : {"floor", "walls", "ceiling", "lamp", "pillar"})
    room.materials.push_back({m});
  const double h = 3.0;
  addRect(&room, {-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 0);
  addRect(&room, {-2, -2, h}, {0, 4, 0}, {4, 0, 0}, 2);
  addRect(&room, {-2, -2, 0}, {0, 4, 0}, {0, 0, h}, 1);
  addRect(&room, {2, -2, 0}, {0, 0, h}, {0, 4, 0}, 1);
  addRect(&room, {-2, -2, 0}, {0, 0, h}, {4, 0, 0}, 1);
  addRect(&room, {-2, 2, 0}, {4, 0, 0}, {0, 0, h}, 1);
  // The pillar's four sides, facing out.
  const double x0 = -0.2, x1 = 0.2, y0 = 1.2, y1 = 1.6, top = 2.5;
  addRect(&room, {x0, y0, 0}, {x1 - x0, 0, 0}, {0, 0, top}, 4);
  addRect(&room, {x1, y0, 0}, {0, y1 - y0, 0}, {0, 0, top}, 4);
  addRect(&room, {x1, y1, 0}, {x0 - x1, 0, 0}, {0, 0, top}, 4);
  addRect(&room, {x0, y1, 0}, {0, y0 - y1, 0}, {0, 0, top}, 4);
  addRect(&room, {x0, y0, top}, {0, y1 - y0, 0}, {x1 - x0, 0, 0}, 4);
  room.mesh.update_face_normals();
  return room;
}

// `lights` copies of one light at kLightCentre facing down, of `area` and kLightRadiance times
// kLightArea / area (the same intensity).
Radiometry testRadiometry(int lights = 1, float area = kLightArea) {
  Radiometry r;
  r.reflectance.materials.resize(5);
  for (int m : {0, 1, 2, 4})
    r.reflectance.materials[static_cast<size_t>(m)].reflectance = glm::dvec3(kRho);
  for (int i = 0; i < lights; ++i) {
    ImportantLight l;
    l.centroid = glm::dvec3(kLightCentre);
    l.normal = glm::dvec3(0, 0, -1);
    l.area_m2 = area;
    l.flux = glm::dvec3(M_PI * kLightRadiance * kLightArea);
    r.lights.lights.push_back(l);
  }
  IrradianceVolume v;
  v.nx = v.ny = v.nz = 2;
  v.origin = glm::dvec3(-2, -2, 0);
  v.spacing = glm::dvec3(4, 4, 3);
  IrradianceSH constant{};
  for (auto& c : constant) c = glm::vec3(0.0f);
  IrradianceSH zero = constant;
  constant[0] = glm::vec3(kAllLight / 0.282095f);
  v.all.assign(8, constant);
  v.unimportant.assign(8, zero);
  v.invalid.assign(8, 0);
  r.volume = std::move(v);
  return r;
}

Image uniformMap(int w = 256, int h = 128) { return Image(w, h, glm::vec3(kPhoto)); }

ObjectMesh box(glm::vec3 size, glm::vec3 albedo) { return makeBoxObject(glm::dvec3(size), albedo); }

class AugmentRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = createHeadlessContext();
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(context).value();
    room_ = std::make_unique<RoomMesh>(testRoom());
    ASSERT_NO_FATAL_FAILURE(useLights(1));
    renderer_ = std::make_unique<AugmentRenderer>();
  }
  // The scene rebuilt with `lights` copies of the one light (testRadiometry).
  void useLights(int lights, float area = kLightArea) {
    ProbePose pose;
    pose.centre_in_world = glm::dvec3(kProbe);
    auto scene = RenderScene::build(*room_, testRadiometry(lights, area), uniformMap(), pose);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    scene_ = std::move(scene).value();
  }
  void TearDown() override {
    meshes_.clear();
    renderer_.reset();
    scene_.reset();
    context_.reset();
  }
  AugmentObject place(const ObjectMesh& mesh, glm::vec3 position) {
    auto gpu = ObjectGpuMesh::upload(mesh);
    EXPECT_TRUE(gpu.ok()) << gpu.error().message;
    meshes_.push_back(std::move(gpu).value());
    return {meshes_.back().get(), glm::translate(glm::mat4(1.0f), position)};
  }
  Image panorama(const std::vector<AugmentObject>& objects, const AugmentSettings& settings = {}) {
    RenderTarget target(scene_->mapWidth(), scene_->mapHeight());
    target.bind();
    renderer_->drawPanorama(*scene_, objects, settings, scene_->mapWidth(), scene_->mapHeight());
    return target.readback();
  }
  // The panorama pixel that shows world point p from the probe.
  static glm::ivec2 pixelOf(const Image& image, glm::vec3 p) {
    const glm::vec2 q = latlong::pixelFromDirection(p - kProbe, image.width, image.height);
    return glm::ivec2(q);
  }
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<RoomMesh> room_;
  std::unique_ptr<RenderScene> scene_;
  std::unique_ptr<AugmentRenderer> renderer_;
  std::vector<std::unique_ptr<ObjectGpuMesh>> meshes_;
};

// The floor point whose line to the light passes through the box standing at `at` (height h)
// near its top, where that line meets z = 0: beyond the box seen from the light.
glm::vec3 shadowPoint(glm::vec3 at, float h) {
  const glm::vec3 through = at + glm::vec3(0, 0, 0.9f * h);
  const glm::vec3 d = through - kLightCentre;
  return kLightCentre + d * (-kLightCentre.z / d.z);
}

size_t changedPixels(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] != b.pixels[i] ? 1 : 0;
  return n;
}

TEST_F(AugmentRendererTest, NoObjectIsThePhotographBitForBit) {
  const Image photo = panorama({});
  ASSERT_EQ(photo.width, 256);
  for (const glm::vec3& p : photo.pixels) ASSERT_EQ(p, glm::vec3(kPhoto));
  // With an object, then removed: the same pixels.
  const AugmentObject o = place(box({0.3f, 0.3f, 0.3f}, glm::vec3(0.6f)), {0.3f, 0.0f, 0.0f});
  const Image with = panorama({o});
  EXPECT_GT(changedPixels(with, photo), 100u);
  EXPECT_EQ(changedPixels(panorama({}), photo), 0u);
  // Before (the window's toggle) is the photograph too.
  AugmentSettings before;
  before.before = true;
  EXPECT_EQ(changedPixels(panorama({o}, before), photo), 0u);
}

// A glossy object reflects the photograph (its radiance in the mirrored direction, blurred by
// the roughness): in a uniform photograph a mirror with a specular colour and no diffuse one
// shows that colour times the photograph, whatever the direction. A diffuse object drawn with it
// (in the pass that looks reflections up) keeps exactly the colour it has alone.
TEST_F(AugmentRendererTest, AGlossyObjectReflectsThePhotograph) {
  ObjectMesh mirror = box({0.3f, 0.3f, 0.3f}, glm::vec3(0.0f));
  const glm::vec3 specular(0.5f, 0.25f, 0.125f);
  for (ObjectMaterial& m : mirror.materials) {
    m.specular = specular;
    m.roughness = 0.0f;
  }
  const glm::vec3 at(0.3f, 0.0f, 0.0f), beside(0.3f, -0.8f, 0.0f);
  const AugmentObject glossy = place(mirror, at);
  const AugmentObject matte = place(box({0.3f, 0.3f, 0.3f}, glm::vec3(0.6f)), beside);
  for (ShadingMode mode : {ShadingMode::kFast, ShadingMode::kAccurate}) {
    AugmentSettings settings;
    settings.mode = mode;
    const Image both = panorama({glossy, matte}, settings);
    const Image alone = panorama({matte}, settings);
    const glm::ivec2 top = pixelOf(both, at + glm::vec3(0.0f, 0.0f, 0.3f));
    const glm::ivec2 side = pixelOf(both, at + glm::vec3(0.15f, 0.0f, 0.15f));
    for (const glm::ivec2 q : {top, side}) {
      const glm::vec3 c = both.at(q.x, q.y);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(c[k], specular[k] * kPhoto, 2e-3f * kPhoto)
            << "mirror pixel " << q.x << "," << q.y << " channel " << k;
      }
    }
    const glm::ivec2 matte_top = pixelOf(both, beside + glm::vec3(0.0f, 0.0f, 0.3f));
    EXPECT_EQ(both.at(matte_top.x, matte_top.y), alone.at(matte_top.x, matte_top.y));
    EXPECT_GT(alone.at(matte_top.x, matte_top.y).x, 0.0f);
    if (HasFailure()) (void)writeExr(test::outputDir() / "glossy.exr", both);
  }
}

TEST_F(AugmentRendererTest, SmallLightAndABoxGiveTheAnalyticShadowAndIrradiance) {
  const glm::vec3 at(0.3f, -0.6f, 0.0f);
  const float h = 0.5f;
  const AugmentObject o = place(box({h, h, h}, glm::vec3(0.6f)), at);
  const Image image = panorama({o});
  // In the umbra: the photograph less rho/pi E of the light (a 2 cm light: the disk formula is
  // the point light's within 1e-4).
  const glm::vec3 floor_point = shadowPoint(at, h);
  RenderLight light = scene_->lights()[0];
  const glm::vec3 n(0, 0, 1);
  const glm::vec3 e = diskLightIrradiance(light, floor_point, n);
  const glm::vec3 to = kLightCentre - floor_point;
  const float point_e = kLightRadiance * kLightArea * (to.z / glm::length(to)) *
                        (to.z / glm::length(to)) / glm::dot(to, to);
  EXPECT_NEAR(e.x, point_e, 1e-3f * point_e);
  const glm::ivec2 px = pixelOf(image, floor_point);
  const glm::vec3 expected = glm::vec3(kPhoto) - kRho / float(M_PI) * e;
  EXPECT_NEAR(image.at(px.x, px.y).x, expected.x, 0.01f * expected.x)
      << "floor point " << floor_point.x << "," << floor_point.y << " pixel " << px.x << ","
      << px.y;
  // Outside the shadow (the other side of the box from the light), untouched.
  const glm::vec3 lit_point = at + glm::vec3(0.0f, 0.6f, 0.0f);
  const glm::ivec2 lit = pixelOf(image, lit_point);
  EXPECT_EQ(image.at(lit.x, lit.y), glm::vec3(kPhoto));
  if (HasFailure()) (void)writeExr(test::outputDir() / "panorama.exr", image);
  // The box top, accurate: no unimportant light, only the light, unshadowed.
  const glm::vec3 top = at + glm::vec3(0, 0, h);
  const glm::vec3 e_top = diskLightIrradiance(light, top, n);
  const glm::ivec2 tp = pixelOf(image, top);
  EXPECT_NEAR(image.at(tp.x, tp.y).x, 0.6f / float(M_PI) * e_top.x,
              0.02f * 0.6f / float(M_PI) * e_top.x);
  // Fast: the volume's total irradiance, kAllLight for any normal.
  AugmentSettings fast;
  fast.mode = ShadingMode::kFast;
  const Image fast_image = panorama({o}, fast);
  EXPECT_NEAR(fast_image.at(tp.x, tp.y).x, 0.6f / float(M_PI) * kAllLight, 1e-3f);
}

// A light straight above an object: its frustum's far side lies under the floor, where the
// floor's pixels, their depth pushed back by the polygon offset at a grazing angle, had lain
// behind it and lost the shadow. The floor under the box is in its umbra.
TEST_F(AugmentRendererTest, ALightStraightAboveAnObjectShadowsTheFloorUnderIt) {
  const glm::vec3 at(kLightCentre.x, kLightCentre.y, 1.5f);  // a box on a (virtual) shelf
  const AugmentObject o = place(box({0.5f, 0.5f, 0.5f}, glm::vec3(0.6f)), at);
  const Image image = panorama({o});
  const RenderLight light = scene_->lights()[0];
  for (float x = -1.6f; x <= -1.1f; x += 0.1f) {
    const glm::vec3 floor_point(x, 0.0f, 0.0f);
    const glm::vec3 e = diskLightIrradiance(light, floor_point, {0, 0, 1});
    const glm::ivec2 px = pixelOf(image, floor_point);
    const float expected = kPhoto - kRho / float(M_PI) * e.x;
    EXPECT_NEAR(image.at(px.x, px.y).x, expected, 0.01f * expected) << "floor x " << x;
  }
  if (HasFailure()) (void)writeExr(test::outputDir() / "straight_above.exr", image);
}

// A large light's outer penumbra reaches beyond the cone from the light's centre around the
// object (where the shadow map is fitted): a floor point that sees the light's centre past a
// sphere, but not all of its disk, loses the light of the part hidden, as a fine sum over the
// disk gives it (soft shadows from 16 map taps: within a quarter of it).
TEST_F(AugmentRendererTest, TheOuterPenumbraOfALargeLightReachesBeyondTheObjectsCone) {
  const float area = 0.5f;  // a disk of radius 0.4 m
  ASSERT_NO_FATAL_FAILURE(useLights(1, area));
  const glm::vec3 centre(-1.5f, 0.0f, 1.5f);
  const float radius = 0.3f;
  // (makeSphereObject's sphere rests on its origin.)
  const AugmentObject o =
      place(makeSphereObject(radius, glm::vec3(0.6f), 64), centre - glm::vec3(0.0f, 0.0f, radius));
  const Image image = panorama({o});
  // The floor point at the centre of the panorama's pixel that shows (-0.7, 0, 0).
  const glm::ivec2 px = pixelOf(image, {-0.7f, 0.0f, 0.0f});
  const glm::vec3 dir = latlong::directionFromPixel(px.x, px.y, image.width, image.height);
  const glm::vec3 floor_point = kProbe + dir * (-kProbe.z / dir.z);
  // The line to the light's centre passes the sphere (7 cm from it): outside the map's cone.
  const glm::vec3 to_centre = glm::normalize(kLightCentre - floor_point);
  const glm::vec3 off = centre - floor_point;
  const float miss = glm::length(off - glm::dot(off, to_centre) * to_centre) - radius;
  ASSERT_GT(miss, 0.05f);
  // The disk's irradiance at the point and the part the sphere hides, summed over a polar grid.
  const RenderLight light = scene_->lights()[0];
  const float disk = std::sqrt(area / float(M_PI));
  const glm::vec3 n(0, 0, 1);
  const auto hiddenFraction = [&](const glm::vec3& receiver) {
    const glm::vec3 to_sphere = centre - receiver;
    double all = 0.0, hidden = 0.0;
    constexpr int kRings = 200, kSectors = 400;
    for (int i = 0; i < kRings; ++i) {
      for (int j = 0; j < kSectors; ++j) {
        const float r = disk * std::sqrt((i + 0.5f) / kRings);  // equal areas
        const float a = 2.0f * float(M_PI) * (j + 0.5f) / kSectors;
        const glm::vec3 q = kLightCentre + glm::vec3(r * std::cos(a), r * std::sin(a), 0.0f);
        const glm::vec3 d = q - receiver;
        const float d2 = glm::dot(d, d);
        // cos at the floor times cos at the light, over d^2
        const double w = (d.z * d.z) / (d2 * d2);
        all += w;
        // The segment from the receiver to q against the sphere.
        const glm::vec3 u = d / std::sqrt(d2);
        const float t = glm::dot(to_sphere, u);
        const glm::vec3 miss_q = to_sphere - t * u;
        hidden += t > 0.0f && glm::dot(miss_q, miss_q) < radius * radius ? w : 0.0;
      }
    }
    return static_cast<float>(hidden / all);
  };
  const float fraction = hiddenFraction(floor_point);
  ASSERT_GT(fraction, 0.1f);
  ASSERT_LT(fraction, 0.5f);
  const float lost = kRho / float(M_PI) * diskLightIrradiance(light, floor_point, n).x * fraction;
  EXPECT_NEAR(kPhoto - image.at(px.x, px.y).x, lost, 0.25f * lost)
      << "the sphere hides " << fraction << " of the light's irradiance at floor point "
      << floor_point.x << "," << floor_point.y;
  if (HasFailure()) (void)writeExr(test::outputDir() / "outer_penumbra.exr", image);
}

// Whether the segment a-b passes through the axis-aligned box [lo, hi] (slab test).
bool segmentHitsBox(glm::vec3 a, glm::vec3 b, glm::vec3 lo, glm::vec3 hi) {
  float t0 = 0.0f, t1 = 1.0f;
  for (int k = 0; k < 3; ++k) {
    const float d = b[k] - a[k];
    if (std::abs(d) < 1e-9f) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    float u = (lo[k] - a[k]) / d, v = (hi[k] - a[k]) / d;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
  }
  return t0 <= t1;
}

bool allFinite(const Image& image) {
  for (const glm::vec3& p : image.pixels) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  }
  return true;
}

// Pixels that differ from the photograph and are not the object itself: the object drawn with
// two albedos differs between the renders exactly where it is seen (render them in the fast mode,
// where no object is black: the volume's total light is kAllLight everywhere).
size_t changedOffObject(const Image& a, const Image& b, const Image& photo) {
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    if (a.pixels[i] == b.pixels[i] && a.pixels[i] != photo.pixels[i]) ++n;
  }
  return n;
}

TEST_F(AugmentRendererTest, AnObjectBehindARealWallChangesNothing) {
  const Image photo = panorama({});
  const AugmentObject o = place(box({0.5f, 0.5f, 0.5f}, glm::vec3(0.6f)), {3.0f, 0.0f, 0.0f});
  EXPECT_EQ(changedPixels(panorama({o}), photo), 0u);
}

TEST_F(AugmentRendererTest, AnObjectInsideARealShadowAddsNoShadowFromTheBlockedLight) {
  const Image photo = panorama({});
  const glm::vec3 at(0.22f, 1.6f, 0.0f);
  const glm::vec3 size(0.1f, 0.1f, 0.1f);
  // Every corner of the object is in the pillar's shadow (testRoom).
  const glm::vec3 pillar_lo(-0.2f, 1.2f, 0.0f), pillar_hi(0.2f, 1.6f, 2.5f);
  for (int c = 0; c < 8; ++c) {
    const glm::vec3 corner =
        at + glm::vec3((c & 1) ? 0.05f : -0.05f, (c & 2) ? 0.05f : -0.05f, (c & 4) ? 0.1f : 0.0f);
    ASSERT_TRUE(segmentHitsBox(corner, kLightCentre, pillar_lo, pillar_hi)) << c;
  }
  const AugmentObject grey = place(box(size, glm::vec3(0.6f)), at);
  const AugmentObject dark = place(box(size, glm::vec3(0.3f)), at);
  AugmentSettings fast;
  fast.mode = ShadingMode::kFast;
  const Image a = panorama({grey}, fast), b = panorama({dark}, fast);
  EXPECT_EQ(changedOffObject(a, b, photo), 0u);
  // The same object in the light does cast a shadow (the test can fail).
  const glm::vec3 lit_at(0.6f, 0.6f, 0.0f);
  const AugmentObject grey_lit = place(box(size, glm::vec3(0.6f)), lit_at);
  const AugmentObject dark_lit = place(box(size, glm::vec3(0.3f)), lit_at);
  EXPECT_GT(changedOffObject(panorama({grey_lit}, fast), panorama({dark_lit}, fast), photo), 4u);
}

TEST_F(AugmentRendererTest, APerspectiveViewComposesLikeThePanorama) {
  const glm::vec3 at(0.3f, -0.6f, 0.0f);
  const float h = 0.5f;
  const AugmentObject o = place(box({h, h, h}, glm::vec3(0.6f)), at);
  PanoramaRenderer viewer;
  ASSERT_TRUE(viewer.setEnvironment(uniformMap()).ok());
  PanoramaView view;
  view.tone_map = false;
  // Look from the probe at the shadow point.
  const glm::vec3 target = shadowPoint(at, h);
  const glm::vec3 d = glm::normalize(target - kProbe);
  view.camera.yaw_deg = glm::degrees(std::atan2(d.x, d.y));
  view.camera.pitch_deg = glm::degrees(std::asin(d.z));
  view.camera.fov_y_deg = 60.0f;
  const int w = 160, h_px = 120;
  RenderTarget plain(w, h_px), augmented(w, h_px);
  plain.bind();
  viewer.draw(view, w, h_px);
  const ViewLayers none = renderer_->renderLayers(*scene_, {}, {}, view.camera, w, h_px);
  EXPECT_TRUE(none.empty());
  const ViewLayers layers = renderer_->renderLayers(*scene_, {o}, {}, view.camera, w, h_px);
  ASSERT_FALSE(layers.empty());
  augmented.bind();
  viewer.draw(view, w, h_px, layers);
  const Image photo = plain.readback(), image = augmented.readback();
  // The centre pixel looks at the shadow point: the panorama's value there.
  const glm::vec3 e = diskLightIrradiance(scene_->lights()[0], target, glm::vec3(0, 0, 1));
  const float expected = kPhoto - kRho / float(M_PI) * e.x;
  EXPECT_NEAR(image.at(w / 2, h_px / 2).x, expected, 0.01f * expected);
  // The corners are far from object and shadow: the photograph exactly.
  EXPECT_EQ(image.at(0, 0), photo.at(0, 0));
  EXPECT_EQ(image.at(w - 1, 0), photo.at(w - 1, 0));
  EXPECT_GT(changedPixels(image, photo), 100u);
  EXPECT_GE(renderer_->timings().total_ms, 0.0);
  EXPECT_EQ(renderer_->timings().lights, 1);
}

TEST_F(AugmentRendererTest, ALightInsideAnObjectIsBlockedEverywhere) {
  // A box around the lamp, cutting through the ceiling: the lamp's light is gone from the floor.
  const AugmentObject o =
      place(box({0.3f, 0.3f, 0.4f}, glm::vec3(0.6f)), kLightCentre - glm::vec3(0, 0, 0.2f));
  const Image image = panorama({o});
  for (const glm::vec3 floor_point : {glm::vec3(0.5f, 0.5f, 0.0f), glm::vec3(1.0f, -1.0f, 0.0f)}) {
    const glm::vec3 e = diskLightIrradiance(scene_->lights()[0], floor_point, glm::vec3(0, 0, 1));
    const glm::ivec2 px = pixelOf(image, floor_point);
    const float expected = kPhoto - kRho / float(M_PI) * e.x;
    EXPECT_NEAR(image.at(px.x, px.y).x, expected, 0.01f * expected) << floor_point.x;
  }
}

// The box's side lies in the wall x = 2 (touching it): the object's face wins over the wall's.
TEST_F(AugmentRendererTest, AnObjectEnclosingTheProbeShowsItsInsideEverywhere) {
  const AugmentObject o = place(box({1.0f, 1.0f, 2.0f}, glm::vec3(0.6f)), {1.5f, 0.0f, 0.0f});
  const Image image = panorama({o});
  ASSERT_TRUE(allFinite(image));
  const Image photo = panorama({});
  EXPECT_EQ(changedPixels(image, photo), image.pixels.size());
}

TEST_F(AugmentRendererTest, DegenerateObjectsDrawWithoutNonFiniteValues) {
  ObjectMesh triangle;
  triangle.positions = {{0, 0, 0}, {0.3f, 0, 0}, {0, 0, 0.3f}};
  triangle.normals.assign(3, glm::vec3(0, -1, 0));
  triangle.triangles = {{0, 1, 2}};
  triangle.triangle_material = {0};
  triangle.materials.push_back({});
  ObjectMesh zero_area = triangle;
  zero_area.positions.push_back({0.1f, 0, 0.1f});
  zero_area.normals.push_back({0, -1, 0});
  zero_area.triangles.push_back({0, 3, 3});
  zero_area.triangle_material.push_back(0);
  // An open box: one side missing.
  ObjectMesh open = box({0.3f, 0.3f, 0.3f}, glm::vec3(0.5f));
  open.triangles.resize(10);
  open.triangle_material.resize(10);
  const Image photo = panorama({});
  for (const ObjectMesh* mesh : {&triangle, &zero_area, &open}) {
    const AugmentObject o = place(*mesh, {0.5f, -0.5f, 0.0f});
    const Image image = panorama({o});
    EXPECT_TRUE(allFinite(image));
    EXPECT_GT(changedPixels(image, photo), 0u);
  }
  ObjectMesh empty;
  empty.materials.push_back({});
  EXPECT_FALSE(ObjectGpuMesh::upload(empty).ok());
}

TEST_F(AugmentRendererTest, ZeroImportantLightsLeaveOnlyTheObject) {
  ASSERT_NO_FATAL_FAILURE(useLights(0));
  EXPECT_EQ(scene_->lightCount(), 0);
  const Image photo = panorama({});
  const AugmentObject grey = place(box({0.3f, 0.3f, 0.3f}, glm::vec3(0.6f)), {0.5f, -0.5f, 0.0f});
  const AugmentObject dark = place(box({0.3f, 0.3f, 0.3f}, glm::vec3(0.3f)), {0.5f, -0.5f, 0.0f});
  AugmentSettings fast;
  fast.mode = ShadingMode::kFast;
  const Image a = panorama({grey}, fast), b = panorama({dark}, fast);
  EXPECT_EQ(changedOffObject(a, b, photo), 0u);
  EXPECT_GT(changedPixels(a, photo), 50u);
  // Accurate without lights: the volume without the important lights, which is zero here.
  const Image accurate = panorama({grey});
  const glm::ivec2 top = pixelOf(accurate, glm::vec3(0.5f, -0.5f, 0.3f));
  EXPECT_EQ(accurate.at(top.x, top.y), glm::vec3(0.0f));
}

// The shadow layer of a view, RGBA: the lost light, and the surface's distance from the eye.
std::vector<glm::vec4> shadowLayer(const ViewLayers& layers, int w, int h) {
  std::vector<glm::vec4> pixels(static_cast<size_t>(w) * h);
  glGetTextureImage(layers.shadow, 0, GL_RGBA, GL_FLOAT,
                    static_cast<GLsizei>(pixels.size() * sizeof(glm::vec4)), pixels.data());
  return pixels;
}

// The automatic shadow scale follows the view's angle: a shadow pixel of about
// kAutoShadowPixelDeg at the view's centre, 1 to 4 of the view's pixels; a scale given is kept.
TEST(AugmentShadowScale, TheAutomaticScaleFollowsTheViewsAngle) {
  const auto focal = [](int height, float fov_y_deg) {
    ViewCamera camera;
    camera.fov_y_deg = fov_y_deg;
    return camera.focalPixels(height);
  };
  EXPECT_EQ(resolvedShadowScale(0, focal(400, 70.0f)), 2);   // 0.40 degrees
  EXPECT_EQ(resolvedShadowScale(0, focal(720, 70.0f)), 3);   // 0.33
  EXPECT_EQ(resolvedShadowScale(0, focal(720, 120.0f)), 1);  // a wide view: 0.46 at 1
  EXPECT_EQ(resolvedShadowScale(0, focal(2160, 20.0f)), 4);  // a narrow 4K view: at most 4
  EXPECT_EQ(resolvedShadowScale(0, 1.0), 1);
  EXPECT_EQ(resolvedShadowScale(0, 0.0), 1);
  EXPECT_EQ(resolvedShadowScale(0, std::numeric_limits<double>::quiet_NaN()), 1);
  EXPECT_EQ(resolvedShadowScale(0, std::numeric_limits<double>::infinity()), 4);
  EXPECT_EQ(resolvedShadowScale(3, focal(400, 70.0f)), 3);
  EXPECT_EQ(resolvedShadowScale(1, focal(2160, 20.0f)), 1);
  EXPECT_EQ(resolvedShadowScale(-2, 500.0), 1);
  EXPECT_EQ(resolvedShadowScale(12, 500.0), 8);
}

// A 40-degree view from the probe past a pillar (a tall box at -0.55, 0.85) onto the wall
// behind it.
ViewCamera pillarView() {
  ViewCamera camera;
  const glm::vec3 d = glm::normalize(glm::vec3(-0.3f, 1.1f, 0.4f) - kProbe);
  camera.yaw_deg = glm::degrees(std::atan2(d.x, d.y));
  camera.pitch_deg = glm::degrees(std::asin(d.z));
  camera.fov_y_deg = 40.0f;
  return camera;
}

// The automatic scale draws exactly what the scale it resolves to draws, and says which it was.
TEST_F(AugmentRendererTest, TheAutomaticShadowScaleDrawsAsTheScaleItChose) {
  const AugmentObject o = place(box({0.2f, 0.2f, 1.2f}, glm::vec3(0.6f)), {-0.55f, 0.85f, 0.0f});
  const ViewCamera camera = pillarView();
  const int w = 240, h = 180;
  const int chosen = resolvedShadowScale(0, camera.focalPixels(h));
  ASSERT_EQ(chosen, 2);
  AugmentSettings automatic, fixed;
  automatic.shadow_scale = 0;
  fixed.shadow_scale = chosen;
  const std::vector<glm::vec4> a =
      shadowLayer(renderer_->renderLayers(*scene_, {o}, automatic, camera, w, h), w, h);
  EXPECT_EQ(renderer_->timings().shadow_scale, chosen);
  const std::vector<glm::vec4> b =
      shadowLayer(renderer_->renderLayers(*scene_, {o}, fixed, camera, w, h), w, h);
  EXPECT_EQ(renderer_->timings().shadow_scale, chosen);
  float most = 0.0f;
  size_t differ = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    most = std::max(most, a[k].x);
    differ += a[k] == b[k] ? 0 : 1;
  }
  EXPECT_GT(most, 0.01f) << "the view shows no shadow";
  EXPECT_EQ(differ, 0u);
  fixed.shadow_scale = 1;
  (void)renderer_->renderLayers(*scene_, {o}, fixed, camera, w, h);
  EXPECT_EQ(renderer_->timings().shadow_scale, 1);
}

// The shadow layer at half the view's resolution, upsampled, against the full one: the same where
// the shadow is smooth, and nothing carried across a step in depth (the pillar's edge against the
// wall behind it) onto a surface the objects do not shadow.
TEST_F(AugmentRendererTest, TheHalfResolutionShadowLayerKeepsToItsSurfaces) {
  const AugmentObject o = place(box({0.2f, 0.2f, 1.2f}, glm::vec3(0.6f)), {-0.55f, 0.85f, 0.0f});
  const ViewCamera camera = pillarView();
  const int w = 200, h = 150;
  AugmentSettings full, half;
  full.shadow_scale = 1;
  half.shadow_scale = 2;
  const std::vector<glm::vec4> a =
      shadowLayer(renderer_->renderLayers(*scene_, {o}, full, camera, w, h), w, h);
  const std::vector<glm::vec4> b =
      shadowLayer(renderer_->renderLayers(*scene_, {o}, half, camera, w, h), w, h);
  float most = 0.0f;
  for (const glm::vec4& p : a) most = std::max(most, p.x);
  ASSERT_GT(most, 0.01f);
  const auto at = [&](const std::vector<glm::vec4>& v, int x, int y) {
    return v[static_cast<size_t>(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)];
  };
  int smooth = 0, steps = 0, smooth_off = 0, carried = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::vec4 p = at(a, x, y);
      if (p.w <= 0.0f) continue;  // the object
      bool uniform = true, step_to_shadow = false;
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const glm::vec4 q = at(a, x + dx, y + dy);
          uniform = uniform && q.w > 0.0f && std::abs(q.w - p.w) < 0.03f * p.w &&
                    std::abs(q.x - p.x) < 0.01f * most;
          step_to_shadow =
              step_to_shadow || (std::abs(dx) <= 1 && std::abs(dy) <= 1 && q.w > 0.0f &&
                                 std::abs(q.w - p.w) > 0.1f * p.w && q.x > 0.05f * most);
        }
      }
      const float lost = at(b, x, y).x;
      if (uniform) {
        ++smooth;
        smooth_off += std::abs(lost - p.x) > 0.02f * most ? 1 : 0;
      }
      if (step_to_shadow && p.x == 0.0f) {
        ++steps;
        carried += lost > 0.01f * most ? 1 : 0;
      }
    }
  }
  EXPECT_GT(smooth, 1000);
  EXPECT_LE(smooth_off, smooth / 100) << smooth_off << " of " << smooth << " smooth pixels differ";
  EXPECT_GT(steps, 5) << "the view shows no shadow beside a step in depth";
  EXPECT_EQ(carried, 0) << carried << " of " << steps << " pixels beside a step took its shadow";
  if (HasFailure()) {
    // The two layers' lost light (x 1 / most), their difference, and the distance (x 1 / 8 m).
    Image full_image(w, h), half_image(w, h), difference(w, h), distance(w, h);
    for (size_t i = 0; i < a.size(); ++i) {
      full_image.pixels[i] = glm::vec3(a[i].x / most);
      half_image.pixels[i] = glm::vec3(b[i].x / most);
      difference.pixels[i] = glm::vec3(std::abs(a[i].x - b[i].x) / most);
      distance.pixels[i] = glm::vec3(a[i].w / 8.0f);
    }
    (void)writePng(test::outputDir() / "shadow_full.png", full_image);
    (void)writePng(test::outputDir() / "shadow_half.png", half_image);
    (void)writePng(test::outputDir() / "shadow_difference.png", difference);
    (void)writePng(test::outputDir() / "shadow_distance.png", distance);
  }
}

// An object dragged across a view that stands still (the window's frames): from the view's second
// frame on, the lights' passes read the room's visibility kept from it. Each frame's shadow layer
// is the one a renderer seeing that view for the first time draws (to float rounding: the kept
// visibility is 8 bits, its values fifths), also where the object stood the frame before, and
// after the view turns and turns back.
TEST_F(AugmentRendererTest, AnObjectMovingInAStillViewGivesEachFramesOwnShadow) {
  ASSERT_NO_FATAL_FAILURE(useLights(3));
  const float h = 0.5f;
  const glm::vec3 path[4] = {
      {0.3f, -0.6f, 0.0f}, {0.0f, -0.3f, 0.0f}, {0.35f, -0.55f, 0.0f}, {-0.3f, -0.8f, 0.0f}};
  ViewCamera camera;
  const glm::vec3 d = glm::normalize(shadowPoint(path[0], h) - kProbe);
  camera.yaw_deg = glm::degrees(std::atan2(d.x, d.y));
  camera.pitch_deg = glm::degrees(std::asin(d.z));
  camera.fov_y_deg = 70.0f;
  ViewCamera turned = camera;
  turned.yaw_deg += 20.0f;
  const int w = 160, h_px = 120;
  const ObjectMesh mesh = box({h, h, h}, glm::vec3(0.6f));
  const AugmentObject first = place(mesh, path[0]);
  const auto at = [&](glm::vec3 p) {
    AugmentObject o = first;
    o.world_from_object = glm::translate(glm::mat4(1.0f), p);
    return o;
  };
  AugmentRenderer fresh_renderer;
  const auto fresh = [&](glm::vec3 p, const ViewCamera& c) {
    // A view this renderer has not drawn the frame before: nothing kept.
    (void)fresh_renderer.renderLayers(*scene_, {at(p)}, {}, turned == c ? camera : turned, w, h_px);
    const std::vector<glm::vec4> layer =
        shadowLayer(fresh_renderer.renderLayers(*scene_, {at(p)}, {}, c, w, h_px), w, h_px);
    EXPECT_FALSE(fresh_renderer.keptVisibility());
    return layer;
  };
  const auto compare = [&](const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b,
                           const std::string& what) {
    float most = 0.0f, worst = 0.0f;
    for (size_t i = 0; i < a.size(); ++i) {
      most = std::max(most, b[i].x);
      worst = std::max(worst, glm::length(glm::vec3(a[i]) - glm::vec3(b[i])));
    }
    EXPECT_GT(most, 0.0f) << what << ": no shadow in the view";
    EXPECT_LE(worst, 1e-5f * most) << what;
  };
  std::vector<glm::vec4> frame;
  for (int k = 0; k < 4; ++k) {
    frame =
        shadowLayer(renderer_->renderLayers(*scene_, {at(path[k])}, {}, camera, w, h_px), w, h_px);
    EXPECT_EQ(renderer_->keptVisibility(), k > 0) << "frame " << k;
    compare(frame, fresh(path[k], camera), "frame " + std::to_string(k));
  }
  (void)renderer_->renderLayers(*scene_, {at(path[0])}, {}, turned, w, h_px);
  EXPECT_FALSE(renderer_->keptVisibility()) << "the view turned";
  frame =
      shadowLayer(renderer_->renderLayers(*scene_, {at(path[1])}, {}, camera, w, h_px), w, h_px);
  EXPECT_FALSE(renderer_->keptVisibility()) << "the view turned back";
  compare(frame, fresh(path[1], camera), "turned back");
  frame =
      shadowLayer(renderer_->renderLayers(*scene_, {at(path[2])}, {}, camera, w, h_px), w, h_px);
  EXPECT_TRUE(renderer_->keptVisibility());
  compare(frame, fresh(path[2], camera), "after turning back");
}

// Lights beyond the first 32 (a second word of each tile's light bits): 40 copies of the one
// light take 40 times its light from the umbra.
TEST_F(AugmentRendererTest, FortyLightsTakeFortyTimesOneLightsShare) {
  const glm::vec3 at(0.3f, -0.6f, 0.0f);
  const float h = 0.5f;
  const AugmentObject o = place(box({h, h, h}, glm::vec3(0.6f)), at);
  ViewCamera camera;
  const glm::vec3 d = glm::normalize(shadowPoint(at, h) - kProbe);
  camera.yaw_deg = glm::degrees(std::atan2(d.x, d.y));
  camera.pitch_deg = glm::degrees(std::asin(d.z));
  camera.fov_y_deg = 60.0f;
  const int w = 160, h_px = 120;
  const auto centreLost = [&] {
    const std::vector<glm::vec4> layer =
        shadowLayer(renderer_->renderLayers(*scene_, {o}, {}, camera, w, h_px), w, h_px);
    return layer[static_cast<size_t>(h_px / 2) * w + w / 2].x;
  };
  const float one = centreLost();
  ASSERT_GT(one, 0.0f);
  ASSERT_NO_FATAL_FAILURE(useLights(40));
  ASSERT_EQ(scene_->lightCount(), 40);
  EXPECT_NEAR(centreLost(), 40.0f * one, 0.01f * 40.0f * one);
}

// An important light left without a shadow map (settings.lights below the scene's) is still
// hidden by the object, as the volume's light is (its spheres, order-2 harmonics): the floor
// beyond the box from the light loses part of that light's share there, no more than all of it,
// and more than the floor on the box's other side; the photograph far away is untouched.
TEST_F(AugmentRendererTest, ALightWithoutAShadowMapIsHiddenAsTheVolumesLightIs) {
  const glm::vec3 at(0.3f, -0.6f, 0.0f);
  const float h = 0.5f;
  const AugmentObject o = place(box({h, h, h}, glm::vec3(0.6f)), at);
  AugmentSettings unshadowed;
  unshadowed.lights = 0;
  const Image image = panorama({o}, unshadowed);
  const glm::vec3 umbra = shadowPoint(at, h);
  const glm::vec3 n(0, 0, 1);
  ASSERT_EQ(scene_->lightCount(), 1);
  const float full = kRho / float(M_PI) * diskLightIrradiance(scene_->lights()[0], umbra, n).x;
  const auto lostAt = [&](glm::vec3 p) {
    const glm::ivec2 px = pixelOf(image, p);
    return kPhoto - image.at(px.x, px.y).x;
  };
  const float behind = lostAt(umbra);
  EXPECT_GT(behind, 0.01f * full);
  EXPECT_LT(behind, full);
  // Twice as far from the box (seen from the probe there), beyond it from the light and on its
  // side towards the light: the second loses much less (the light is not behind the box there;
  // the box's own bounce of the light can even add a little).
  const glm::vec3 beyond = at + 2.0f * (umbra - at), towards = at - 2.0f * (umbra - at);
  EXPECT_GT(lostAt(beyond), 0.0f);
  EXPECT_LT(lostAt(towards), 0.25f * lostAt(beyond)) << "lost beyond " << lostAt(beyond);
  // A far corner of the floor: a small fraction of the light's share.
  EXPECT_LT(std::abs(lostAt(glm::vec3(-1.9f, 1.9f, 0.0f))), 0.01f * full);
  if (HasFailure()) (void)writeExr(test::outputDir() / "unshadowed.exr", image);
}

// The shadow maps drawn all at once (a layered framebuffer) and a layer at a time, and the object
// views' hidden light a cube or a face at a time, give the same panorama, bit for bit, with
// several lights and two objects.
TEST_F(AugmentRendererTest, LayeredAndPerLayerShadowMapsAgree) {
  ASSERT_NO_FATAL_FAILURE(useLights(3));
  EXPECT_TRUE(renderer_->layeredShadowMaps()) << "llvmpipe has ARB_shader_viewport_layer_array";
  const std::vector<AugmentObject> objects = {
      place(box({0.5f, 0.5f, 0.5f}, glm::vec3(0.6f)), {0.3f, -0.6f, 0.0f}),
      place(box({0.2f, 0.2f, 0.8f}, glm::vec3(0.4f)), {-0.5f, 0.4f, 0.0f})};
  // One light with maps, the others hidden by the objects as the indirect light is (their
  // radiance from one side in the object views: the views' faces must not be mixed up).
  AugmentSettings one_map;
  one_map.lights = 1;
  const Image layered = panorama(objects);
  const Image layered_one = panorama(objects, one_map);
  renderer_->setLayeredShadowMaps(false);
  EXPECT_FALSE(renderer_->layeredShadowMaps());
  const Image per_layer = panorama(objects);
  EXPECT_EQ(changedPixels(layered, per_layer), 0u);
  EXPECT_EQ(changedPixels(layered_one, panorama(objects, one_map)), 0u);
  EXPECT_GT(changedPixels(layered, panorama({})), 100u);
  if (HasFailure()) {
    (void)writeExr(test::outputDir() / "layered.exr", layered);
    (void)writeExr(test::outputDir() / "per_layer.exr", per_layer);
  }
}

// A million triangles still draw (one perspective frame), at a reported frame time.
TEST_F(AugmentRendererTest, AMillionTriangleObjectStillDraws) {
  const ObjectMesh sphere = makeSphereObject(0.3, glm::vec3(0.6f), 1000);
  ASSERT_GE(sphere.triangleCount(), 990000);
  const AugmentObject o = place(sphere, {0.3f, -0.6f, 0.0f});
  ViewCamera camera;
  const glm::vec3 d = glm::normalize(glm::vec3(0.3f, -0.6f, 0.3f) - kProbe);
  camera.yaw_deg = glm::degrees(std::atan2(d.x, d.y));
  camera.pitch_deg = glm::degrees(std::asin(d.z));
  const auto start = std::chrono::steady_clock::now();
  const ViewLayers layers = renderer_->renderLayers(*scene_, {o}, {}, camera, 160, 120);
  ASSERT_FALSE(layers.empty());
  RenderTarget target(160, 120);
  target.bind();
  PanoramaRenderer viewer;
  ASSERT_TRUE(viewer.setEnvironment(uniformMap()).ok());
  PanoramaView view;
  view.camera = camera;
  view.tone_map = false;
  viewer.draw(view, 160, 120, layers);
  const Image image = target.readback();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  test::reportMeasured("million_triangle_frame_ms", ms);
  test::reportMeasured("million_triangle_gpu_total_ms", renderer_->timings().total_ms);
  EXPECT_TRUE(allFinite(image));
  // The sphere fills the middle of the view.
  EXPECT_NE(image.at(80, 60), glm::vec3(kPhoto));
}

TEST(DiskLight, IsZeroEdgeOnAndAtItsCentreAndFiniteNearIt) {
  RenderLight light;
  light.centre = glm::vec3(0, 0, 3);
  light.normal = glm::vec3(0, 0, -1);
  light.area_m2 = 0.25f;
  light.radiance = glm::vec3(10.0f);
  // A receiver in the light's own plane sees it exactly edge-on.
  EXPECT_EQ(diskLightIrradiance(light, {1, 0, 3}, {0, 0, -1}), glm::vec3(0.0f));
  EXPECT_EQ(diskLightIrradiance(light, {1, 0, 3}, {-1, 0, 0}), glm::vec3(0.0f));
  EXPECT_EQ(diskLightIrradiance(light, {0, 0, 3}, {0, 0, 1}), glm::vec3(0.0f));
  // Right under it, 1 mm away: the disk's pi L R^2 / (d^2 + R^2), close to pi L.
  const glm::vec3 e = diskLightIrradiance(light, {0, 0, 2.999f}, {0, 0, 1});
  const float r2 = 0.25f / float(M_PI);
  EXPECT_NEAR(e.x, float(M_PI) * 10.0f * r2 / (1e-6f + r2), 1e-3f);
  // Behind it: nothing.
  EXPECT_EQ(diskLightIrradiance(light, {0, 0, 3.5f}, {0, 0, -1}), glm::vec3(0.0f));
}

// The sphere the shadow maps are fitted to: exact for points on a sphere and for a box's corners,
// around every point of a cloud, never larger than the sphere about the cloud's box centre.
TEST(EnclosingSphere, HoldsEveryPointAndIsExactWhereItCanBe) {
  EXPECT_EQ(enclosingSphere({}), glm::vec4(0.0f));
  EXPECT_EQ(enclosingSphere({{1, 2, 3}}), glm::vec4(1, 2, 3, 0));
  const ObjectMesh sphere = makeSphereObject(0.25, glm::vec3(0.5f), 64);
  const glm::vec4 s = enclosingSphere(sphere.positions);
  EXPECT_NEAR(glm::distance(glm::vec3(s), glm::vec3(0, 0, 0.25f)), 0.0f, 1e-5f);
  EXPECT_NEAR(s.w, 0.25f, 1e-5f);
  std::vector<glm::vec3> corners;
  for (int k = 0; k < 8; ++k) corners.emplace_back(k & 1 ? 2 : -2, k & 2 ? 1 : -1, k & 4 ? 3 : 0);
  const glm::vec4 c = enclosingSphere(corners);
  EXPECT_NEAR(c.w, 0.5f * std::sqrt(16.0f + 4.0f + 9.0f), 1e-5f);
  // A chair-like cloud: a seat's corners and a back rising from one edge. The sphere about the
  // box's centre reaches the box's far corners; Ritter's need not.
  std::vector<glm::vec3> cloud;
  uint32_t state = 12345u;
  const auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / 16777216.0f;
  };
  for (int k = 0; k < 2000; ++k) cloud.emplace_back(next(), next(), 0.5f * next());
  for (int k = 0; k < 500; ++k) cloud.emplace_back(next(), 0.1f * next(), 0.5f + next());
  const glm::vec4 r = enclosingSphere(cloud);
  float box_radius = 0.0f;
  const glm::vec3 box_centre(0.5f, 0.5f, 0.75f);
  for (const glm::vec3& p : cloud) {
    EXPECT_LE(glm::distance(p, glm::vec3(r)), r.w * (1.0f + 1e-6f));
    box_radius = std::max(box_radius, glm::distance(p, box_centre));
  }
  EXPECT_LE(r.w, box_radius * 1.001f);
}

// A ball hides the indirect light as the one sphere it is; a box, less compact, as clusters.
TEST(OccluderSpheres, ABallIsOneSphereAndABoxIsClusters) {
  const std::vector<glm::vec4> ball =
      occluderSpheres(makeSphereObject(0.25, glm::vec3(0.5f), 64), 16);
  ASSERT_EQ(ball.size(), 1u);
  EXPECT_NEAR(glm::distance(glm::vec3(ball[0]), glm::vec3(0, 0, 0.25f)), 0.0f, 1e-5f);
  EXPECT_NEAR(ball[0].w, 0.25f, 1e-3f);  // the 64-segment sphere's area is a hair under 4 pi r^2
  const ObjectMesh box = makeBoxObject(glm::dvec3(1.0, 0.5, 0.25), glm::vec3(0.5f));
  EXPECT_GT(occluderSpheres(box, 16).size(), 1u);
}

// The cube faces' cameras are GL's cube-map faces (OpenGL 4.5, table 8.19): what a face draws at
// its normalised device x, y is what a lookup along forward + x right + y up reads, the texel at
// s = x, t = y (the object views' distances and their hidden light share this).
TEST(CubeFace, IsGlsCubeMapFace) {
  const glm::vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  const glm::vec3 forward[6] = {x, -x, y, -y, z, -z};
  const glm::vec3 right[6] = {-z, z, x, x, x, -x};  // the face's +s (sc)
  const glm::vec3 up[6] = {-y, -y, z, -z, -y, -y};  // its +t (tc)
  for (int face = 0; face < 6; ++face) {
    const RenderScene::CubeFace c = RenderScene::cubeFace(face);
    EXPECT_EQ(c.forward, forward[face]) << face;
    EXPECT_NEAR(glm::distance(c.right, right[face]), 0.0f, 1e-6f) << face;
    EXPECT_NEAR(glm::distance(c.up, up[face]), 0.0f, 1e-6f) << face;
  }
}

}  // namespace
}  // namespace relume
