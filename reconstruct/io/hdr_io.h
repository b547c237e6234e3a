#pragma once
// Reading and writing images: OpenEXR (any compression, half/float, RGB/RGBA/Y), Radiance .hdr
// (RLE and flat), .pfm, and 8-bit JPEG/PNG panoramas (sRGB decoded to linear, flagged as low
// dynamic range). Non-finite and negative pixels are counted, repaired and reported.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"
#include "reconstruct/base/tonemap.h"

namespace relume {

enum class ImageFormat { kExr, kRadianceHdr, kPfm, kPng, kJpeg };
const char* formatName(ImageFormat format);

/// What was wrong with the pixels of a file and how it was repaired. Repairs: NaN -> 0,
/// +Inf -> the largest finite value of the image, -Inf and negatives -> 0.
struct RepairReport {
  size_t nan_values = 0;       // channel values that were NaN
  size_t inf_values = 0;       // +/-Inf channel values
  size_t negative_values = 0;  // finite values < 0 (lossy compression ringing, bad writers)
  float most_negative = 0.0f;  // the most negative finite value seen

  size_t total() const { return nan_values + inf_values + negative_values; }
  /// One line for a log or status bar, e.g. "repaired 12 NaN, 0 Inf, 3401 negative (min -0.02)".
  std::string summary() const;
};

struct LoadedImage {
  Image image;  // linear RGB
  ImageFormat format = ImageFormat::kExr;
  bool low_dynamic_range =
      false;            // 8-bit source: clipped highlights make light estimates unreliable
  std::string details;  // e.g. "half RGBA, DWAB compression" or "RLE"
  RepairReport repairs;
  /// What was wrong but could be read, naming the file ("the JPEG has no end-of-image marker").
  std::vector<std::string> warnings;
};

struct ReadOptions {
  int max_dimension = 65536;            // reject width or height above this
  size_t max_pixels = size_t(1) << 28;  // reject images above this many pixels (~268 M)

  bool check() const { return max_dimension > 0 && max_pixels > 0; }
};

/// Reads any supported image; the format comes from the file's magic bytes, not its extension.
/// Errors name the file and what is wrong (truncated, wrong magic, huge dimensions, ...).
Expected<LoadedImage> readImage(const std::filesystem::path& path, const ReadOptions& options = {});

/// Repairs non-finite and negative values in place and reports them.
RepairReport repairPixels(Image& image);

enum class ExrPixelType { kHalf, kFloat };

/// Writes RGB (and, when `alpha` is given, an A channel, e.g. validity) as OpenEXR, ZIP
/// compression. Atomic: written to a temporary file beside `path`, then renamed.
Status writeExr(const std::filesystem::path& path, const Image& image,
                const ScalarImage* alpha = nullptr, ExrPixelType type = ExrPixelType::kFloat);
/// Writes a tone-mapped 8-bit sRGB PNG (atomic).
Status writePng(const std::filesystem::path& path, const Image& image, const ToneMap& tone = {});
/// Writes Radiance .hdr (RLE) and .pfm (atomic); used by tests and `relume convert`.
Status writeRadianceHdr(const std::filesystem::path& path, const Image& image);
Status writePfm(const std::filesystem::path& path, const Image& image);
/// Picks the writer from the extension: .exr, .png, .hdr, .pfm.
Status writeImage(const std::filesystem::path& path, const Image& image, const ToneMap& tone = {});

}  // namespace relume
