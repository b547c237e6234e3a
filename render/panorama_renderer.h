#pragma once
// The panorama viewer's pass: a perspective view from the probe centre drawn by a fragment
// shader from a float lat-long texture, with exposure and sRGB/gamma tone mapping in the shader,
// seam- and pole-correct filtering (analytic texture gradients) and mip-mapped minification.
// The view math is reconstruct/probe/view_camera.h's; the tone curve reconstruct/base/tonemap.h's.
#include <cstdint>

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
  void draw(const PanoramaView& view, int width, int height, const ViewLayers& layers = {}) const;

 private:
  uint32_t program_ = 0, vao_ = 0, texture_ = 0;
  int env_width_ = 0, env_height_ = 0;
};

}  // namespace relume
