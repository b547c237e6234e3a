// PNG and JPEG through OpenCV: decoded from 8/16-bit sRGB to linear float (flagged as low
// dynamic range), and the tone-mapped 8-bit PNG writer. The header's size is checked before
// OpenCV decodes. A JPEG without its end-of-image marker opens with a warning, as other decoders
// do, when its image data is complete; when the data ends inside the image (libjpeg would fill
// the rest with grey and succeed), libjpeg itself is asked, and the file is reported truncated.
#include <algorithm>
#include <array>
#include <csetjmp>
#include <cstdio>
#include <limits>
#include <vector>

#include <jpeglib.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "reconstruct/io/hdr_io_internal.h"

namespace relume::hdr_io_detail {

namespace {

unsigned byteAt(const std::string& bytes, size_t at) {
  return static_cast<unsigned char>(bytes[at]);
}

uint32_t readUint32Be(const std::string& bytes, size_t at) {
  return (uint32_t(byteAt(bytes, at)) << 24) | (uint32_t(byteAt(bytes, at + 1)) << 16) |
         (uint32_t(byteAt(bytes, at + 2)) << 8) | uint32_t(byteAt(bytes, at + 3));
}

// PNG: the IHDR chunk must come first (PNG spec 11.2.2): width and height at bytes 16..23.
std::optional<Error> checkPngHeader(const std::string& bytes, const std::string& file,
                                    const ReadOptions& options) {
  if (bytes.size() < 33) return fileError(file, "truncated PNG file (no complete IHDR chunk)");
  if (bytes.compare(12, 4, "IHDR") != 0)
    return fileError(file, "corrupt PNG file: first chunk is not IHDR");
  return checkDimensions(file, readUint32Be(bytes, 16), readUint32Be(bytes, 20), options);
}

// JPEG: walk the marker segments to the frame header (SOFn) for the size, then to the first
// start-of-scan, and look for an end-of-image marker after it (*has_eoi).
std::optional<Error> checkJpegStructure(const std::string& bytes, const std::string& file,
                                        const ReadOptions& options, bool* has_eoi) {
  size_t at = 2;  // after SOI
  bool have_size = false;
  while (true) {
    while (at < bytes.size() && byteAt(bytes, at) != 0xff) ++at;  // tolerate stray bytes
    while (at < bytes.size() && byteAt(bytes, at) == 0xff) ++at;  // fill bytes
    if (at >= bytes.size()) return fileError(file, "truncated JPEG file (ends inside the header)");
    const unsigned marker = byteAt(bytes, at++);
    if (marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) continue;
    if (marker == 0xd9) return fileError(file, "corrupt JPEG file: end of image before any scan");
    if (at + 2 > bytes.size())
      return fileError(file, "truncated JPEG file (ends inside the header)");
    const size_t length = (size_t(byteAt(bytes, at)) << 8) | byteAt(bytes, at + 1);
    if (length < 2 || at + length > bytes.size()) {
      return fileError(file, "truncated JPEG file (a header segment is cut off)");
    }
    const bool sof =
        marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (sof && length >= 8) {
      const int64_t height = (int64_t(byteAt(bytes, at + 3)) << 8) | byteAt(bytes, at + 4);
      const int64_t width = (int64_t(byteAt(bytes, at + 5)) << 8) | byteAt(bytes, at + 6);
      if (auto error = checkDimensions(file, width, height, options)) return error;
      have_size = true;
    }
    if (marker == 0xda) {  // start of scan: entropy-coded data follows
      if (!have_size) return fileError(file, "corrupt JPEG file: scan before the frame header");
      // Inside entropy-coded data 0xff is always followed by 0x00 or a restart marker, so an
      // 0xff 0xd9 pair after the scan is the end-of-image marker.
      *has_eoi = bytes.find(std::string("\xff\xd9", 2), at + length) != std::string::npos;
      return std::nullopt;
    }
    at += length;
  }
}

// libjpeg's error manager for completeScan: errors jump back, warnings are counted.
struct ScanCheck {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  int data_warnings;  // the entropy-coded data ended early or was corrupt
};

void onJpegError(j_common_ptr info) {
  std::longjmp(reinterpret_cast<ScanCheck*>(info->err)->jump, 1);
}

void onJpegMessage(j_common_ptr info, int level) {
  if (level < 0) ++reinterpret_cast<ScanCheck*>(info->err)->data_warnings;  // a warning
}

// True when libjpeg decodes every scanline of `bytes` (which ends in an end-of-image marker)
// without running out of data or meeting corrupt data; false when the data ends inside the
// image (where libjpeg fills the rest with grey and warns).
bool completeScan(const std::string& bytes) {
  std::vector<JSAMPLE> row;
  jpeg_decompress_struct info{};
  ScanCheck check{};
  info.err = jpeg_std_error(&check.manager);
  check.manager.error_exit = onJpegError;
  check.manager.emit_message = onJpegMessage;
  if (setjmp(check.jump) != 0) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(bytes.data()),
               static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&info, TRUE);
  jpeg_start_decompress(&info);
  row.resize(size_t(info.output_width) * size_t(info.output_components));
  JSAMPROW rows[1] = {row.data()};
  while (info.output_scanline < info.output_height) jpeg_read_scanlines(&info, rows, 1);
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return check.data_warnings == 0;
}

}  // namespace

Expected<LoadedImage> decodeLdr(const std::string& bytes, const std::string& file,
                                ImageFormat format, const ReadOptions& options) {
  const char* name = format == ImageFormat::kPng ? "PNG" : "JPEG";
  bool has_eoi = true;
  const std::optional<Error> header_error =
      format == ImageFormat::kPng ? checkPngHeader(bytes, file, options)
                                  : checkJpegStructure(bytes, file, options, &has_eoi);
  if (header_error) return *header_error;
  // A JPEG without its end marker is decoded with one appended (libjpeg would insert it).
  const std::string completed = has_eoi ? std::string() : bytes + std::string("\xff\xd9", 2);
  const std::string& data = has_eoi ? bytes : completed;

  if (data.size() > size_t(std::numeric_limits<int>::max())) {
    return fileError(file, std::string(name) + " file too large to decode (over 2 GiB)");
  }
  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(data.size()), CV_8U, const_cast<char*>(data.data()));
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const std::exception& e) {
    return fileError(file, std::string("corrupt ") + name + " file: " + e.what());
  }
  if (decoded.empty()) {
    return fileError(
        file, std::string("truncated or corrupt ") + name + " file (OpenCV could not decode it)");
  }
  if (auto error = checkDimensions(file, decoded.cols, decoded.rows, options)) return *error;
  if (!has_eoi && !completeScan(data)) {
    return fileError(file, "truncated JPEG file (its data ends inside the image)");
  }
  const int depth = decoded.depth();
  const int channels = decoded.channels();
  if ((depth != CV_8U && depth != CV_16U) || channels < 1 || channels > 4) {
    return fileError(file, std::string("unsupported ") + name + " pixel layout");
  }

  // sRGB -> linear through a table: one entry per code value.
  const bool sixteen = depth == CV_16U;
  const int codes = sixteen ? 65536 : 256;
  std::vector<float> to_linear(static_cast<size_t>(codes));
  for (int i = 0; i < codes; ++i) to_linear[i] = srgbToLinear(float(i) / float(codes - 1));

  LoadedImage loaded;
  loaded.low_dynamic_range = true;
  loaded.image = Image(decoded.cols, decoded.rows);
  for (int y = 0; y < decoded.rows; ++y) {
    for (int x = 0; x < decoded.cols; ++x) {
      // OpenCV stores colour as BGR(A).
      std::array<int, 4> code{};
      for (int c = 0; c < channels; ++c) {
        code[c] = sixteen ? decoded.ptr<uint16_t>(y)[x * channels + c]
                          : decoded.ptr<uint8_t>(y)[x * channels + c];
      }
      glm::vec3& p = loaded.image.at(x, y);
      if (channels <= 2) {
        p = glm::vec3(to_linear[code[0]]);
      } else {
        p = glm::vec3(to_linear[code[2]], to_linear[code[1]], to_linear[code[0]]);
      }
    }
  }
  static const char* const kLayouts[] = {"", "grey", "grey+alpha", "RGB", "RGBA"};
  loaded.details =
      std::string(sixteen ? "16-bit " : "8-bit ") + kLayouts[channels] + ", sRGB decoded to linear";
  if (!has_eoi) {
    loaded.warnings.push_back("'" + file +
                              "': the JPEG has no end-of-image marker (the file may have been "
                              "cut short; its image data is complete)");
  }
  return loaded;
}

Expected<std::string> encodePng(const Image& image, const ToneMap& tone, const std::string& file) {
  RELUME_REQUIRE(
      !image.empty() && image.pixels.size() == size_t(image.width) * size_t(image.height),
      "image is empty or its pixel count does not match its size");
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    uint8_t* row = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < image.width; ++x) {
      const glm::vec3& p = image.at(x, y);
      row[3 * x + 0] = toneMapToByte(p.b, tone);
      row[3 * x + 1] = toneMapToByte(p.g, tone);
      row[3 * x + 2] = toneMapToByte(p.r, tone);
    }
  }
  std::vector<uint8_t> encoded;
  try {
    if (!cv::imencode(".png", bgr, encoded))
      return Error{"cannot write '" + file + "': PNG encoding failed"};
  } catch (const std::exception& e) {
    return Error{"cannot write '" + file + "': PNG encoding failed: " + e.what()};
  }
  return std::string(encoded.begin(), encoded.end());
}

}  // namespace relume::hdr_io_detail
