// Round trips of every writer/reader pair with known pixel values, hand-written Radiance and PFM
// files for the encodings our writers never produce (flat, old-style RLE, other orientations,
// EXPOSURE, XYZE), a hand-built PNG decoded to linear, the bundled DWAB sample, and pixel repair.
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/base/file_io.h"

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// Pixels spanning six decades, deterministic, strictly positive (readImage repairs negatives).
Image makeTestImage(int width, int height, float lo = 1e-3f, float hi = 1e3f) {
  Image image(width, height);
  std::mt19937 random(1234);
  std::uniform_real_distribution<float> exponent(std::log10(lo), std::log10(hi));
  for (glm::vec3& p : image.pixels) {
    p = glm::vec3(std::pow(10.0f, exponent(random)), std::pow(10.0f, exponent(random)),
                  std::pow(10.0f, exponent(random)));
  }
  return image;
}

using test::readBytes;
using test::writeBytes;

LoadedImage readOk(const fs::path& path, const ReadOptions& options = {}) {
  Expected<LoadedImage> loaded = readImage(path, options);
  EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : loaded.error().message);
  return loaded.ok() ? std::move(loaded).value() : LoadedImage{};
}

// Leftover temporary files would mean the atomic write did not clean up.
size_t filesIn(const fs::path& dir) {
  size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) n += entry.is_regular_file();
  return n;
}

// ---- EXR ------------------------------------------------------------------------------------

TEST(HdrIo, ExrFloatRoundTripIsExact) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(37, 19, 1e-6f, 1e6f);
  ASSERT_TRUE(writeExr(dir / "float.exr", image).ok());
  const LoadedImage loaded = readOk(dir / "float.exr");
  EXPECT_EQ(loaded.format, ImageFormat::kExr);
  EXPECT_FALSE(loaded.low_dynamic_range);
  EXPECT_EQ(loaded.details, "float RGB, ZIP compression");
  EXPECT_EQ(loaded.repairs.total(), 0u);
  ASSERT_EQ(loaded.image.width, 37);
  ASSERT_EQ(loaded.image.height, 19);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    ASSERT_EQ(loaded.image.pixels[i], image.pixels[i]) << "pixel " << i;
  }
  EXPECT_EQ(filesIn(dir), 1u);
}

TEST(HdrIo, ExrHalfRoundTripWithinHalfPrecision) {
  const fs::path dir = test::outputDir();
  // Normal half range; round to nearest with an 11-bit significand: relative error <= 2^-11.
  const Image image = makeTestImage(20, 10, 1e-3f, 6e4f);
  ScalarImage alpha(20, 10, 0.25f);
  ASSERT_TRUE(writeExr(dir / "half.exr", image, &alpha, ExrPixelType::kHalf).ok());
  const LoadedImage loaded = readOk(dir / "half.exr");
  EXPECT_EQ(loaded.details, "half RGBA, ZIP compression");
  double worst = 0.0;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(double(loaded.image.pixels[i][c]) - image.pixels[i][c]) /
                                  image.pixels[i][c]);
    }
  }
  EXPECT_LE(worst, std::ldexp(1.0, -11));
  RecordProperty("half_max_relative_error", std::to_string(worst));
}

TEST(HdrIo, ExrHalfClampsValuesAboveHalfRange) {
  const fs::path dir = test::outputDir();
  const Image image(2, 2, glm::vec3(1e6f, 1.0f, 0.5f));
  ASSERT_TRUE(writeExr(dir / "bright.exr", image, nullptr, ExrPixelType::kHalf).ok());
  const LoadedImage loaded = readOk(dir / "bright.exr");
  EXPECT_EQ(loaded.repairs.inf_values, 0u);  // clamped to 65504, not written as Inf
  EXPECT_EQ(loaded.image.at(1, 1), glm::vec3(65504.0f, 1.0f, 0.5f));
}

int32_t getInt32(const std::string& s, size_t at) {
  int32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}
void putInt32(std::string& s, size_t at, int32_t v) { std::memcpy(s.data() + at, &v, 4); }

// Moves a scanline EXR written by writeExr to a data window starting at (dx, dy): the header's
// windows and the y coordinate at the start of every chunk (OpenEXR file layout).
std::string offsetExrDataWindow(std::string bytes, int dx, int dy, int height) {
  size_t header_end = 0;
  for (const char* name : {"dataWindow", "displayWindow"}) {
    const size_t at = bytes.find(std::string(name) + '\0' + "box2i" + '\0');
    EXPECT_NE(at, std::string::npos);
    const size_t value = at + std::strlen(name) + 1 + 6 + 4;
    for (int k = 0; k < 4; ++k)
      putInt32(bytes, value + 4 * k, getInt32(bytes, value + 4 * k) + (k % 2 ? dy : dx));
    header_end = std::max(header_end, value + 16);
  }
  // Attributes follow in alphabetical order and end with a null byte; find it by walking.
  size_t at = 8;
  while (bytes[at] != '\0') {
    const size_t type_end = bytes.find('\0', bytes.find('\0', at) + 1);
    at = type_end + 5 + static_cast<size_t>(getInt32(bytes, type_end + 1));
  }
  const size_t table = at + 1;
  const int chunks = (height + 15) / 16;  // ZIP: 16 scanlines per chunk
  for (int c = 0; c < chunks; ++c) {
    uint64_t offset;
    std::memcpy(&offset, bytes.data() + table + 8 * size_t(c), 8);
    putInt32(bytes, offset, getInt32(bytes, offset) + dy);
  }
  return bytes;
}

TEST(HdrIo, ExrHonoursDataWindowOffset) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(9, 40);
  ASSERT_TRUE(writeExr(dir / "plain.exr", image).ok());
  writeBytes(dir / "offset.exr", offsetExrDataWindow(readBytes(dir / "plain.exr"), 5, 3, 40));
  const LoadedImage loaded = readOk(dir / "offset.exr");
  EXPECT_EQ(loaded.details, "float RGB, ZIP compression, data window offset (5, 3)");
  ASSERT_EQ(loaded.image.width, 9);
  ASSERT_EQ(loaded.image.height, 40);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    ASSERT_EQ(loaded.image.pixels[i], image.pixels[i]) << "pixel " << i;
  }
}

TEST(HdrIo, InteriorSampleLoadsAndNegativesAreRepaired) {
  const LoadedImage loaded = readOk(test::samplePath("probes/interior.exr"));
  EXPECT_EQ(loaded.format, ImageFormat::kExr);
  EXPECT_EQ(loaded.image.width, 1024);
  EXPECT_EQ(loaded.image.height, 512);
  EXPECT_NE(loaded.details.find("DWAB"), std::string::npos) << loaded.details;
  // oiiotool wrote it with "-d float" (see its ImageHistory attribute).
  EXPECT_EQ(loaded.details, "float RGB, DWAB compression");
  EXPECT_FALSE(loaded.low_dynamic_range);
  // DWAB ringing leaves small negative values; they are counted and set to 0.
  EXPECT_GT(loaded.repairs.negative_values, 0u);
  EXPECT_LT(loaded.repairs.most_negative, 0.0f);
  EXPECT_EQ(loaded.repairs.nan_values + loaded.repairs.inf_values, 0u);
  for (const glm::vec3& p : loaded.image.pixels) {
    ASSERT_TRUE(p.r >= 0 && p.g >= 0 && p.b >= 0 && std::isfinite(p.r + p.g + p.b));
  }
  const ImageStats stats = computeStats(loaded.image);
  EXPECT_GT(stats.dynamic_range_stops, 8.0);  // a real HDR probe, not a clipped LDR image
  std::cout << "interior.exr: " << loaded.details << "; " << loaded.repairs.summary()
            << "; dynamic range " << stats.dynamic_range_stops << " stops\n";
  RecordProperty("interior_negative_values", std::to_string(loaded.repairs.negative_values));
}

// ---- Radiance -------------------------------------------------------------------------------

// RGBE keeps 8 mantissa bits shared by the three channels: every channel is within half a step
// of 1/256 of the pixel's brightest channel (Radiance reconstructs at the bin centre).
void expectRgbeNear(const Image& actual, const Image& expected) {
  ASSERT_EQ(actual.width, expected.width);
  ASSERT_EQ(actual.height, expected.height);
  double worst = 0.0;
  for (size_t i = 0; i < expected.pixels.size(); ++i) {
    const glm::vec3 e = expected.pixels[i];
    const float brightest = std::max(e.r, std::max(e.g, e.b));
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(double(actual.pixels[i][c]) - e[c]) / brightest);
    }
  }
  EXPECT_LE(worst, 1.0 / 256.0 + 1e-7);
  std::cout << "RGBE worst error / brightest channel: " << worst << "\n";
}

TEST(HdrIo, RadianceRoundTripRleWithinRgbePrecision) {
  const fs::path dir = test::outputDir();
  Image image = makeTestImage(300, 7);
  for (int x = 100; x < 260; ++x) image.at(x, 2) = glm::vec3(2.0f, 1.0f, 0.5f);  // long runs
  ASSERT_TRUE(writeRadianceHdr(dir / "rle.hdr", image).ok());
  const LoadedImage loaded = readOk(dir / "rle.hdr");
  EXPECT_EQ(loaded.format, ImageFormat::kRadianceHdr);
  EXPECT_EQ(loaded.details, "RGBE, RLE scanlines, orientation -Y 7 +X 300");
  expectRgbeNear(loaded.image, image);
  // The run-length coding pays off on the constant row: smaller than flat 4 bytes per pixel.
  EXPECT_LT(fs::file_size(dir / "rle.hdr"), 300u * 7u * 4u);
}

TEST(HdrIo, RadianceNarrowImageIsWrittenFlat) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(5, 3);  // below 8 pixels new-style RLE is not allowed
  ASSERT_TRUE(writeRadianceHdr(dir / "narrow.hdr", image).ok());
  const LoadedImage loaded = readOk(dir / "narrow.hdr");
  EXPECT_EQ(loaded.details, "RGBE, flat scanlines, orientation -Y 3 +X 5");
  expectRgbeNear(loaded.image, image);
}

std::string rgbe(uint8_t r, uint8_t g, uint8_t b, uint8_t e) {
  return std::string{char(r), char(g), char(b), char(e)};
}
// Exponent 136 makes a code its own value plus the 0.5 bin centre: (m + 0.5) * 2^(136-136).
glm::vec3 unitRgbe(uint8_t r, uint8_t g, uint8_t b) {
  return glm::vec3(r + 0.5f, g + 0.5f, b + 0.5f);
}

TEST(HdrIo, RadianceFlatScanlinesWrittenByHand) {
  const fs::path dir = test::outputDir();
  std::string file = "#?RGBE\n# a comment\nFORMAT=32-bit_rle_rgbe\nSOFTWARE=hand\n\n-Y 2 +X 10\n";
  for (int i = 0; i < 20; ++i) file += rgbe(uint8_t(10 + i), uint8_t(100 + i), 3, 136);
  file[file.size() - 4] = char(128);  // last pixel: 128 * 2^(129-136) = 1.0039 (128.5/128)
  file[file.size() - 3] = char(64);
  file[file.size() - 2] = char(0);
  file[file.size() - 1] = char(129);
  writeBytes(dir / "flat.hdr", file);
  const LoadedImage loaded = readOk(dir / "flat.hdr");
  EXPECT_EQ(loaded.details, "RGBE, flat scanlines, orientation -Y 2 +X 10");
  EXPECT_EQ(loaded.image.at(0, 0), unitRgbe(10, 100, 3));
  EXPECT_EQ(loaded.image.at(9, 0), unitRgbe(19, 109, 3));
  EXPECT_EQ(loaded.image.at(0, 1), unitRgbe(20, 110, 3));
  EXPECT_EQ(loaded.image.at(9, 1), glm::vec3(128.5f, 64.5f, 0.5f) / 128.0f);
}

TEST(HdrIo, RadianceOldStyleRunLengths) {
  const fs::path dir = test::outputDir();
  // One scanline of 263: A, 3 repeats of A, B, then repeat counts 2 and 1: 2 + (1 << 8) = 258.
  std::string file = "#?RADIANCE\n\n-Y 1 +X 263\n";
  file += rgbe(7, 8, 9, 136) + rgbe(1, 1, 1, 3) + rgbe(50, 60, 70, 136) + rgbe(1, 1, 1, 2) +
          rgbe(1, 1, 1, 1);
  writeBytes(dir / "old.hdr", file);
  const LoadedImage loaded = readOk(dir / "old.hdr");
  EXPECT_EQ(loaded.details, "RGBE, old-style RLE scanlines, orientation -Y 1 +X 263");
  for (int x = 0; x < 4; ++x) EXPECT_EQ(loaded.image.at(x, 0), unitRgbe(7, 8, 9)) << x;
  for (int x = 4; x < 263; ++x) ASSERT_EQ(loaded.image.at(x, 0), unitRgbe(50, 60, 70)) << x;
}

// Pixel (x, y) of a 3x2 test pattern, stored as codes that identify it.
glm::vec3 patternCode(int x, int y) { return unitRgbe(uint8_t(10 * x + y), 0, 0); }

TEST(HdrIo, RadianceAllEightOrientations) {
  const fs::path dir = test::outputDir();
  const int width = 3, height = 2;
  for (const char* y_sign : {"-", "+"}) {
    for (const char* x_sign : {"+", "-"}) {
      for (bool x_major : {false, true}) {
        const std::string y_axis = std::string(y_sign) + "Y " + std::to_string(height);
        const std::string x_axis = std::string(x_sign) + "X " + std::to_string(width);
        const std::string resolution = x_major ? x_axis + " " + y_axis : y_axis + " " + x_axis;
        std::string file = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + resolution + "\n";
        const int majors = x_major ? width : height, minors = x_major ? height : width;
        for (int s = 0; s < majors; ++s) {
          for (int p = 0; p < minors; ++p) {
            const int along_x = x_major ? s : p, along_y = x_major ? p : s;
            const int x = x_sign[0] == '+' ? along_x : width - 1 - along_x;
            const int y = y_sign[0] == '-' ? along_y : height - 1 - along_y;  // +Y: bottom up
            file += rgbe(uint8_t(10 * x + y), 0, 0, 136);
          }
        }
        const fs::path path = dir / ("orient" + std::to_string(file.size()) + y_sign + x_sign +
                                     (x_major ? "x" : "y") + ".hdr");
        writeBytes(path, file);
        const LoadedImage loaded = readOk(path);
        ASSERT_EQ(loaded.image.width, width) << resolution;
        ASSERT_EQ(loaded.image.height, height) << resolution;
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) {
            EXPECT_EQ(loaded.image.at(x, y), patternCode(x, y))
                << resolution << " at " << x << "," << y;
          }
        }
      }
    }
  }
}

TEST(HdrIo, RadianceExposureAndXyze) {
  const fs::path dir = test::outputDir();
  // Two EXPOSURE lines multiply: stored values are 4 x the radiance.
  writeBytes(dir / "exposure.hdr",
             "#?RADIANCE\nEXPOSURE=2\nEXPOSURE=2.0\n\n-Y 1 +X 1\n" + rgbe(128, 64, 32, 131));
  const LoadedImage exposed = readOk(dir / "exposure.hdr");
  EXPECT_EQ(exposed.image.at(0, 0), glm::vec3(128.5f, 64.5f, 32.5f) / 128.0f);  // 2^(131-136)*4
  // XYZ of the D65 white (0.9505, 1, 1.089) is RGB (1, 1, 1); exponent 129 stores (m + 0.5) / 128.
  writeBytes(dir / "xyz.hdr",
             "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n" + rgbe(121, 127, 139, 129));
  const LoadedImage xyz = readOk(dir / "xyz.hdr");
  EXPECT_EQ(xyz.details.rfind("XYZE converted to RGB", 0), 0u) << xyz.details;
  // 8-bit mantissas put the stored white within 0.5% of D65 white with Y = 0.996.
  EXPECT_NEAR(xyz.image.at(0, 0).r, 0.996f, 0.01f);
  EXPECT_NEAR(xyz.image.at(0, 0).g, 0.996f, 0.01f);
  EXPECT_NEAR(xyz.image.at(0, 0).b, 0.996f, 0.01f);
}

// ---- PFM ------------------------------------------------------------------------------------

TEST(HdrIo, PfmRoundTripIsExactAndTopRowFirst) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(13, 6, 1e-8f, 1e8f);
  ASSERT_TRUE(writePfm(dir / "a.pfm", image).ok());
  const LoadedImage loaded = readOk(dir / "a.pfm");
  EXPECT_EQ(loaded.format, ImageFormat::kPfm);
  EXPECT_EQ(loaded.details, "RGB, little-endian");
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    ASSERT_EQ(loaded.image.pixels[i], image.pixels[i]) << "pixel " << i;
  }
  // The file stores the bottom row first.
  const std::string bytes = readBytes(dir / "a.pfm");
  float first;
  std::memcpy(&first, bytes.data() + bytes.find("-1.0\n") + 5, 4);
  EXPECT_EQ(first, image.at(0, 5).r);
}

TEST(HdrIo, PfmGreyBigEndianWithOtherWhitespace) {
  const fs::path dir = test::outputDir();
  std::string file = "Pf\r\n2\t2  1.0\n";
  for (float v : {1.0f, 2.0f, 3.0f, 4.0f}) {  // rows bottom to top: (1 2) is the bottom row
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    for (int shift = 24; shift >= 0; shift -= 8) file.push_back(char((bits >> shift) & 0xff));
  }
  writeBytes(dir / "grey.pfm", file);
  const LoadedImage loaded = readOk(dir / "grey.pfm");
  EXPECT_EQ(loaded.details, "grey, big-endian");
  EXPECT_EQ(loaded.image.at(0, 0), glm::vec3(3.0f));
  EXPECT_EQ(loaded.image.at(1, 0), glm::vec3(4.0f));
  EXPECT_EQ(loaded.image.at(0, 1), glm::vec3(1.0f));
  EXPECT_EQ(loaded.image.at(1, 1), glm::vec3(2.0f));
}

// ---- PNG ------------------------------------------------------------------------------------

uint32_t crc32(const std::string& data) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char byte : data) {
    crc ^= byte;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string bigEndian32(uint32_t v) {
  return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string pngChunk(const std::string& type, const std::string& data) {
  return bigEndian32(uint32_t(data.size())) + type + data + bigEndian32(crc32(type + data));
}

// A PNG built by hand (zlib "stored" blocks, filter 0), so decoding is checked against bytes no
// Relume or OpenCV code produced. `rows` are the raw samples of each row.
std::string makePng(int width, int height, int bit_depth, int colour_type,
                    const std::vector<std::string>& rows) {
  std::string raw;
  for (const std::string& row : rows) raw += '\0' + row;
  std::string zlib = "\x78\x01";
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  for (size_t at = 0; at < raw.size() || at == 0; at += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - at);
    zlib += char(at + n >= raw.size() ? 1 : 0);
    zlib += std::string{char(n & 0xff), char(n >> 8), char(~n & 0xff), char((~n >> 8) & 0xff)};
    zlib += raw.substr(at, n);
  }
  zlib += bigEndian32((b << 16) | a);
  const std::string ihdr = bigEndian32(uint32_t(width)) + bigEndian32(uint32_t(height)) +
                           char(bit_depth) + char(colour_type) + std::string(3, '\0');
  return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", zlib) +
         pngChunk("IEND", "");
}

TEST(HdrIo, PngIsLowDynamicRangeAndDecodedToLinear) {
  const fs::path dir = test::outputDir();
  // 8-bit RGB: code 188 is linear 0.5029 (sRGB), 0 is 0, 255 is 1.
  writeBytes(dir / "rgb.png",
             makePng(2, 1, 8, 2, {std::string{char(188), char(188), char(188), 0, char(255), 0}}));
  const LoadedImage rgb = readOk(dir / "rgb.png");
  EXPECT_EQ(rgb.format, ImageFormat::kPng);
  EXPECT_TRUE(rgb.low_dynamic_range);
  EXPECT_EQ(rgb.details, "8-bit RGB, sRGB decoded to linear");
  EXPECT_NEAR(rgb.image.at(0, 0).r, 0.5f, 0.005f);
  EXPECT_FLOAT_EQ(rgb.image.at(0, 0).g, srgbToLinear(188.0f / 255.0f));
  EXPECT_EQ(rgb.image.at(1, 0), glm::vec3(0.0f, 1.0f, 0.0f));  // channel order is R, G, B

  // 16-bit grey: 0x8000 -> srgbToLinear(32768 / 65535).
  writeBytes(
      dir / "grey16.png",
      makePng(1, 2, 16, 0, {std::string{char(0x80), 0}, std::string{char(0xff), char(0xff)}}));
  const LoadedImage grey = readOk(dir / "grey16.png");
  EXPECT_EQ(grey.details, "16-bit grey, sRGB decoded to linear");
  EXPECT_FLOAT_EQ(grey.image.at(0, 0).g, srgbToLinear(32768.0f / 65535.0f));
  EXPECT_EQ(grey.image.at(0, 1), glm::vec3(1.0f));

  // 8-bit RGBA: alpha is dropped, colour kept.
  writeBytes(dir / "rgba.png",
             makePng(1, 1, 8, 6, {std::string{char(255), 0, char(188), char(7)}}));
  const LoadedImage rgba = readOk(dir / "rgba.png");
  EXPECT_EQ(rgba.details, "8-bit RGBA, sRGB decoded to linear");
  EXPECT_EQ(rgba.image.at(0, 0), glm::vec3(1.0f, 0.0f, srgbToLinear(188.0f / 255.0f)));
}

TEST(HdrIo, PngRoundTripWithin8BitQuantisation) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(16, 8, 1e-4f, 1.0f);
  ASSERT_TRUE(writePng(dir / "a.png", image).ok());
  const LoadedImage loaded = readOk(dir / "a.png");
  EXPECT_TRUE(loaded.low_dynamic_range);
  double worst = 0.0;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = image.pixels[i][c];
      // Exactly the rounded sRGB code ...
      ASSERT_FLOAT_EQ(loaded.image.pixels[i][c], srgbToLinear(toneMapToByte(v, {}) / 255.0f));
      worst = std::max(worst, std::abs(double(loaded.image.pixels[i][c]) - v));
    }
  }
  // ... so within half a code step; the largest linear step is at code 255: 1 - lin(254/255).
  EXPECT_LE(worst, 0.5 * (1.0 - srgbToLinear(254.0f / 255.0f)) + 1e-6);
  std::cout << "PNG round trip worst linear error: " << worst << "\n";
}

TEST(HdrIo, PngExposureIsApplied) {
  const fs::path dir = test::outputDir();
  const Image image(1, 1, glm::vec3(0.25f));
  ASSERT_TRUE(writePng(dir / "a.png", image, ToneMap{1.0f}).ok());  // +1 stop: 0.5
  EXPECT_NEAR(readOk(dir / "a.png").image.at(0, 0).r, 0.5f, 0.005f);
}

// ---- writers --------------------------------------------------------------------------------

TEST(HdrIo, WriteImagePicksTheFormatFromTheExtension) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(9, 4, 0.01f, 1.0f);
  const std::pair<const char*, ImageFormat> cases[] = {{"a.exr", ImageFormat::kExr},
                                                       {"b.EXR", ImageFormat::kExr},
                                                       {"c.png", ImageFormat::kPng},
                                                       {"d.hdr", ImageFormat::kRadianceHdr},
                                                       {"e.pfm", ImageFormat::kPfm}};
  for (const auto& [name, format] : cases) {
    ASSERT_TRUE(writeImage(dir / name, image).ok()) << name;
    EXPECT_EQ(readOk(dir / name).format, format) << name;
  }
  const Status unknown = writeImage(dir / "f.tiff", image);
  EXPECT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("f.tiff"), std::string::npos) << unknown.message();
  EXPECT_EQ(filesIn(dir), 5u);
}

TEST(HdrIo, FormatIsDetectedFromMagicNotExtension) {
  const fs::path dir = test::outputDir();
  const Image image = makeTestImage(8, 2);
  ASSERT_TRUE(writePfm(dir / "really_pfm.exr", image).ok());
  EXPECT_EQ(readOk(dir / "really_pfm.exr").format, ImageFormat::kPfm);
  ASSERT_TRUE(writeRadianceHdr(dir / "really_hdr.png", image).ok());
  EXPECT_EQ(readOk(dir / "really_hdr.png").format, ImageFormat::kRadianceHdr);
}

TEST(HdrIo, WriteErrorsNameThePathAndLeaveNothingBehind) {
  const fs::path dir = test::outputDir();
  const Image image(4, 4, glm::vec3(1.0f));
  const Status missing = writeExr(dir / "no_such_folder" / "a.exr", image);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("no_such_folder"), std::string::npos) << missing.message();
  EXPECT_NE(missing.message().find("does not exist"), std::string::npos) << missing.message();

  writeBytes(dir / "plain_file", "x");
  const Status under_file = writePng(dir / "plain_file" / "a.png", image);
  ASSERT_FALSE(under_file.ok());
  EXPECT_NE(under_file.message().find("plain_file"), std::string::npos) << under_file.message();

  fs::create_directories(dir / "a_folder.hdr");  // renaming onto a folder must fail cleanly
  const Status onto_folder = writeRadianceHdr(dir / "a_folder.hdr", image);
  ASSERT_FALSE(onto_folder.ok());
  EXPECT_NE(onto_folder.message().find("a_folder.hdr"), std::string::npos) << onto_folder.message();
  EXPECT_EQ(filesIn(dir), 1u);  // only plain_file: no temporary left over
}

TEST(HdrIo, WriteFileAtomicallyReplacesExistingFile) {
  const fs::path dir = test::outputDir();
  ASSERT_TRUE(writeFileAtomically(dir / "f.txt", "first version, longer").ok());
  ASSERT_TRUE(writeFileAtomically(dir / "f.txt", "second").ok());
  EXPECT_EQ(readBytes(dir / "f.txt"), "second");
  EXPECT_EQ(filesIn(dir), 1u);
}

TEST(HdrIo, WritersRejectEmptyImages) {
  const fs::path dir = test::outputDir();
  EXPECT_THROW((void)writeExr(dir / "e.exr", Image()), PreconditionError);
  EXPECT_THROW((void)writePng(dir / "e.png", Image()), PreconditionError);
  const ScalarImage wrong_alpha(3, 3);
  EXPECT_THROW((void)writeExr(dir / "e.exr", Image(2, 2), &wrong_alpha), PreconditionError);
}

// ---- repair ---------------------------------------------------------------------------------

TEST(HdrIo, RepairPixelsFollowsTheDocumentedRules) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Image image(3, 1);
  image.pixels = {glm::vec3(nan, 2.0f, inf), glm::vec3(-inf, -0.5f, 7.0f),
                  glm::vec3(-0.01f, 0.0f, 1.0f)};
  const RepairReport report = repairPixels(image);
  EXPECT_EQ(report.nan_values, 1u);
  EXPECT_EQ(report.inf_values, 2u);
  EXPECT_EQ(report.negative_values, 2u);
  EXPECT_EQ(report.most_negative, -0.5f);
  EXPECT_EQ(report.total(), 5u);
  EXPECT_EQ(image.pixels[0], glm::vec3(0.0f, 2.0f, 7.0f));  // +Inf -> largest finite (7)
  EXPECT_EQ(image.pixels[1], glm::vec3(0.0f, 0.0f, 7.0f));
  EXPECT_EQ(image.pixels[2], glm::vec3(0.0f, 0.0f, 1.0f));
  EXPECT_EQ(report.summary(), "repaired 1 NaN, 2 Inf, 2 negative (min -0.5)");
  EXPECT_EQ(RepairReport{}.summary(), "no NaN, Inf or negative values");

  Image only_inf(1, 1, glm::vec3(inf));  // no finite value: +Inf -> 0
  EXPECT_EQ(repairPixels(only_inf).inf_values, 3u);
  EXPECT_EQ(only_inf.pixels[0], glm::vec3(0.0f));
}

TEST(HdrIo, FormatNames) {
  EXPECT_STREQ(formatName(ImageFormat::kExr), "OpenEXR");
  EXPECT_STREQ(formatName(ImageFormat::kRadianceHdr), "Radiance HDR");
  EXPECT_STREQ(formatName(ImageFormat::kPfm), "PFM");
  EXPECT_STREQ(formatName(ImageFormat::kPng), "PNG");
  EXPECT_STREQ(formatName(ImageFormat::kJpeg), "JPEG");
}

}  // namespace
}  // namespace relume
