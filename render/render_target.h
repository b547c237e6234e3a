#pragma once
// An off-screen float render target (RGBA16F or RGBA32F colour + packed depth-stencil) and
// float read-back into an Image.
#include <cstdint>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"

namespace relume {

enum class ColorFormat { kRgba8, kRgba16F, kRgba32F };

class RenderTarget {
 public:
  /// Needs a current GL context. Throws PreconditionError for a non-positive size.
  RenderTarget(int width, int height, ColorFormat format = ColorFormat::kRgba32F);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  /// Binds as the draw framebuffer and sets the viewport to its size.
  void bind() const;
  int width() const { return width_; }
  int height() const { return height_; }
  uint32_t colorTexture() const { return color_; }
  /// Reads the colour attachment back as linear RGB (row 0 at the top, as Image expects).
  Image readback() const;

 private:
  int width_, height_;
  ColorFormat format_;
  uint32_t fbo_ = 0, color_ = 0, depth_stencil_ = 0;
};

}  // namespace relume
