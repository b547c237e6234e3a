#include "ui/screenshot.h"

#include <array>
#include <cstdio>

#include "reconstruct/base/tonemap.h"
#include "reconstruct/io/hdr_io.h"

namespace relume {

Image imageFromSrgbBytes(const std::vector<uint8_t>& rgb, int width, int height) {
  RELUME_REQUIRE(width > 0 && height > 0, "bad size");
  RELUME_REQUIRE(rgb.size() == static_cast<size_t>(width) * height * 3, "wrong byte count");
  std::array<float, 256> linear;
  for (int c = 0; c < 256; ++c) linear[c] = srgbToLinear(static_cast<float>(c) / 255.0f);
  Image image(width, height);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = glm::vec3(linear[rgb[3 * i]], linear[rgb[3 * i + 1]], linear[rgb[3 * i + 2]]);
  }
  return image;
}

std::filesystem::path nextScreenshotPath(const std::filesystem::path& folder) {
  for (int i = 0;; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "relume-screenshot-%03d.png", i);
    std::filesystem::path path = folder / name;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return path;
  }
}

Status writeScreenshot(const std::filesystem::path& path, const std::vector<uint8_t>& rgb,
                       int width, int height) {
  return writePng(path, imageFromSrgbBytes(rgb, width, height), ToneMap{});
}

}  // namespace relume
