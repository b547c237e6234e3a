#include "render/frame.h"

#include <cstring>

#include <epoxy/gl.h>

#include "reconstruct/base/result.h"

namespace relume {

void beginWindowFrame(int width, int height, glm::vec3 clear_color) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width, height);
  glClearColor(clear_color.r, clear_color.g, clear_color.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

std::vector<uint8_t> readWindowPixels(int width, int height) {
  RELUME_REQUIRE(width > 0 && height > 0, "bad window size");
  const size_t row = static_cast<size_t>(width) * 3;
  std::vector<uint8_t> bottom_up(row * height);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  GLint pack_alignment = 4;
  glGetIntegerv(GL_PACK_ALIGNMENT, &pack_alignment);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  glPixelStorei(GL_PACK_ALIGNMENT, pack_alignment);
  // GL's rows go bottom to top; images here go top to bottom.
  std::vector<uint8_t> top_down(bottom_up.size());
  for (int y = 0; y < height; ++y) {
    std::memcpy(top_down.data() + row * y, bottom_up.data() + row * (height - 1 - y), row);
  }
  return top_down;
}

}  // namespace relume
