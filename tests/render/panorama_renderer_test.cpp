// The panorama viewer's pass (render/panorama_renderer.h) against the CPU reference
// renderViewCpu (reconstruct/probe/view_camera.h) and the tone curve of reconstruct/base/tonemap.h.
#include "render/panorama_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "reconstruct/probe/latlong.h"
#include "render/gl_context.h"
#include "render/render_target.h"
#include "support/renderer_fixture.h"
#include "support/test_support.h"

namespace relume {
namespace {

// Tests run on small targets: llvmpipe on 2 cores, also under ASan.
constexpr int kWidth = 256, kHeight = 192;
// Magnified views against renderViewCpu; see MagnifiedViewsMatchTheCpuReference.
constexpr double kMeanTolerance = 1e-3, kMaxTolerance = 0.05;

/// Smooth in the direction (so continuous across the seam and at the poles), HDR (a bright lobe
/// of ~8), strictly positive, with some structure at ~20 degrees.
glm::vec3 smoothRadiance(glm::vec3 d) {
  const glm::vec3 base = 0.6f + 0.35f * d;
  const float ripple =
      0.15f * std::sin(9.0f * d.x) * std::sin(7.0f * d.y + 1.0f) * std::cos(8.0f * d.z);
  const float lobe =
      8.0f * std::exp(12.0f * (glm::dot(d, glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f))) - 1.0f));
  return base + glm::vec3(ripple, -ripple, 0.5f * ripple) +
         glm::vec3(lobe, 0.8f * lobe, 0.5f * lobe);
}

/// A pattern with a period of ~1.2 degrees (3.4 texels of a 1024 x 512 map): about one period
/// per pixel of a wide view.
glm::vec3 highFrequencyRadiance(glm::vec3 d) {
  const float k = 300.0f;
  const float s = std::sin(k * d.x) * std::sin(k * d.y) * std::sin(k * d.z);
  return glm::vec3(0.5f + 0.45f * s, 0.5f - 0.45f * s, 0.5f);
}

template <class F>
Image makeMap(int width, int height, F radiance) {
  Image map(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      map.at(x, y) = radiance(latlong::directionFromPixel(x, y, width, height));
    }
  }
  return map;
}

class PanoramaRendererTest : public test::PanoramaRendererFixture {
 protected:
  Image render(const PanoramaView& view, int width = kWidth, int height = kHeight,
               ColorFormat format = ColorFormat::kRgba32F) {
    RenderTarget target(width, height, format);
    target.bind();
    renderer_->draw(view, width, height);
    EXPECT_EQ(takeGlErrors("draw"), "");
    return target.readback();
  }
};

double maxError(const Image& a, const Image& b, int x0, int y0, int x1, int y1) {
  double m = 0.0;
  for (int y = std::max(0, y0); y < std::min(a.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(a.width, x1); ++x) {
      const glm::vec3 d = glm::abs(a.at(x, y) - b.at(x, y));
      m = std::max<double>(m, std::max({d.x, d.y, d.z}));
    }
  }
  return m;
}

// Magnifying views (the map's texels are larger than the view's pixels) sample the finest level
// bilinearly, exactly as renderViewCpu: on llvmpipe only float rounding separates the two
// (measured mean relative ~1e-6, max abs ~5e-5 for radiance up to ~9). The tolerances, mean
// relative 1e-3 and max abs 0.05, leave room for GPUs, whose bilinear weights have 8 bits.
TEST_F(PanoramaRendererTest, MagnifiedViewsMatchTheCpuReference) {
  const Image map = makeMap(512, 256, smoothRadiance);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  ASSERT_TRUE(renderer_->hasEnvironment());
  struct Case {
    const char* name;
    ViewCamera camera;
  };
  const Case cases[] = {
      {"ahead", {0.0f, 0.0f, 30.0f}},
      {"lobe", {149.0f, 48.0f, 25.0f}},
      {"turned", {-63.0f, -20.0f, 45.0f}},
      {"wide", {20.0f, 5.0f, 60.0f}},
  };
  for (const Case& c : cases) {
    PanoramaView view;
    view.camera = c.camera;
    view.tone_map = false;
    const Image gpu = render(view);
    const Image cpu = renderViewCpu(map, c.camera, kWidth, kHeight);
    const test::ImageDifference d = test::compareImages(gpu, cpu);
    std::printf("%-8s mean relative %.2e  max abs %.2e\n", c.name, d.mean_relative, d.max_abs);
    EXPECT_TRUE(test::imagesNear(gpu, cpu, kMeanTolerance, kMaxTolerance, c.name));
  }
}

// Looking at the seam (u = 0 == 1 runs down the middle of the view). A seam that picked the
// coarsest mip level (as dFdx/dFdy of a wrapping u would) draws a line of the map's average
// colour there. Yaw 180.3 puts the seam inside 2x2 pixel quads rather than between them, where
// screen-space derivatives would hide the problem.
TEST_F(PanoramaRendererTest, SeamHasNoOutlierColumn) {
  const Image map = makeMap(512, 256, smoothRadiance);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  for (float pitch : {0.0f, 35.0f}) {
    PanoramaView view;
    view.camera = ViewCamera{180.3f, pitch, 40.0f};
    view.tone_map = false;
    const Image gpu = render(view);
    const Image cpu = renderViewCpu(map, view.camera, kWidth, kHeight);
    EXPECT_TRUE(test::imagesNear(gpu, cpu, kMeanTolerance, kMaxTolerance,
                                 pitch == 0.0f ? "seam" : "seam_up"));
    // Pixels within 2 of a place where u wraps in their row, against all other pixels.
    double seam = 0.0, elsewhere = 0.0;
    int seam_pixels = 0;
    for (int y = 0; y < kHeight; ++y) {
      std::vector<float> u(kWidth);
      for (int x = 0; x < kWidth; ++x) {
        u[x] = latlong::uvFromDirection(
                   view.camera.rayDirection({x + 0.5f, y + 0.5f}, kWidth, kHeight))
                   .x;
      }
      for (int x = 0; x < kWidth; ++x) {
        bool at_seam = false;
        for (int n = std::max(0, x - 2); n < std::min(kWidth - 1, x + 2); ++n) {
          at_seam = at_seam || std::abs(u[n + 1] - u[n]) > 0.5f;
        }
        const glm::vec3 d = glm::abs(gpu.at(x, y) - cpu.at(x, y));
        double& worst = at_seam ? seam : elsewhere;
        worst = std::max<double>(worst, std::max({d.x, d.y, d.z}));
        seam_pixels += at_seam;
      }
    }
    std::printf("pitch %4.0f: max error along the seam %.2e (%d pixels), elsewhere %.2e\n", pitch,
                seam, seam_pixels, elsewhere);
    EXPECT_GE(seam_pixels, 4 * kHeight);  // the seam crosses the whole view
    EXPECT_LE(seam, 2.0 * elsewhere + 1e-3);
  }
}

// Zenith and nadir in view (pitch +-89, the pole 1 degree from the centre): the true u
// footprint grows without bound there; the shader caps it, so no blurred hole appears. Measured
// on llvmpipe: max error within 8 pixels of the pole ~1e-5; with the uncapped footprint it is
// 0.3-2.3 (the coarsest mip levels' average colour).
TEST_F(PanoramaRendererTest, PolesHaveNoHole) {
  const Image map = makeMap(512, 256, smoothRadiance);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  for (float pitch : {89.0f, -89.0f}) {
    for (float fov : {20.0f, 50.0f}) {
      PanoramaView view;
      view.camera = ViewCamera{pitch > 0 ? 30.0f : -150.0f, pitch, fov};
      view.tone_map = false;
      const Image gpu = render(view);
      const Image cpu = renderViewCpu(map, view.camera, kWidth, kHeight);
      const std::string name = std::string(pitch > 0 ? "zenith" : "nadir") + "_fov" +
                               std::to_string(static_cast<int>(fov));
      const test::ImageDifference d = test::compareImages(gpu, cpu);
      glm::vec2 pole;
      ASSERT_TRUE(view.camera.project(glm::vec3(0, 0, pitch > 0 ? 1 : -1), kWidth, kHeight, &pole));
      const int px = static_cast<int>(pole.x), py = static_cast<int>(pole.y);
      const double at_pole = maxError(gpu, cpu, px - 8, py - 8, px + 9, py + 9);
      std::printf("%-12s mean relative %.2e  max abs %.2e  max within 8 px of the pole %.2e\n",
                  name.c_str(), d.mean_relative, d.max_abs, at_pole);
      EXPECT_TRUE(test::imagesNear(gpu, cpu, kMeanTolerance, kMaxTolerance, name));
      EXPECT_LE(at_pole, kMaxTolerance);
    }
  }
}

// A wide view of a pattern with many periods per pixel: mip-mapped (and, where the driver has
// it, anisotropic) filtering approaches the supersampled reference; point sampling (the
// reference with one sample per pixel) aliases. Measured on llvmpipe: mean relative 0.028-0.030
// and max abs 0.11-0.13 against 4x4 supersampling (the same against 8x8: the residual is
// trilinear's filter shape, not reference noise); point sampling 0.070 and 0.35. Tolerances: mean
// relative 0.06, max abs 0.25, and below 0.6 times the point-sampled error.
TEST_F(PanoramaRendererTest, MinifiedViewIsFilteredLikeSupersampling) {
  const Image map = makeMap(1024, 512, highFrequencyRadiance);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  const int width = 160, height = 120;
  for (const ViewCamera& camera :
       {ViewCamera{0.0f, 0.0f, 110.0f}, ViewCamera{180.0f, 30.0f, 100.0f}}) {
    PanoramaView view;
    view.camera = camera;
    view.tone_map = false;
    const Image gpu = render(view, width, height);
    const Image supersampled = renderViewCpu(map, camera, width, height, 4);
    const Image point = renderViewCpu(map, camera, width, height, 1);
    const test::ImageDifference filtered = test::compareImages(gpu, supersampled);
    const test::ImageDifference aliased = test::compareImages(point, supersampled);
    std::printf(
        "yaw %4.0f: GPU vs 4x4 supersampled: mean relative %.3f max %.3f; point sampled: "
        "mean relative %.3f max %.3f\n",
        camera.yaw_deg, filtered.mean_relative, filtered.max_abs, aliased.mean_relative,
        aliased.max_abs);
    EXPECT_TRUE(
        test::imagesNear(gpu, supersampled, 0.06, 0.25,
                         "minified_yaw" + std::to_string(static_cast<int>(camera.yaw_deg))));
    EXPECT_LT(filtered.mean_relative, 0.6 * aliased.mean_relative);
  }
}

// A constant map shows the same value everywhere: the tone-mapped output must be
// toneMapChannel's (float target, within 2e-4: GLSL pow vs std::pow) and toneMapToByte's
// (8-bit target, within one code: GL's float-to-unorm rounding).
TEST_F(PanoramaRendererTest, ToneMappingMatchesTheCpuCurve) {
  const glm::vec3 radiance(0.18f, 0.0021f, 3.5f);
  ASSERT_TRUE(renderer_->setEnvironment(Image(64, 32, radiance)).ok());
  const ToneMap tones[] = {
      {0.0f, true, 2.2f},  {-2.0f, true, 2.2f},  {1.5f, true, 2.2f},  {4.0f, true, 2.2f},
      {0.0f, false, 2.2f}, {-1.0f, false, 1.8f}, {2.5f, false, 2.4f},
  };
  int exact_bytes = 0, bytes = 0;
  for (const ToneMap& tone : tones) {
    PanoramaView view;
    view.camera = ViewCamera{12.0f, -7.0f, 60.0f};
    view.tone = tone;
    view.tone_map = true;
    const Image as_float = render(view, 32, 24, ColorFormat::kRgba32F);
    const Image as_byte = render(view, 32, 24, ColorFormat::kRgba8);
    const glm::vec3 expected = toneMap(radiance, tone);
    for (int c = 0; c < 3; ++c) {
      SCOPED_TRACE(testing::Message() << "exposure " << tone.exposure_stops << " srgb " << tone.srgb
                                      << " gamma " << tone.gamma << " channel " << c);
      EXPECT_NEAR(as_float.at(5, 7)[c], expected[c], 2e-4);
      EXPECT_NEAR(as_float.at(31, 23)[c], expected[c], 2e-4);
      const int code = static_cast<int>(std::lround(as_byte.at(17, 3)[c] * 255.0f));
      const int want = toneMapToByte(radiance[c], tone);
      EXPECT_LE(std::abs(code - want), 1) << code << " vs " << want;
      exact_bytes += code == want;
      ++bytes;
    }
  }
  std::printf("8-bit codes equal to toneMapToByte: %d of %d\n", exact_bytes, bytes);

  // Linear output passes radiance through unchanged (no clamping, negatives kept).
  ASSERT_TRUE(renderer_->setEnvironment(Image(16, 8, glm::vec3(12.5f, -0.25f, 0.0f))).ok());
  PanoramaView linear;
  linear.tone_map = false;
  const Image out = render(linear, 16, 16);
  EXPECT_FLOAT_EQ(out.at(8, 8).r, 12.5f);
  EXPECT_FLOAT_EQ(out.at(8, 8).g, -0.25f);
  EXPECT_FLOAT_EQ(out.at(8, 8).b, 0.0f);
}

TEST_F(PanoramaRendererTest, BadInputIsReported) {
  EXPECT_FALSE(renderer_->hasEnvironment());
  EXPECT_THROW(render(PanoramaView{}, 8, 8), PreconditionError);
  const Status empty = renderer_->setEnvironment(Image());
  EXPECT_FALSE(empty.ok());
  std::printf("empty map: %s\n", empty.message().c_str());
  EXPECT_FALSE(renderer_->hasEnvironment());
  // Non-finite texels are cleaned on upload rather than spread through the mip chain.
  Image map(8, 4, glm::vec3(1.0f));
  map.at(2, 1) = glm::vec3(NAN, INFINITY, -INFINITY);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  PanoramaView wide;
  wide.camera.fov_y_deg = 170.0f;
  wide.tone_map = false;
  const Image out = render(wide, 32, 32);
  for (const glm::vec3& p : out.pixels) {
    ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b));
  }
  EXPECT_THROW(renderer_->draw(PanoramaView{}, 0, 10), PreconditionError);
  EXPECT_EQ(takeGlErrors("bad input"), "");
}

// The viewer in its window draws into a sub-viewport too (e.g. beside a panel): the view must
// use the viewport's origin, not the framebuffer's.
TEST_F(PanoramaRendererTest, DrawsIntoAnOffsetViewport) {
  const Image map = makeMap(256, 128, smoothRadiance);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  PanoramaView view;
  view.camera = ViewCamera{40.0f, 10.0f, 50.0f};
  view.tone_map = false;
  RenderTarget target(100, 80);
  target.bind();
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  glViewport(30, 20, 64, 48);  // GL origin bottom left: Image rows 80-20-48 = 12 .. 59
  renderer_->draw(view, 64, 48);
  const Image all = target.readback();
  Image inner(64, 48);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) inner.at(x, y) = all.at(30 + x, 12 + y);
  }
  EXPECT_TRUE(test::imagesNear(inner, renderViewCpu(map, view.camera, 64, 48), kMeanTolerance,
                               kMaxTolerance, "offset_viewport"));
  EXPECT_EQ(all.at(10, 10), glm::vec3(0.0f));
}

// The same view drawn again (render mode's frames while an object moves) composites the view
// kept from the draw before: the same pixels, bit for bit, also tone mapped, with render mode's
// layers and in an offset viewport; a new camera, size or environment is sampled afresh.
TEST_F(PanoramaRendererTest, ARepeatedViewIsKeptAndGivesTheSamePixels) {
  const Image map = makeMap(256, 128, highFrequencyRadiance);
  ASSERT_TRUE(renderer_->setEnvironment(map).ok());
  PanoramaView view;
  view.camera = ViewCamera{-30.0f, 25.0f, 70.0f};
  view.tone_map = false;
  const auto drawTwice = [&](const PanoramaView& v, int w, int h, const ViewLayers& layers,
                             glm::ivec2 origin) {
    RenderTarget target(w + origin.x, h + origin.y);
    target.bind();
    glViewport(origin.x, origin.y, w, h);
    renderer_->draw(v, w, h, layers);
    const bool first_cached = renderer_->lastDrawWasCached();
    const Image first = target.readback();
    renderer_->draw(v, w, h, layers);
    EXPECT_TRUE(renderer_->lastDrawWasCached());
    EXPECT_FALSE(first_cached);
    const Image second = target.readback();
    renderer_->draw(v, w, h, layers);
    EXPECT_TRUE(renderer_->lastDrawWasCached());
    const Image third = target.readback();
    EXPECT_EQ(takeGlErrors("draw"), "");
    int differ = 0;
    for (int y = 0; y < first.height; ++y) {
      for (int x = 0; x < first.width; ++x) {
        differ += first.at(x, y) != second.at(x, y) || first.at(x, y) != third.at(x, y) ? 1 : 0;
      }
    }
    return differ;
  };
  EXPECT_EQ(drawTwice(view, 96, 64, {}, glm::ivec2(0)), 0) << "linear";
  view.tone_map = true;
  view.tone.exposure_stops = 0.5f;
  EXPECT_EQ(drawTwice(view, 95, 64, {}, glm::ivec2(7, 5)), 0) << "tone mapped, offset";
  // Render mode's layers: a half-covering overlay and a shadow, both varying per pixel.
  const int w = 80, h = 48;
  std::vector<glm::vec4> overlay(static_cast<size_t>(w * h)), shadow(overlay.size());
  for (int k = 0; k < w * h; ++k) {
    overlay[static_cast<size_t>(k)] = glm::vec4(0.1f, 0.2f, 0.3f, (k % 7) / 6.0f);
    shadow[static_cast<size_t>(k)] = glm::vec4(0.05f * (k % 5), 0.1f, 0.0f, 0.0f);
  }
  GLuint textures[2] = {0, 0};
  glCreateTextures(GL_TEXTURE_2D, 2, textures);
  for (int t = 0; t < 2; ++t) {
    glTextureStorage2D(textures[t], 1, GL_RGBA16F, w, h);
    glTextureSubImage2D(textures[t], 0, 0, 0, w, h, GL_RGBA, GL_FLOAT,
                        t == 0 ? overlay.data() : shadow.data());
  }
  EXPECT_EQ(drawTwice(view, w, h, ViewLayers{textures[0], textures[1]}, glm::ivec2(3, 0)), 0)
      << "with layers";
  glDeleteTextures(2, textures);

  // Anything that changes the photograph's view samples it afresh.
  RenderTarget target(96, 64);
  target.bind();
  renderer_->draw(view, 96, 64);
  renderer_->draw(view, 96, 64);
  EXPECT_TRUE(renderer_->lastDrawWasCached());
  renderer_->draw(view, 96, 63);
  EXPECT_FALSE(renderer_->lastDrawWasCached()) << "new size";
  PanoramaView turned = view;
  turned.camera.yaw_deg += 0.5f;
  renderer_->draw(turned, 96, 64);
  EXPECT_FALSE(renderer_->lastDrawWasCached()) << "new camera";
  renderer_->draw(turned, 96, 64);
  ASSERT_TRUE(renderer_->lastDrawWasCached());
  const Image before = target.readback();
  ASSERT_TRUE(renderer_->setEnvironment(makeMap(256, 128, smoothRadiance)).ok());
  renderer_->draw(turned, 96, 64);
  EXPECT_FALSE(renderer_->lastDrawWasCached()) << "new environment";
  renderer_->draw(turned, 96, 64);
  EXPECT_TRUE(renderer_->lastDrawWasCached());
  EXPECT_NE(target.readback().at(40, 30), before.at(40, 30)) << "the old view was kept";
}

}  // namespace
}  // namespace relume
