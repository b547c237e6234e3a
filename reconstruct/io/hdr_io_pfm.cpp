// Portable float map: "PF" (RGB) or "Pf" (grey), width, height, then a scale whose sign gives
// the byte order (negative: little-endian); rows are stored bottom to top.
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "reconstruct/io/hdr_io_internal.h"

namespace relume::hdr_io_detail {

namespace {

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// The next whitespace-delimited token of the header, at most 64 characters.
bool nextToken(const std::string& bytes, size_t* at, std::string* token) {
  while (*at < bytes.size() && isSpace(bytes[*at])) ++*at;
  const size_t start = *at;
  while (*at < bytes.size() && !isSpace(bytes[*at]) && *at - start < 64) ++*at;
  *token = bytes.substr(start, *at - start);
  return !token->empty() && *at < bytes.size();
}

bool parseInt(const std::string& token, int64_t* value) {
  if (token.empty() || token.size() > 18) return false;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
  }
  *value = std::strtoll(token.c_str(), nullptr, 10);
  return true;
}

uint32_t byteSwap(uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

}  // namespace

Expected<LoadedImage> decodePfm(const std::string& bytes, const std::string& file,
                                const ReadOptions& options) {
  const bool colour = bytes[1] == 'F';
  size_t at = 2;
  std::string w_token, h_token, scale_token;
  if (!nextToken(bytes, &at, &w_token) || !nextToken(bytes, &at, &h_token) ||
      !nextToken(bytes, &at, &scale_token)) {
    return fileError(file, "truncated PFM header (expected width, height and scale)");
  }
  int64_t width = 0, height = 0;
  if (!parseInt(w_token, &width) || !parseInt(h_token, &height)) {
    return fileError(file, "corrupt PFM header: bad size '" + w_token + " " + h_token + "'");
  }
  char* end = nullptr;
  const double scale = std::strtod(scale_token.c_str(), &end);
  if (end != scale_token.c_str() + scale_token.size() || !std::isfinite(scale) || scale == 0.0) {
    return fileError(file, "corrupt PFM header: bad scale '" + scale_token + "'");
  }
  if (auto error = checkDimensions(file, width, height, options)) return *error;
  ++at;  // exactly one whitespace character ends the header

  const size_t channels = colour ? 3 : 1;
  const size_t row_bytes = size_t(width) * channels * sizeof(float);
  const size_t available = bytes.size() - std::min(at, bytes.size());
  if (available < row_bytes * size_t(height)) {
    const size_t rows = available / row_bytes;
    return fileError(file, "truncated PFM file: pixel data ends in stored row " +
                               std::to_string(rows) + " of " + std::to_string(height) + " (" +
                               std::to_string(available) + " of " +
                               std::to_string(row_bytes * size_t(height)) + " bytes)");
  }
  const bool file_little = scale < 0.0;
  const bool swap = file_little != (std::endian::native == std::endian::little);

  LoadedImage loaded;
  loaded.image = Image(static_cast<int>(width), static_cast<int>(height));
  for (int64_t stored_row = 0; stored_row < height; ++stored_row) {
    const char* src = bytes.data() + at + size_t(stored_row) * row_bytes;
    const int y = static_cast<int>(height - 1 - stored_row);  // stored bottom to top
    for (int x = 0; x < width; ++x) {
      float v[3];
      for (size_t c = 0; c < channels; ++c) {
        uint32_t bits;
        std::memcpy(&bits, src + (size_t(x) * channels + c) * sizeof(float), sizeof bits);
        if (swap) bits = byteSwap(bits);
        std::memcpy(&v[c], &bits, sizeof bits);
      }
      loaded.image.at(x, y) = colour ? glm::vec3(v[0], v[1], v[2]) : glm::vec3(v[0]);
    }
  }
  loaded.details =
      std::string(colour ? "RGB" : "grey") + ", " + (file_little ? "little-endian" : "big-endian");
  if (std::abs(scale) != 1.0) loaded.details += ", scale " + scale_token + " (not applied)";
  return loaded;
}

std::string encodePfm(const Image& image) {
  RELUME_REQUIRE(
      !image.empty() && image.pixels.size() == size_t(image.width) * size_t(image.height),
      "image is empty or its pixel count does not match its size");
  const bool little = std::endian::native == std::endian::little;
  std::string bytes = "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) +
                      "\n" + (little ? "-1.0" : "1.0") + "\n";
  const size_t header = bytes.size();
  const size_t row_bytes = size_t(image.width) * 3 * sizeof(float);
  bytes.resize(header + row_bytes * size_t(image.height));
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(bytes.data() + header + size_t(image.height - 1 - y) * row_bytes, &image.at(0, y).x,
                row_bytes);
  }
  return bytes;
}

}  // namespace relume::hdr_io_detail
