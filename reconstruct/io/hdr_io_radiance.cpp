// Radiance .hdr (RGBE) reader and writer, after Ward's "Real Pixels" (Graphics Gems II) and
// Radiance's color.c: a text header ending in a blank line, a resolution line giving the scan
// order, then scanlines stored flat, with old-style run lengths, or new-style per-channel RLE.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "reconstruct/io/hdr_io_internal.h"

namespace relume::hdr_io_detail {

namespace {

using Rgbe = std::array<uint8_t, 4>;

constexpr size_t kMaxHeaderBytes = 1 << 16;

glm::vec3 rgbeToFloat(const Rgbe& p) {
  if (p[3] == 0) return glm::vec3(0.0f);
  // Radiance's colr_color: the stored mantissa was truncated, so reconstruct at the bin centre.
  const float f = std::ldexp(1.0f, int(p[3]) - (128 + 8));
  return glm::vec3((p[0] + 0.5f) * f, (p[1] + 0.5f) * f, (p[2] + 0.5f) * f);
}

Rgbe floatToRgbe(glm::vec3 c) {
  for (int i = 0; i < 3; ++i) {
    if (!(c[i] > 0.0f)) c[i] = 0.0f;  // RGBE holds no negatives; NaN -> 0
    if (std::isinf(c[i])) c[i] = std::numeric_limits<float>::max();
  }
  const float v = std::max(c.r, std::max(c.g, c.b));
  if (v < 1e-32f) return {0, 0, 0, 0};
  int e = 0;
  const double m = std::frexp(double(v), &e) * 256.0 / double(v);
  if (e + 128 > 255) return {255, 255, 255, 255};
  if (e + 128 < 1) return {0, 0, 0, 0};
  return {uint8_t(std::min(255.0, c.r * m)), uint8_t(std::min(255.0, c.g * m)),
          uint8_t(std::min(255.0, c.b * m)), uint8_t(e + 128)};
}

// XYZ (CIE 1931) to linear sRGB / Rec. 709 primaries, D65 white.
glm::vec3 xyzToRgb(glm::vec3 xyz) {
  return glm::vec3(3.2404542f * xyz.x - 1.5371385f * xyz.y - 0.4985314f * xyz.z,
                   -0.9692660f * xyz.x + 1.8760108f * xyz.y + 0.0415560f * xyz.z,
                   0.0556434f * xyz.x - 0.2040259f * xyz.y + 1.0572252f * xyz.z);
}

struct Axis {
  bool is_y = false;
  bool positive = false;
  int64_t size = 0;
};

bool parseAxis(const char* sign_axis, int64_t size, Axis* axis) {
  if ((sign_axis[0] != '+' && sign_axis[0] != '-') ||
      (sign_axis[1] != 'X' && sign_axis[1] != 'Y')) {
    return false;
  }
  axis->positive = sign_axis[0] == '+';
  axis->is_y = sign_axis[1] == 'Y';
  axis->size = size;
  return true;
}

class ByteReader {
 public:
  ByteReader(const std::string& bytes, size_t at) : bytes_(bytes), at_(at) {}
  bool get(uint8_t* value) {
    if (at_ >= bytes_.size()) return false;
    *value = static_cast<uint8_t>(bytes_[at_++]);
    return true;
  }
  bool get4(Rgbe* value) {
    if (bytes_.size() - at_ < 4) return false;
    for (int i = 0; i < 4; ++i) (*value)[i] = static_cast<uint8_t>(bytes_[at_ + i]);
    at_ += 4;
    return true;
  }
  void unget4() { at_ -= 4; }

 private:
  const std::string& bytes_;
  size_t at_;
};

enum class ScanResult { kOk, kTruncated, kCorrupt };

// Old-style scanline (flat pixels; a pixel 1,1,1,n repeats the previous one n << shift times,
// the shift growing by 8 for consecutive repeat pixels).
ScanResult readOldScanline(ByteReader& in, std::vector<Rgbe>& line, bool* used_runs) {
  int shift = 0;
  size_t i = 0;
  while (i < line.size()) {
    Rgbe p;
    if (!in.get4(&p)) return ScanResult::kTruncated;
    if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
      if (i == 0 || shift > 16) return ScanResult::kCorrupt;
      *used_runs = true;
      const size_t count = size_t(p[3]) << shift;
      if (count > line.size() - i) return ScanResult::kCorrupt;
      for (size_t k = 0; k < count; ++k, ++i) line[i] = line[i - 1];
      shift += 8;
    } else {
      line[i++] = p;
      shift = 0;
    }
  }
  return ScanResult::kOk;
}

// One scanline in whichever encoding it uses (Radiance's freadcolrs).
ScanResult readScanline(ByteReader& in, std::vector<Rgbe>& line, bool* used_new_rle,
                        bool* used_old_rle) {
  const size_t length = line.size();
  if (length < 8 || length > 0x7fff) return readOldScanline(in, line, used_old_rle);
  Rgbe start;
  if (!in.get4(&start)) return ScanResult::kTruncated;
  if (start[0] != 2 || start[1] != 2 || (start[2] & 0x80)) {
    in.unget4();
    return readOldScanline(in, line, used_old_rle);
  }
  if ((size_t(start[2]) << 8 | start[3]) != length) return ScanResult::kCorrupt;
  *used_new_rle = true;
  for (int c = 0; c < 4; ++c) {
    size_t i = 0;
    while (i < length) {
      uint8_t count;
      if (!in.get(&count)) return ScanResult::kTruncated;
      if (count > 128) {
        const size_t run = count - 128;
        uint8_t value;
        if (!in.get(&value)) return ScanResult::kTruncated;
        if (run > length - i) return ScanResult::kCorrupt;
        for (size_t k = 0; k < run; ++k) line[i++][c] = value;
      } else {
        if (count == 0 || count > length - i) return ScanResult::kCorrupt;
        for (size_t k = 0; k < count; ++k) {
          if (!in.get(&line[i++][c])) return ScanResult::kTruncated;
        }
      }
    }
  }
  return ScanResult::kOk;
}

// New-style RLE of one channel: runs of 4 or more equal bytes as (128 + n, value), the rest as
// literal blocks of up to 128 (Ward, "Real Pixels").
void writeRleChannel(const std::vector<Rgbe>& line, int c, std::string& out) {
  const size_t n = line.size();
  size_t i = 0;
  while (i < n) {
    // Find the next run of at least 4.
    size_t run_start = i, run_length = 0;
    while (run_start < n) {
      run_length = 1;
      while (run_start + run_length < n && run_length < 127 &&
             line[run_start + run_length][c] == line[run_start][c]) {
        ++run_length;
      }
      if (run_length >= 4) break;
      run_start += run_length;
    }
    if (run_start >= n) run_length = 0;
    while (i < run_start) {  // literals before the run
      const size_t literal = std::min<size_t>(128, run_start - i);
      out.push_back(static_cast<char>(literal));
      for (size_t k = 0; k < literal; ++k) out.push_back(static_cast<char>(line[i + k][c]));
      i += literal;
    }
    if (run_length >= 4) {
      out.push_back(static_cast<char>(128 + run_length));
      out.push_back(static_cast<char>(line[run_start][c]));
      i += run_length;
    }
  }
}

}  // namespace

Expected<LoadedImage> decodeRadianceHdr(const std::string& bytes, const std::string& file,
                                        const ReadOptions& options) {
  // Header: lines up to a blank line.
  size_t at = 0;
  bool xyz = false, have_format = false;
  double exposure = 1.0;
  glm::dvec3 colour_correction(1.0);
  int line_number = 0;
  while (true) {
    const size_t end = bytes.find('\n', at);
    if (end == std::string::npos || end > kMaxHeaderBytes) {
      return fileError(file, "truncated Radiance header (no blank line ending it within " +
                                 std::to_string(std::min(bytes.size(), kMaxHeaderBytes)) +
                                 " bytes)");
    }
    std::string line = bytes.substr(at, end - at);
    at = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;
    if (line_number == 1) continue;  // "#?RADIANCE", "#?RGBE" or another program's name
    if (line.rfind("FORMAT=", 0) == 0) {
      const std::string value = line.substr(7);
      if (value.rfind("32-bit_rle_rgbe", 0) == 0) {
        have_format = true;
      } else if (value.rfind("32-bit_rle_xyze", 0) == 0) {
        have_format = xyz = true;
      } else {
        return fileError(file, "unsupported Radiance FORMAT '" + value + "' (header line " +
                                   std::to_string(line_number) + ")");
      }
    } else if (line.rfind("EXPOSURE=", 0) == 0) {
      char* value_end = nullptr;
      const double e = std::strtod(line.c_str() + 9, &value_end);
      if (value_end == line.c_str() + 9 || !std::isfinite(e) || e <= 0.0) {
        return fileError(file, "bad EXPOSURE value '" + line.substr(9) + "' (header line " +
                                   std::to_string(line_number) + ")");
      }
      exposure *= e;  // pixel values were multiplied by each EXPOSURE in turn
    } else if (line.rfind("COLORCORR=", 0) == 0) {
      double r, g, b;
      if (std::sscanf(line.c_str() + 10, "%lf %lf %lf", &r, &g, &b) != 3 || !(r > 0) || !(g > 0) ||
          !(b > 0) || !std::isfinite(r + g + b)) {
        return fileError(file,
                         "bad COLORCORR value (header line " + std::to_string(line_number) + ")");
      }
      colour_correction *= glm::dvec3(r, g, b);
    }
    // Comments and other variables (PRIMARIES, SOFTWARE, VIEW, ...) do not change the pixels.
  }
  (void)have_format;  // a missing FORMAT line means RGBE, as in Radiance

  // Resolution line: major (scanline) axis first, e.g. "-Y 512 +X 1024".
  const size_t end = bytes.find('\n', at);
  if (end == std::string::npos || end - at > 128) {
    return fileError(file, "truncated Radiance file (no complete resolution line)");
  }
  const std::string resolution = bytes.substr(at, end - at);
  at = end + 1;
  char a1[3] = {}, a2[3] = {};
  long long n1 = 0, n2 = 0;
  int consumed = 0;
  Axis major, minor;
  if (std::sscanf(resolution.c_str(), " %2s %lld %2s %lld %n", a1, &n1, a2, &n2, &consumed) != 4 ||
      consumed != int(resolution.size()) || !parseAxis(a1, n1, &major) ||
      !parseAxis(a2, n2, &minor) || major.is_y == minor.is_y) {
    return fileError(
        file, "bad Radiance resolution line '" + resolution + "' (expected e.g. '-Y 512 +X 1024')");
  }
  const Axis& x_axis = major.is_y ? minor : major;
  const Axis& y_axis = major.is_y ? major : minor;
  if (auto error = checkDimensions(file, x_axis.size, y_axis.size, options)) return *error;
  const int width = static_cast<int>(x_axis.size), height = static_cast<int>(y_axis.size);

  LoadedImage loaded;
  loaded.image = Image(width, height);
  std::vector<Rgbe> line(static_cast<size_t>(minor.size));
  ByteReader in(bytes, at);
  bool new_rle = false, old_rle = false;
  const glm::vec3 scale(1.0 / (exposure * colour_correction));
  for (int64_t s = 0; s < major.size; ++s) {
    const ScanResult result = readScanline(in, line, &new_rle, &old_rle);
    if (result != ScanResult::kOk) {
      return fileError(file, std::string(result == ScanResult::kTruncated
                                             ? "truncated Radiance file: data ends in scanline "
                                             : "corrupt run-length data in scanline ") +
                                 std::to_string(s) + " of " + std::to_string(major.size));
    }
    for (int64_t p = 0; p < minor.size; ++p) {
      // Radiance's y axis points up, so "-Y" (decreasing y) runs from the top row down.
      const int64_t along_x = major.is_y ? p : s, along_y = major.is_y ? s : p;
      const int x = static_cast<int>(x_axis.positive ? along_x : width - 1 - along_x);
      const int y = static_cast<int>(y_axis.positive ? height - 1 - along_y : along_y);
      glm::vec3 c = rgbeToFloat(line[size_t(p)]);
      if (xyz) c = xyzToRgb(c);
      loaded.image.at(x, y) = c * scale;
    }
  }
  loaded.details = std::string(xyz ? "XYZE converted to RGB" : "RGBE") + ", " +
                   (new_rle ? (old_rle ? "RLE and old-style RLE" : "RLE")
                            : (old_rle ? "old-style RLE" : "flat")) +
                   " scanlines, orientation " + resolution;
  if (exposure != 1.0) loaded.details += ", EXPOSURE " + std::to_string(exposure);
  return loaded;
}

std::string encodeRadianceHdr(const Image& image) {
  RELUME_REQUIRE(
      !image.empty() && image.pixels.size() == size_t(image.width) * size_t(image.height),
      "image is empty or its pixel count does not match its size");
  std::string out = "#?RADIANCE\n# written by Relume\nFORMAT=32-bit_rle_rgbe\n\n-Y " +
                    std::to_string(image.height) + " +X " + std::to_string(image.width) + "\n";
  std::vector<Rgbe> line(static_cast<size_t>(image.width));
  const bool rle = image.width >= 8 && image.width <= 0x7fff;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) line[size_t(x)] = floatToRgbe(image.at(x, y));
    if (rle) {
      out.push_back(2);
      out.push_back(2);
      out.push_back(static_cast<char>(image.width >> 8));
      out.push_back(static_cast<char>(image.width & 0xff));
      for (int c = 0; c < 4; ++c) writeRleChannel(line, c, out);
    } else {
      for (const Rgbe& p : line) out.append(reinterpret_cast<const char*>(p.data()), 4);
    }
  }
  return out;
}

}  // namespace relume::hdr_io_detail
