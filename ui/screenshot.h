#pragma once
// Window screenshots: the displayed 8-bit pixels written as PNG without changing a code value.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"

namespace relume {

/// Decodes 8-bit sRGB RGB bytes (row 0 at the top) to linear radiance, so that writePng with the
/// default ToneMap (exposure 0, sRGB) writes back the same codes.
Image imageFromSrgbBytes(const std::vector<uint8_t>& rgb, int width, int height);

/// The first of folder/relume-screenshot-000.png, -001.png, ... that does not exist yet.
std::filesystem::path nextScreenshotPath(const std::filesystem::path& folder);

/// Writes the pixels as a PNG (atomically).
Status writeScreenshot(const std::filesystem::path& path, const std::vector<uint8_t>& rgb,
                       int width, int height);

}  // namespace relume
