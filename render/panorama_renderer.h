#pragma once
// The panorama viewer's pass: a perspective view from the probe centre drawn by a fragment
// shader from a float lat-long texture, with exposure and sRGB/gamma tone mapping in the shader,
// seam- and pole-correct filtering (analytic texture gradients) and mip-mapped minification.
// The view math is reconstruct/probe/view_camera.h's; the tone curve reconstruct/base/tonemap.h's.
#include <cstdint>

#include <glm/vec2.hpp>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"
#include "reconstruct/base/tonemap.h"
#include "reconstruct/probe/view_camera.h"

namespace relume {

struct PanoramaView {
  ViewCamera camera;
  ToneMap tone;
  /// false: write linear radiance (for float read-back and tests); true: tone-mapped display.
  bool tone_map = true;
  bool operator==(const PanoramaView&) const = default;
};

/// What render mode draws over the photograph (render/augment_renderer.h): RGBA16F textures of
/// the view's size, `overlay` premultiplied colour with its coverage in alpha, `shadow` the
/// radiance taken away in rgb. Composited as (1 - alpha) (photo - min(shadow, photo)) + overlay,
/// before tone mapping. Both 0: none.
struct ViewLayers {
  uint32_t overlay = 0, shadow = 0;
  bool empty() const { return overlay == 0 || shadow == 0; }
};

class PanoramaRenderer {
 public:
  /// Needs a current GL 4.5 context; compiles the shaders (errors throw with the log).
  PanoramaRenderer();
  ~PanoramaRenderer();
  PanoramaRenderer(const PanoramaRenderer&) = delete;
  PanoramaRenderer& operator=(const PanoramaRenderer&) = delete;

  /// Uploads a lat-long map (RGB32F, full mip chain). Replaces the previous one.
  Status setEnvironment(const Image& latlong);
  bool hasEnvironment() const { return texture_ != 0; }
  /// Draws the view into the currently bound framebuffer's viewport (width x height), with
  /// `layers` (of the same size) composited over the photograph when given.
  ///
  /// The same view drawn twice in a row (camera and size; render mode redraws it every frame
  /// while an object moves) is sampled from the photograph once: the second draw keeps that
  /// view's linear radiance in a float texture, and it and later draws of that view composite
  /// and tone map what was kept (the same numbers, bit for bit). A view that changes every draw
  /// (turning the camera) is sampled directly, as before. Views of more than kMaxCachedPixels
  /// are never kept.
  void draw(const PanoramaView& view, int width, int height, const ViewLayers& layers = {}) const;
  /// Whether the last draw composited a kept view (for tests).
  bool lastDrawWasCached() const { return last_cached_; }
  static constexpr int64_t kMaxCachedPixels = int64_t{3840} * 2160;

 private:
  struct ViewKey {
    ViewCamera camera;
    int width = 0, height = 0;
    uint64_t environment = 0;
    bool operator==(const ViewKey&) const = default;
  };
  /// Sets the view's uniforms (all but the tone curve's) in `program` for a width x height view
  /// whose viewport starts at `origin`.
  void setView(uint32_t program, const PanoramaView& view, int width, int height,
               glm::ivec2 origin) const;
  /// Draws the photograph's view alone, linear, into cache_ (made for key's size).
  void fillCache(const PanoramaView& view, const ViewKey& key) const;

  uint32_t program_ = 0, cached_program_ = 0, vao_ = 0, texture_ = 0;
  int env_width_ = 0, env_height_ = 0;
  uint64_t environment_ = 0;  // counts setEnvironment's uploads
  // The kept view (a cache: draw stays const): its key, texture (RGBA32F) and framebuffer, and
  // the previous draw's key.
  mutable ViewKey cache_key_, last_key_;
  mutable uint32_t cache_ = 0, cache_fbo_ = 0;
  mutable bool last_cached_ = false;
};

}  // namespace relume
