// Bad input for every format (OpenEXR, Radiance .hdr, PFM, PNG, JPEG): empty, truncated at many
// lengths, wrong magic, huge dimensions in the header, corrupted bytes, and NaN/Inf pixels. Each
// must give an Error naming the file (or, for NaN/Inf, a repaired image with exact counts) and
// never a crash, a hang or a huge allocation.
#include "reconstruct/io/hdr_io.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// A 16x8 uniform grey JPEG (code 188, quality 95), encoded once with OpenCV; embedded so the
// test needs no JPEG encoder.
const unsigned char kJpeg[] = {
    0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, 0x4a, 0x46, 0x49, 0x46, 0x00, 0x01, 0x01, 0x00, 0x00, 0x01,
    0x00, 0x01, 0x00, 0x00, 0xff, 0xdb, 0x00, 0x43, 0x00, 0x02, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02,
    0x01, 0x01, 0x01, 0x02, 0x02, 0x02, 0x02, 0x02, 0x04, 0x03, 0x02, 0x02, 0x02, 0x02, 0x05, 0x04,
    0x04, 0x03, 0x04, 0x06, 0x05, 0x06, 0x06, 0x06, 0x05, 0x06, 0x06, 0x06, 0x07, 0x09, 0x08, 0x06,
    0x07, 0x09, 0x07, 0x06, 0x06, 0x08, 0x0b, 0x08, 0x09, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x06, 0x08,
    0x0b, 0x0c, 0x0b, 0x0a, 0x0c, 0x09, 0x0a, 0x0a, 0x0a, 0xff, 0xdb, 0x00, 0x43, 0x01, 0x02, 0x02,
    0x02, 0x02, 0x02, 0x02, 0x05, 0x03, 0x03, 0x05, 0x0a, 0x07, 0x06, 0x07, 0x0a, 0x0a, 0x0a, 0x0a,
    0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a,
    0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a,
    0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0xff, 0xc0,
    0x00, 0x11, 0x08, 0x00, 0x08, 0x00, 0x10, 0x03, 0x01, 0x22, 0x00, 0x02, 0x11, 0x01, 0x03, 0x11,
    0x01, 0xff, 0xc4, 0x00, 0x1f, 0x00, 0x00, 0x01, 0x05, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09,
    0x0a, 0x0b, 0xff, 0xc4, 0x00, 0xb5, 0x10, 0x00, 0x02, 0x01, 0x03, 0x03, 0x02, 0x04, 0x03, 0x05,
    0x05, 0x04, 0x04, 0x00, 0x00, 0x01, 0x7d, 0x01, 0x02, 0x03, 0x00, 0x04, 0x11, 0x05, 0x12, 0x21,
    0x31, 0x41, 0x06, 0x13, 0x51, 0x61, 0x07, 0x22, 0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23,
    0x42, 0xb1, 0xc1, 0x15, 0x52, 0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17,
    0x18, 0x19, 0x1a, 0x25, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a,
    0x43, 0x44, 0x45, 0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a,
    0x63, 0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a,
    0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99,
    0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6, 0xb7,
    0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3, 0xd4, 0xd5,
    0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8, 0xe9, 0xea, 0xf1,
    0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa, 0xff, 0xc4, 0x00, 0x1f, 0x01, 0x00, 0x03,
    0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01,
    0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b, 0xff, 0xc4, 0x00, 0xb5, 0x11, 0x00,
    0x02, 0x01, 0x02, 0x04, 0x04, 0x03, 0x04, 0x07, 0x05, 0x04, 0x04, 0x00, 0x01, 0x02, 0x77, 0x00,
    0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51, 0x07, 0x61, 0x71, 0x13,
    0x22, 0x32, 0x81, 0x08, 0x14, 0x42, 0x91, 0xa1, 0xb1, 0xc1, 0x09, 0x23, 0x33, 0x52, 0xf0, 0x15,
    0x62, 0x72, 0xd1, 0x0a, 0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18, 0x19, 0x1a, 0x26, 0x27,
    0x28, 0x29, 0x2a, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45, 0x46, 0x47, 0x48, 0x49,
    0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64, 0x65, 0x66, 0x67, 0x68, 0x69,
    0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88,
    0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6,
    0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4,
    0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2,
    0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9,
    0xfa, 0xff, 0xda, 0x00, 0x0c, 0x03, 0x01, 0x00, 0x02, 0x11, 0x03, 0x11, 0x00, 0x3f, 0x00, 0xfb,
    0xc2, 0x8a, 0x28, 0xa0, 0x0f, 0xff, 0xd9,
};

using test::readBytes;
using test::writeBytes;

Image testImage(int width, int height) {
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) image.at(x, y) = glm::vec3(0.1f + x, 0.5f * y + 0.01f, 0.3f);
  }
  return image;
}

struct Sample {
  std::string name;  // also the file extension used
  ImageFormat format;
  std::string bytes;
};

// One valid file per format, made by our writers (and the embedded JPEG).
std::vector<Sample> validSamples(const fs::path& dir) {
  const Image image = testImage(16, 40);
  EXPECT_TRUE(writeExr(dir / "valid.exr", image).ok());
  EXPECT_TRUE(writeRadianceHdr(dir / "valid.hdr", image).ok());
  EXPECT_TRUE(writePfm(dir / "valid.pfm", image).ok());
  EXPECT_TRUE(writePng(dir / "valid.png", image).ok());
  return {
      {"exr", ImageFormat::kExr, readBytes(dir / "valid.exr")},
      {"hdr", ImageFormat::kRadianceHdr, readBytes(dir / "valid.hdr")},
      {"pfm", ImageFormat::kPfm, readBytes(dir / "valid.pfm")},
      {"png", ImageFormat::kPng, readBytes(dir / "valid.png")},
      {"jpg", ImageFormat::kJpeg, std::string(reinterpret_cast<const char*>(kJpeg), sizeof kJpeg)}};
}

// An Error whose message names the file, or a failure that says what came back instead.
::testing::AssertionResult failsNamingFile(const fs::path& path, const ReadOptions& options = {}) {
  const Expected<LoadedImage> loaded = readImage(path, options);
  if (loaded.ok()) {
    return ::testing::AssertionFailure()
           << path.filename() << " loaded (" << loaded->details << ")";
  }
  if (loaded.error().message.find(path.filename().string()) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "message does not name the file: " << loaded.error().message;
  }
  return ::testing::AssertionSuccess() << loaded.error().message;
}

std::string errorOf(const fs::path& path, const ReadOptions& options = {}) {
  const Expected<LoadedImage> loaded = readImage(path, options);
  return loaded.ok() ? std::string("(loaded)") : loaded.error().message;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(HdrIoBadInput, ValidSamplesLoad) {
  const fs::path dir = test::outputDir();
  for (const Sample& sample : validSamples(dir)) {
    const fs::path path = dir / ("ok." + sample.name);
    writeBytes(path, sample.bytes);
    const Expected<LoadedImage> loaded = readImage(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    EXPECT_EQ(loaded->format, sample.format) << sample.name;
    EXPECT_EQ(loaded->repairs.total(), 0u) << sample.name;
  }
}

TEST(HdrIoBadInput, JpegIsLowDynamicRangeAndDecodedToLinear) {
  const fs::path dir = test::outputDir();
  writeBytes(dir / "grey.jpg", std::string(reinterpret_cast<const char*>(kJpeg), sizeof kJpeg));
  const Expected<LoadedImage> loaded = readImage(dir / "grey.jpg");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->format, ImageFormat::kJpeg);
  EXPECT_TRUE(loaded->low_dynamic_range);
  EXPECT_EQ(loaded->details, "8-bit RGB, sRGB decoded to linear");
  ASSERT_EQ(loaded->image.width, 16);
  ASSERT_EQ(loaded->image.height, 8);
  // Code 188 +- 1 after JPEG's lossy coding: linear 0.503 within 0.005.
  for (const glm::vec3& p : loaded->image.pixels) {
    EXPECT_NEAR(p.r, 0.5029f, 0.005f);
    EXPECT_NEAR(p.b, 0.5029f, 0.005f);
  }
}

TEST(HdrIoBadInput, EmptyFileOfEveryFormat) {
  const fs::path dir = test::outputDir();
  for (const char* ext : {"exr", "hdr", "pfm", "png", "jpg"}) {
    const fs::path path = dir / (std::string("empty.") + ext);
    writeBytes(path, "");
    EXPECT_TRUE(failsNamingFile(path));
    EXPECT_TRUE(contains(errorOf(path), "empty file")) << errorOf(path);
  }
}

TEST(HdrIoBadInput, MissingFileAndDirectory) {
  const fs::path dir = test::outputDir();
  EXPECT_TRUE(failsNamingFile(dir / "does_not_exist.exr"));
  EXPECT_TRUE(contains(errorOf(dir / "does_not_exist.exr"), "file not found"));
  fs::create_directories(dir / "folder.hdr");
  EXPECT_TRUE(failsNamingFile(dir / "folder.hdr"));
  EXPECT_TRUE(contains(errorOf(dir / "folder.hdr"), "is a directory"));
}

TEST(HdrIoBadInput, TruncatedAtManyLengths) {
  const fs::path dir = test::outputDir();
  std::vector<Sample> samples = validSamples(dir);
  // The bundled DWAB sample too: its lossy decoder must also fail cleanly on cut data.
  samples.push_back(
      {"dwab.exr", ImageFormat::kExr, readBytes(test::samplePath("probes/interior.exr"))});
  for (const Sample& sample : samples) {
    const size_t size = sample.bytes.size();
    std::set<size_t> lengths = {1, 2, 3, 4, 5, 8, 12, 20, 33, 40, 60, 100, 300};
    for (int k = 1; k < 16; ++k) lengths.insert(size * k / 16);
    for (size_t tail : {1, 2, 3, 4, 8, 20}) lengths.insert(size - tail);
    for (size_t length : lengths) {
      if (length == 0 || length >= size) continue;
      const fs::path path = dir / ("cut" + std::to_string(length) + "." + sample.name);
      writeBytes(path, sample.bytes.substr(0, length));
      if (sample.format == ImageFormat::kJpeg && size - length <= 2) {
        // Only (part of) the end-of-image marker is missing: it opens, with a warning.
        const Expected<LoadedImage> loaded = readImage(path);
        ASSERT_TRUE(loaded.ok()) << loaded.error().message;
        EXPECT_EQ(loaded->warnings.size(), 1u) << "cut to " << length << " of " << size;
        continue;
      }
      EXPECT_TRUE(failsNamingFile(path)) << sample.name << " cut to " << length << " of " << size;
    }
  }
  // The messages say what is wrong, and for Radiance which scanline.
  const std::string hdr = validSamples(dir)[1].bytes;
  writeBytes(dir / "cut.hdr", hdr.substr(0, hdr.size() * 3 / 4));
  EXPECT_TRUE(contains(errorOf(dir / "cut.hdr"), "truncated Radiance file: data ends in scanline "))
      << errorOf(dir / "cut.hdr");
  writeBytes(dir / "cut3.exr", std::string("\x76\x2f\x31", 3));
  EXPECT_TRUE(contains(errorOf(dir / "cut3.exr"), "truncated OpenEXR file"))
      << errorOf(dir / "cut3.exr");
  const std::string exr = validSamples(dir)[0].bytes;
  writeBytes(dir / "cut.exr", exr.substr(0, exr.size() / 2));
  EXPECT_TRUE(contains(errorOf(dir / "cut.exr"), "truncated or corrupt"))
      << errorOf(dir / "cut.exr");
  // A JPEG cut inside its image data is truncated (libjpeg would fill the rest with grey).
  const std::string jpeg(reinterpret_cast<const char*>(kJpeg), sizeof kJpeg);
  const size_t scan = jpeg.find("\xff\xda");
  ASSERT_NE(scan, std::string::npos);
  const size_t scan_data =
      scan + 2 + ((size_t(uint8_t(jpeg[scan + 2])) << 8) | uint8_t(jpeg[scan + 3]));
  writeBytes(dir / "cut.jpg", jpeg.substr(0, scan_data + 1));
  EXPECT_TRUE(contains(errorOf(dir / "cut.jpg"), "truncated JPEG file (its data ends inside"))
      << errorOf(dir / "cut.jpg");
  const std::string pfm = validSamples(dir)[2].bytes;
  writeBytes(dir / "cut.pfm", pfm.substr(0, pfm.size() - 100));
  EXPECT_TRUE(contains(errorOf(dir / "cut.pfm"), "truncated PFM")) << errorOf(dir / "cut.pfm");
}

// A JPEG missing only its end-of-image marker opens with a warning naming the file, as other
// decoders open it, with the same pixels as the complete file.
TEST(HdrIoBadInput, AJpegWithoutItsEndMarkerOpensWithAWarning) {
  const fs::path dir = test::outputDir();
  const std::string jpeg(reinterpret_cast<const char*>(kJpeg), sizeof kJpeg);
  ASSERT_EQ(jpeg.substr(jpeg.size() - 2), std::string("\xff\xd9", 2));
  writeBytes(dir / "whole.jpg", jpeg);
  writeBytes(dir / "no-eoi.jpg", jpeg.substr(0, jpeg.size() - 2));
  const Expected<LoadedImage> whole = readImage(dir / "whole.jpg");
  const Expected<LoadedImage> cut = readImage(dir / "no-eoi.jpg");
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  ASSERT_TRUE(cut.ok()) << cut.error().message;
  EXPECT_TRUE(whole->warnings.empty());
  ASSERT_EQ(cut->warnings.size(), 1u);
  EXPECT_TRUE(contains(cut->warnings[0], "no-eoi.jpg"));
  EXPECT_TRUE(contains(cut->warnings[0], "no end-of-image marker"));
  EXPECT_EQ(cut->image.pixels, whole->image.pixels);
}

TEST(HdrIoBadInput, WrongMagic) {
  const fs::path dir = test::outputDir();
  for (const Sample& sample : validSamples(dir)) {
    std::string bytes = sample.bytes;
    bytes[0] = 'X';
    bytes[1] = 'Y';
    const fs::path path = dir / ("magic." + sample.name);
    writeBytes(path, bytes);
    EXPECT_TRUE(failsNamingFile(path));
    EXPECT_TRUE(contains(errorOf(path), "unrecognised image format: first bytes 58 59"))
        << errorOf(path);
  }
  writeBytes(dir / "text.exr", "hello world\n");
  EXPECT_TRUE(contains(errorOf(dir / "text.exr"), "\"hello wo\"")) << errorOf(dir / "text.exr");
}

void putBigEndian(std::string& bytes, size_t at, uint32_t v, int count) {
  for (int i = 0; i < count; ++i) bytes[at + i] = char((v >> (8 * (count - 1 - i))) & 0xff);
}

void putLittleEndian(std::string& bytes, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = char((v >> (8 * i)) & 0xff);
}

TEST(HdrIoBadInput, HugeDimensionsAreRejectedBeforeAllocating) {
  const fs::path dir = test::outputDir();
  std::vector<Sample> samples = validSamples(dir);
  // OpenEXR: dataWindow (0,0)-(99999,99999).
  std::string& exr = samples[0].bytes;
  const size_t window = exr.find(std::string("dataWindow\0box2i\0", 17)) + 17 + 4;
  const int32_t box[4] = {0, 0, 99999, 99999};
  std::memcpy(exr.data() + window, box, sizeof box);
  samples[1].bytes =
      "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n" + std::string(64, '\x10');
  samples[2].bytes = "PF\n100000 100000\n-1.0\n" + std::string(64, '\0');
  putBigEndian(samples[3].bytes, 16, 100000, 4);  // PNG IHDR width, height
  putBigEndian(samples[3].bytes, 20, 100000, 4);
  std::string& jpeg = samples[4].bytes;  // JPEG SOF0: length(2) precision(1) height(2) width(2)
  const size_t sof = jpeg.find("\xff\xc0");
  ASSERT_NE(sof, std::string::npos);
  putBigEndian(jpeg, sof + 5, 60000, 2);
  putBigEndian(jpeg, sof + 7, 60000, 2);
  for (const Sample& sample : samples) {
    const fs::path path = dir / ("huge." + sample.name);
    writeBytes(path, sample.bytes);
    EXPECT_TRUE(failsNamingFile(path));
    EXPECT_TRUE(contains(errorOf(path), "exceeds the limit")) << errorOf(path);
  }
  // A Radiance header with more than 32 bits of size is a parse or size error, never a wrap.
  writeBytes(dir / "wrap.hdr",
             "#?RADIANCE\n\n-Y 4294967297 +X 4294967297\n" + std::string(64, '\x10'));
  EXPECT_TRUE(failsNamingFile(dir / "wrap.hdr"));
}

// An OpenEXR attribute that claims more bytes than the file holds: OpenEXR sizes an unknown
// attribute's buffer from the claim, so a few hundred bytes could ask for 2 GB (found by
// fuzzing). Refused, naming the attribute, before OpenEXR reads the header.
TEST(HdrIoBadInput, ExrAttributeLargerThanTheFileIsRefusedBeforeAllocating) {
  const fs::path dir = test::outputDir();
  std::string exr = validSamples(dir)[0].bytes;
  const std::string name("dataWindow\0box2i\0", 17);
  const size_t size_at = exr.find(name) + name.size();
  putLittleEndian(exr, size_at, 0x7ffffff0);
  writeBytes(dir / "claims.exr", exr);
  const std::string error = errorOf(dir / "claims.exr");
  EXPECT_TRUE(failsNamingFile(dir / "claims.exr"));
  EXPECT_TRUE(contains(error, "header attribute 'dataWindow' claims 2147483632 bytes, but only"))
      << error;
  // A negative size, likewise.
  putLittleEndian(exr, size_at, 0xfffffff0u);
  writeBytes(dir / "negative.exr", exr);
  EXPECT_TRUE(contains(errorOf(dir / "negative.exr"), "claims -16 bytes"))
      << errorOf(dir / "negative.exr");
}

TEST(HdrIoBadInput, ReadOptionsLimitsApplyToEveryFormat) {
  const fs::path dir = test::outputDir();
  ReadOptions narrow;
  narrow.max_dimension = 8;  // every sample is 16 pixels wide
  ReadOptions few_pixels;
  few_pixels.max_pixels = 100;  // every sample has at least 128 pixels
  for (const Sample& sample : validSamples(dir)) {
    const fs::path path = dir / ("limit." + sample.name);
    writeBytes(path, sample.bytes);
    EXPECT_TRUE(failsNamingFile(path, narrow));
    EXPECT_TRUE(contains(errorOf(path, narrow), "pixels per side")) << errorOf(path, narrow);
    EXPECT_TRUE(failsNamingFile(path, few_pixels));
  }
  EXPECT_THROW((void)readImage(dir / "limit.exr", ReadOptions{0, 10}), PreconditionError);
}

TEST(HdrIoBadInput, CorruptedBytesNeverCrash) {
  const fs::path dir = test::outputDir();
  for (const Sample& sample : validSamples(dir)) {
    const size_t size = sample.bytes.size();
    size_t loaded = 0, failed = 0;
    for (int k = 0; k < 40; ++k) {
      std::string bytes = sample.bytes;
      // Deterministic spread of positions, denser in the header where parsers branch most.
      const size_t at =
          k < 20 ? 4 + size_t(k) * 7 % std::min<size_t>(size - 4, 200) : size * size_t(k - 19) / 22;
      bytes[std::min(at, size - 1)] ^= char(0x5a + k);
      const fs::path path = dir / ("flip" + std::to_string(k) + "." + sample.name);
      writeBytes(path, bytes);
      const Expected<LoadedImage> result = readImage(path);
      if (result.ok()) {
        ++loaded;
        EXPECT_FALSE(result->image.empty());
      } else {
        ++failed;
        EXPECT_TRUE(contains(result.error().message, path.filename().string()))
            << result.error().message;
      }
    }
    std::cout << sample.name << ": of 40 corrupted copies " << loaded << " loaded, " << failed
              << " gave an Error\n";
  }
}

// NaN, +Inf, -Inf and negatives planted at known places in the float formats come back repaired,
// with exact counts, +Inf replaced by the image's largest finite value.
TEST(HdrIoBadInput, NonFinitePixelsAreRepairedWithExactCounts) {
  const fs::path dir = test::outputDir();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Image image = testImage(16, 40);  // largest finite value: 0.5 * 39 + 0.01 = 19.51
  for (int i = 0; i < 7; ++i) image.at(i, 1).r = nan;
  for (int i = 0; i < 5; ++i) image.at(i, 2).g = inf;
  for (int i = 0; i < 3; ++i) image.at(i, 3).b = -inf;
  for (int i = 0; i < 11; ++i) image.at(i, 4).r = -0.25f - i;
  ASSERT_TRUE(writeExr(dir / "nan.exr", image).ok());
  ASSERT_TRUE(writePfm(dir / "nan.pfm", image).ok());
  for (const char* name : {"nan.exr", "nan.pfm"}) {
    const Expected<LoadedImage> loaded = readImage(dir / name);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    const RepairReport& report = loaded->repairs;
    EXPECT_EQ(report.nan_values, 7u) << name;
    EXPECT_EQ(report.inf_values, 8u) << name;
    EXPECT_EQ(report.negative_values, 11u) << name;
    EXPECT_EQ(report.most_negative, -10.25f) << name;
    EXPECT_EQ(report.summary(), "repaired 7 NaN, 8 Inf, 11 negative (min -10.25)") << name;
    EXPECT_EQ(loaded->image.at(0, 1).r, 0.0f);
    EXPECT_EQ(loaded->image.at(0, 2).g, 19.51f);
    EXPECT_EQ(loaded->image.at(0, 3).b, 0.0f);
    EXPECT_EQ(loaded->image.at(0, 4).r, 0.0f);
  }
  // Half EXR: NaN and Inf survive the conversion to half and are repaired the same way.
  ASSERT_TRUE(writeExr(dir / "nan_half.exr", image, nullptr, ExrPixelType::kHalf).ok());
  const Expected<LoadedImage> half = readImage(dir / "nan_half.exr");
  ASSERT_TRUE(half.ok()) << half.error().message;
  EXPECT_EQ(half->repairs.nan_values, 7u);
  EXPECT_EQ(half->repairs.inf_values, 8u);
  EXPECT_EQ(half->repairs.negative_values, 11u);

  // RGBE holds neither NaN, Inf nor negatives: the writer stores NaN and negatives as 0 and
  // +Inf as the largest RGBE value, so the file reads back finite with nothing to repair.
  ASSERT_TRUE(writeRadianceHdr(dir / "nan.hdr", image).ok());
  const Expected<LoadedImage> hdr = readImage(dir / "nan.hdr");
  ASSERT_TRUE(hdr.ok()) << hdr.error().message;
  EXPECT_EQ(hdr->repairs.total(), 0u);
  // A zero mantissa reads back at its bin centre: half a step of the pixel's brightest channel.
  EXPECT_LE(hdr->image.at(0, 1).r, 0.51f / 256.0f);
  EXPECT_GT(hdr->image.at(0, 2).g, 1e38f);
}

TEST(HdrIoBadInput, HandWrittenPfmAndHdrWithNonFiniteValues) {
  const fs::path dir = test::outputDir();
  // A big-endian PFM (positive scale) with NaN and -Inf: the byte order is honoured for them too.
  std::string pfm = "PF\n2 1\n1\n";
  for (float v : {std::numeric_limits<float>::quiet_NaN(), 2.0f, 3.0f, 4.0f,
                  -std::numeric_limits<float>::infinity(), -1.5f}) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    for (int shift = 24; shift >= 0; shift -= 8) pfm.push_back(char((bits >> shift) & 0xff));
  }
  writeBytes(dir / "be.pfm", pfm);
  const Expected<LoadedImage> loaded = readImage(dir / "be.pfm");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->repairs.nan_values, 1u);
  EXPECT_EQ(loaded->repairs.inf_values, 1u);
  EXPECT_EQ(loaded->repairs.negative_values, 1u);
  EXPECT_EQ(loaded->image.at(0, 0), glm::vec3(0.0f, 2.0f, 3.0f));
  EXPECT_EQ(loaded->image.at(1, 0), glm::vec3(4.0f, 0.0f, 0.0f));
}

TEST(HdrIoBadInput, MalformedHeaders) {
  const fs::path dir = test::outputDir();
  const std::pair<const char*, std::string> cases[] = {
      {"noblank.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n-Y 2 +X 2\n"},
      {"badres.hdr", "#?RADIANCE\n\n-Y 2 -Y 2\n" + std::string(16, '\x20')},
      {"badres2.hdr", "#?RADIANCE\n\nY 2 X 2 junk\n" + std::string(16, '\x20')},
      {"format.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgba\n\n-Y 1 +X 1\n" + std::string(4, '\x20')},
      {"exposure.hdr", "#?RADIANCE\nEXPOSURE=-2\n\n-Y 1 +X 1\n" + std::string(4, '\x20')},
      {"badrle.hdr",
       "#?RADIANCE\n\n-Y 1 +X 8\n" + std::string("\x02\x02\x00\x09", 4) + std::string(40, '\x01')},
      {"badrun.hdr", "#?RADIANCE\n\n-Y 1 +X 8\n" + std::string("\x02\x02\x00\x08\xff\x01", 6)},
      {"firstrepeat.hdr", "#?RADIANCE\n\n-Y 1 +X 3\n" + std::string("\x01\x01\x01\x02", 4)},
      {"size.pfm", "PF\n-3 2\n-1.0\n" + std::string(100, '\0')},
      {"scale.pfm", "PF\n1 1\nabc\n" + std::string(12, '\0')},
      {"zero.pfm", "PF\n1 1\n0\n" + std::string(12, '\0')},
      {"short.pfm", "PF\n1 1"},
      {"zero.png", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(40, '\0')},
      {"header.jpg", std::string("\xff\xd8\xff\xe0\x00\x10", 6)},
      {"nosof.jpg", std::string("\xff\xd8\xff\xda\x00\x02\xff\xd9", 8)},
  };
  for (const auto& [name, bytes] : cases) {
    writeBytes(dir / name, bytes);
    EXPECT_TRUE(failsNamingFile(dir / name)) << name;
  }
  EXPECT_TRUE(contains(errorOf(dir / "format.hdr"), "unsupported Radiance FORMAT"))
      << errorOf(dir / "format.hdr");
  EXPECT_TRUE(contains(errorOf(dir / "badres.hdr"), "bad Radiance resolution line"))
      << errorOf(dir / "badres.hdr");
  EXPECT_TRUE(contains(errorOf(dir / "badrle.hdr"), "scanline 0")) << errorOf(dir / "badrle.hdr");
}

}  // namespace
}  // namespace relume
