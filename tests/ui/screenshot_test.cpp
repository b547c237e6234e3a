#include "ui/screenshot.h"

#include <gtest/gtest.h>

#include <fstream>

#include "reconstruct/base/tonemap.h"
#include "support/test_support.h"

namespace relume {
namespace {

// A screenshot must store exactly the displayed codes: decoding to linear and re-encoding with
// the default tone map (as writePng does) gives back every 8-bit value.
TEST(Screenshot, EveryCodeRoundTrips) {
  std::vector<uint8_t> bytes(256 * 3);
  for (int c = 0; c < 256; ++c) {
    bytes[3 * c] = static_cast<uint8_t>(c);
    bytes[3 * c + 1] = static_cast<uint8_t>(255 - c);
    bytes[3 * c + 2] = static_cast<uint8_t>((c * 7) % 256);
  }
  const Image image = imageFromSrgbBytes(bytes, 256, 1);
  for (int c = 0; c < 256; ++c) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(toneMapToByte(image.pixels[c][k], ToneMap{}), bytes[3 * c + k]) << c << " " << k;
    }
  }
  EXPECT_THROW(imageFromSrgbBytes(bytes, 10, 10), PreconditionError);
}

TEST(Screenshot, NumbersDoNotOverwrite) {
  const auto dir = test::outputDir();
  EXPECT_EQ(nextScreenshotPath(dir).filename(), "relume-screenshot-000.png");
  std::ofstream(dir / "relume-screenshot-000.png") << "x";
  std::ofstream(dir / "relume-screenshot-001.png") << "x";
  EXPECT_EQ(nextScreenshotPath(dir).filename(), "relume-screenshot-002.png");
}

}  // namespace
}  // namespace relume
