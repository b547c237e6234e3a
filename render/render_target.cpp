#include "render/render_target.h"

#include <algorithm>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "render/gl_context.h"
#include "render/gl_util.h"

namespace relume {
namespace {

GLenum internalFormat(ColorFormat format) {
  switch (format) {
    case ColorFormat::kRgba8:
      return GL_RGBA8;
    case ColorFormat::kRgba16F:
      return GL_RGBA16F;
    case ColorFormat::kRgba32F:
      return GL_RGBA32F;
  }
  return GL_RGBA32F;
}

}  // namespace

RenderTarget::RenderTarget(int width, int height, ColorFormat format)
    : width_(width), height_(height), format_(format) {
  RELUME_REQUIRE(width > 0 && height > 0,
                 "render target size " + std::to_string(width) + "x" + std::to_string(height));
  (void)takeGlErrors("");  // errors of earlier work are not this target's
  glCreateTextures(GL_TEXTURE_2D, 1, &color_);
  glTextureStorage2D(color_, 1, internalFormat(format_), width_, height_);
  // Nearest: the texture is read 1:1 (composites, read-back), never resampled by accident.
  glTextureParameteri(color_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(color_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(color_, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(color_, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  // Packed depth-stencil: separate depth and stencil renderbuffers make an incomplete FBO on
  // Mesa (DESIGN.md section 6).
  glCreateRenderbuffers(1, &depth_stencil_);
  glNamedRenderbufferStorage(depth_stencil_, GL_DEPTH24_STENCIL8, width_, height_);
  glCreateFramebuffers(1, &fbo_);
  glNamedFramebufferTexture(fbo_, GL_COLOR_ATTACHMENT0, color_, 0);
  glNamedFramebufferRenderbuffer(fbo_, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                 depth_stencil_);
  glNamedFramebufferDrawBuffer(fbo_, GL_COLOR_ATTACHMENT0);
  glNamedFramebufferReadBuffer(fbo_, GL_COLOR_ATTACHMENT0);
  const GLenum status = glCheckNamedFramebufferStatus(fbo_, GL_DRAW_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    const std::string errors = takeGlErrors("GL errors");
    glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(1, &depth_stencil_);
    glDeleteTextures(1, &color_);
    throw PreconditionError("RenderTarget: " + std::to_string(width_) + "x" +
                            std::to_string(height_) +
                            " framebuffer is incomplete: " + gl::framebufferStatusName(status) +
                            (errors.empty() ? "" : "; " + errors));
  }
}

RenderTarget::~RenderTarget() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &depth_stencil_);
  glDeleteTextures(1, &color_);
}

void RenderTarget::bind() const {
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

Image RenderTarget::readback() const {
  Image image(width_, height_);
  GLint previous_read = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous_read);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  // Read straight into the image, then flip: GL's row 0 is the bottom, Image's the top.
  glReadnPixels(0, 0, width_, height_, GL_RGB, GL_FLOAT,
                static_cast<GLsizei>(image.pixels.size() * sizeof(glm::vec3)), image.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(previous_read));
  for (int y = 0; y < height_ / 2; ++y) {
    std::swap_ranges(image.pixels.begin() + static_cast<ptrdiff_t>(y) * width_,
                     image.pixels.begin() + static_cast<ptrdiff_t>(y + 1) * width_,
                     image.pixels.begin() + static_cast<ptrdiff_t>(height_ - 1 - y) * width_);
  }
  return image;
}

}  // namespace relume
