// Image reading dispatch (by magic bytes), pixel repair, the writers.
// The per-format codecs live in hdr_io_exr.cpp, hdr_io_radiance.cpp, hdr_io_pfm.cpp and
// hdr_io_ldr.cpp.
#include "reconstruct/io/hdr_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <system_error>

#include "reconstruct/base/file_io.h"
#include "reconstruct/io/hdr_io_internal.h"

namespace relume {

namespace hdr_io_detail {

Error fileError(const std::string& file, const std::string& what) {
  return Error{"'" + file + "': " + what};
}

std::optional<Error> checkDimensions(const std::string& file, int64_t width, int64_t height,
                                     const ReadOptions& options) {
  if (width <= 0 || height <= 0) {
    return fileError(file,
                     "invalid image size " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (width > options.max_dimension || height > options.max_dimension) {
    return fileError(file, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " exceeds the limit of " + std::to_string(options.max_dimension) +
                               " pixels per side");
  }
  // Both are at most max_dimension (an int), so the product fits in 64 bits.
  if (static_cast<uint64_t>(width) * static_cast<uint64_t>(height) > options.max_pixels) {
    return fileError(file, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " exceeds the limit of " + std::to_string(options.max_pixels) +
                               " pixels");
  }
  return std::nullopt;
}

}  // namespace hdr_io_detail

namespace {

using hdr_io_detail::fileError;

// The first bytes of a file, for an error message: hex, then the printable characters.
std::string describeBytes(const std::string& bytes) {
  const size_t n = std::min<size_t>(bytes.size(), 8);
  std::ostringstream out;
  for (size_t i = 0; i < n; ++i) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02x", static_cast<unsigned char>(bytes[i]));
    out << (i ? " " : "") << hex;
  }
  out << " (\"";
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    out << (c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '.');
  }
  out << "\")";
  return out.str();
}

struct Magic {
  ImageFormat format;
  std::string bytes;
};

const Magic* magics() {
  static const Magic kMagics[] = {
      {ImageFormat::kExr, std::string("\x76\x2f\x31\x01", 4)},
      {ImageFormat::kRadianceHdr, "#?"},
      {ImageFormat::kPng, std::string("\x89PNG\r\n\x1a\n", 8)},
      {ImageFormat::kJpeg, std::string("\xff\xd8\xff", 3)},
  };
  return kMagics;
}
constexpr size_t kMagicCount = 4;

bool isPfmSeparator(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// The format from the magic bytes; `partial` is set when the file is shorter than a magic it
// starts like (a truncated file rather than an unknown one).
std::optional<ImageFormat> detectFormat(const std::string& bytes,
                                        std::optional<ImageFormat>* partial) {
  if (bytes.size() >= 3 && bytes[0] == 'P' && (bytes[1] == 'F' || bytes[1] == 'f') &&
      isPfmSeparator(static_cast<unsigned char>(bytes[2]))) {
    return ImageFormat::kPfm;
  }
  if (bytes.size() < 3 && bytes[0] == 'P' &&
      (bytes.size() < 2 || bytes[1] == 'F' || bytes[1] == 'f')) {
    *partial = ImageFormat::kPfm;
  }
  for (size_t i = 0; i < kMagicCount; ++i) {
    const Magic& magic = magics()[i];
    if (bytes.size() >= magic.bytes.size()) {
      if (bytes.compare(0, magic.bytes.size(), magic.bytes) == 0) return magic.format;
    } else if (magic.bytes.compare(0, bytes.size(), bytes) == 0) {
      *partial = magic.format;
    }
  }
  return std::nullopt;
}

Expected<std::string> readFileBytes(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    if (status.type() == std::filesystem::file_type::not_found ||
        ec == std::errc::no_such_file_or_directory) {
      return fileError(file, "file not found");
    }
    return fileError(file, "cannot access file: " + ec.message());
  }
  if (std::filesystem::is_directory(status))
    return fileError(file, "is a directory, not an image file");
  if (!std::filesystem::is_regular_file(status)) return fileError(file, "is not a regular file");

  std::ifstream in(path, std::ios::binary);
  if (!in) return fileError(file, std::string("cannot open file: ") + std::strerror(errno));
  std::string bytes;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec) bytes.reserve(static_cast<size_t>(size));
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) return fileError(file, "read error");
  if (bytes.empty()) return fileError(file, "empty file (0 bytes)");
  return bytes;
}

Expected<LoadedImage> decode(ImageFormat format, const std::string& bytes, const std::string& file,
                             const ReadOptions& options) {
  switch (format) {
    case ImageFormat::kExr:
      return hdr_io_detail::decodeExr(bytes, file, options);
    case ImageFormat::kRadianceHdr:
      return hdr_io_detail::decodeRadianceHdr(bytes, file, options);
    case ImageFormat::kPfm:
      return hdr_io_detail::decodePfm(bytes, file, options);
    case ImageFormat::kPng:
    case ImageFormat::kJpeg:
      return hdr_io_detail::decodeLdr(bytes, file, format, options);
  }
  return fileError(file, "unsupported format");
}

}  // namespace

const char* formatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::kExr:
      return "OpenEXR";
    case ImageFormat::kRadianceHdr:
      return "Radiance HDR";
    case ImageFormat::kPfm:
      return "PFM";
    case ImageFormat::kPng:
      return "PNG";
    case ImageFormat::kJpeg:
      return "JPEG";
  }
  return "unknown";
}

std::string RepairReport::summary() const {
  if (total() == 0) return "no NaN, Inf or negative values";
  char line[160];
  std::snprintf(line, sizeof line, "repaired %zu NaN, %zu Inf, %zu negative (min %g)", nan_values,
                inf_values, negative_values, static_cast<double>(most_negative));
  return line;
}

RepairReport repairPixels(Image& image) {
  RepairReport report;
  float largest = 0.0f;  // +Inf becomes this; 0 when the image has no positive finite value
  for (const glm::vec3& p : image.pixels) {
    for (int c = 0; c < 3; ++c) {
      if (std::isfinite(p[c])) largest = std::max(largest, p[c]);
    }
  }
  for (glm::vec3& p : image.pixels) {
    for (int c = 0; c < 3; ++c) {
      float& v = p[c];
      if (std::isnan(v)) {
        ++report.nan_values;
        v = 0.0f;
      } else if (std::isinf(v)) {
        ++report.inf_values;
        v = v > 0.0f ? largest : 0.0f;
      } else if (v < 0.0f) {
        ++report.negative_values;
        report.most_negative = std::min(report.most_negative, v);
        v = 0.0f;
      }
    }
  }
  return report;
}

Expected<LoadedImage> readImage(const std::filesystem::path& path, const ReadOptions& options) {
  RELUME_REQUIRE(options.check(), "invalid ReadOptions");
  const std::string file = path.string();
  Expected<std::string> bytes = readFileBytes(path);
  if (!bytes) return bytes.error();

  std::optional<ImageFormat> partial;
  const std::optional<ImageFormat> format = detectFormat(*bytes, &partial);
  if (!format) {
    if (partial) {
      return fileError(file, std::string("truncated ") + formatName(*partial) + " file (only " +
                                 std::to_string(bytes->size()) + " bytes)");
    }
    return fileError(file, "unrecognised image format: first bytes " + describeBytes(*bytes) +
                               "; expected OpenEXR, Radiance .hdr, PFM, PNG or JPEG");
  }

  Expected<LoadedImage> loaded = [&]() -> Expected<LoadedImage> {
    try {
      return decode(*format, *bytes, file, options);
    } catch (const std::bad_alloc&) {  // a size within ReadOptions can still exceed memory
      return fileError(file, "out of memory for the decoded image");
    }
  }();
  if (!loaded) return loaded;
  loaded->format = *format;
  loaded->repairs = repairPixels(loaded->image);
  return loaded;
}

Status writeExr(const std::filesystem::path& path, const Image& image, const ScalarImage* alpha,
                ExrPixelType type) {
  Expected<std::string> bytes = hdr_io_detail::encodeExr(image, alpha, type, path.string());
  if (!bytes) return bytes.error();
  return writeFileAtomically(path, *bytes);
}

Status writePng(const std::filesystem::path& path, const Image& image, const ToneMap& tone) {
  Expected<std::string> bytes = hdr_io_detail::encodePng(image, tone, path.string());
  if (!bytes) return bytes.error();
  return writeFileAtomically(path, *bytes);
}

Status writeRadianceHdr(const std::filesystem::path& path, const Image& image) {
  return writeFileAtomically(path, hdr_io_detail::encodeRadianceHdr(image));
}

Status writePfm(const std::filesystem::path& path, const Image& image) {
  return writeFileAtomically(path, hdr_io_detail::encodePfm(image));
}

Status writeImage(const std::filesystem::path& path, const Image& image, const ToneMap& tone) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".exr") return writeExr(path, image);
  if (ext == ".png") return writePng(path, image, tone);
  if (ext == ".hdr" || ext == ".pic") return writeRadianceHdr(path, image);
  if (ext == ".pfm") return writePfm(path, image);
  return Error{"cannot write '" + path.string() + "': unknown extension '" + ext +
               "' (use .exr, .png, .hdr or .pfm)"};
}

}  // namespace relume
