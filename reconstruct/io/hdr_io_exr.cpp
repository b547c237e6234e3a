// OpenEXR reading and writing through OpenEXR 3.1, from and to memory (readImage reads the
// file once; writeExr adds the atomic write). Every OpenEXR exception becomes an Error.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Iex.h>
#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfCompressionAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfVersion.h>

#include "reconstruct/io/hdr_io_internal.h"

namespace relume::hdr_io_detail {

namespace {

class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(const std::string& bytes, const char* name) : Imf::IStream(name), bytes_(bytes) {}

  bool read(char c[], int n) override {
    if (n < 0 || pos_ > bytes_.size() || static_cast<uint64_t>(n) > bytes_.size() - pos_) {
      throw Iex::InputExc("unexpected end of file at byte " + std::to_string(bytes_.size()));
    }
    std::memcpy(c, bytes_.data() + pos_, static_cast<size_t>(n));
    pos_ += static_cast<uint64_t>(n);
    return pos_ < bytes_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = pos; }

 private:
  const std::string& bytes_;
  uint64_t pos_ = 0;
};

class MemoryOStream : public Imf::OStream {
 public:
  explicit MemoryOStream(const char* name) : Imf::OStream(name) {}

  void write(const char c[], int n) override {
    if (n <= 0) return;
    const size_t end = static_cast<size_t>(pos_) + static_cast<size_t>(n);
    if (end > bytes_.size()) bytes_.resize(end);
    std::memcpy(bytes_.data() + pos_, c, static_cast<size_t>(n));
    pos_ = end;
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
  uint64_t pos_ = 0;
};

int32_t readInt32Le(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return static_cast<int32_t>(v);
}

// What a walk over the headers' attributes found before OpenEXR reads them.
struct HeaderScan {
  std::optional<std::string> error;  // an attribute that claims more bytes than the file has
  int64_t width = 0, height = 0;     // the first header's dataWindow
  bool has_data_window = false;
};

// Walks every header's attributes (OpenEXR's documented layout: name\0 type\0 int32 size,
// value; a multi-part file has headers until an empty one). A header claiming a huge image is
// rejected before OpenEXR allocates its line tables, and an attribute that claims more bytes than
// the file holds before OpenEXR allocates them: it sizes an unknown attribute's buffer from the
// claim, so a 300-byte file could ask for 2 GB (found by fuzzing). Where the walk cannot go on
// (a name without an end), OpenEXR reports the problem itself.
HeaderScan scanExrHeaders(const std::string& bytes) {
  HeaderScan scan;
  if (bytes.size() < 8) return scan;
  const bool multipart = (readInt32Le(bytes, 4) & 0x1000) != 0;
  size_t at = 8;  // magic and version
  for (int part = 0; at < bytes.size(); ++part) {
    if (bytes[at] == '\0') return scan;  // an empty header ends a multi-part file's headers
    while (at < bytes.size()) {
      const size_t name_end = bytes.find('\0', at);
      if (name_end == std::string::npos) return scan;
      if (name_end == at) {  // the end of this header
        ++at;
        break;
      }
      const size_t type_end = bytes.find('\0', name_end + 1);
      if (type_end == std::string::npos || type_end + 5 > bytes.size()) return scan;
      const int32_t size = readInt32Le(bytes, type_end + 1);
      const size_t value = type_end + 5;
      const std::string name = bytes.substr(at, std::min<size_t>(name_end - at, 64));
      if (size < 0 || static_cast<size_t>(size) > bytes.size() - value) {
        scan.error = "header attribute '" + name + "' claims " + std::to_string(size) +
                     " bytes, but only " + std::to_string(bytes.size() - value) + " follow";
        return scan;
      }
      if (part == 0 && name == "dataWindow" && size == 16) {
        const int64_t x_min = readInt32Le(bytes, value), y_min = readInt32Le(bytes, value + 4);
        const int64_t x_max = readInt32Le(bytes, value + 8), y_max = readInt32Le(bytes, value + 12);
        scan.width = x_max - x_min + 1;
        scan.height = y_max - y_min + 1;
        scan.has_data_window = true;
      }
      at = value + static_cast<size_t>(size);
    }
    if (!multipart) return scan;
  }
  return scan;
}

const char* compressionName(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION:
      return "no";
    case Imf::RLE_COMPRESSION:
      return "RLE";
    case Imf::ZIPS_COMPRESSION:
      return "ZIPS";
    case Imf::ZIP_COMPRESSION:
      return "ZIP";
    case Imf::PIZ_COMPRESSION:
      return "PIZ";
    case Imf::PXR24_COMPRESSION:
      return "PXR24";
    case Imf::B44_COMPRESSION:
      return "B44";
    case Imf::B44A_COMPRESSION:
      return "B44A";
    case Imf::DWAA_COMPRESSION:
      return "DWAA";
    case Imf::DWAB_COMPRESSION:
      return "DWAB";
    default:
      return "unknown";
  }
}

const char* pixelTypeName(Imf::PixelType t) {
  switch (t) {
    case Imf::HALF:
      return "half";
    case Imf::FLOAT:
      return "float";
    case Imf::UINT:
      return "uint";
    default:
      return "unknown";
  }
}

Expected<LoadedImage> decodeExrOrThrow(const std::string& bytes, const std::string& file,
                                       const ReadOptions& options) {
  const HeaderScan scan = scanExrHeaders(bytes);
  if (scan.error) return fileError(file, "truncated or corrupt OpenEXR file: " + *scan.error);
  if (scan.has_data_window) {
    if (auto error = checkDimensions(file, scan.width, scan.height, options)) return *error;
  }

  MemoryIStream stream(bytes, file.c_str());
  Imf::InputFile input(stream);
  const Imf::Header& header = input.header();
  const Imath::Box2i dw = header.dataWindow();
  const int64_t width = int64_t(dw.max.x) - dw.min.x + 1;
  const int64_t height = int64_t(dw.max.y) - dw.min.y + 1;
  if (auto error = checkDimensions(file, width, height, options)) return *error;

  const Imf::ChannelList& channels = header.channels();
  const Imf::Channel* r = channels.findChannel("R");
  const Imf::Channel* g = channels.findChannel("G");
  const Imf::Channel* b = channels.findChannel("B");
  const Imf::Channel* a = channels.findChannel("A");
  const Imf::Channel* y = channels.findChannel("Y");
  const bool chroma = channels.findChannel("RY") || channels.findChannel("BY");
  std::string layout;
  std::vector<const Imf::Channel*> used;
  if (r && g && b) {
    layout = a ? "RGBA" : "RGB";
    used = {r, g, b};
  } else if (y) {
    layout = chroma ? "luminance/chroma" : (a ? "YA" : "Y");
    used = {y};
  } else {
    std::string names;
    for (auto it = channels.begin(); it != channels.end(); ++it) {
      names += std::string(names.empty() ? "" : ", ") + it.name();
    }
    return fileError(file, "no R, G, B or Y channels (channels: " +
                               (names.empty() ? std::string("none") : names) + ")");
  }

  // Pixel type words: "half", "float", or "mixed" when R, G and B differ.
  std::string type = pixelTypeName(used[0]->type);
  for (const Imf::Channel* c : used) {
    if (c->type != used[0]->type) type = "mixed";
  }
  std::string details =
      type + " " + layout + ", " + compressionName(header.compression()) + " compression";
  if (header.hasTileDescription()) details += ", tiled";
  if (dw.min.x != 0 || dw.min.y != 0) {
    details +=
        ", data window offset (" + std::to_string(dw.min.x) + ", " + std::to_string(dw.min.y) + ")";
  }

  LoadedImage loaded;
  loaded.details = details;
  loaded.image = Image(static_cast<int>(width), static_cast<int>(height));
  float* base = loaded.image.data();
  const size_t x_stride = sizeof(glm::vec3);
  const size_t y_stride = x_stride * static_cast<size_t>(width);

  if (chroma) {
    // Luminance/chroma files need OpenEXR's RGBA interface for the YC -> RGB conversion.
    stream.seekg(0);
    Imf::RgbaInputFile rgba_input(stream);
    std::vector<Imf::Rgba> rgba(static_cast<size_t>(width) * static_cast<size_t>(height));
    rgba_input.setFrameBuffer(rgba.data() - dw.min.x - int64_t(dw.min.y) * width, 1,
                              static_cast<size_t>(width));
    rgba_input.readPixels(dw.min.y, dw.max.y);
    for (size_t i = 0; i < rgba.size(); ++i) {
      loaded.image.pixels[i] = glm::vec3(float(rgba[i].r), float(rgba[i].g), float(rgba[i].b));
    }
    return loaded;
  }

  for (const Imf::Channel* c : used) {
    if (c->xSampling != 1 || c->ySampling != 1) {
      return fileError(file, "subsampled colour channels are not supported");
    }
  }
  Imf::FrameBuffer frame;
  if (r && g && b) {
    frame.insert("R", Imf::Slice::Make(Imf::FLOAT, base + 0, dw, x_stride, y_stride));
    frame.insert("G", Imf::Slice::Make(Imf::FLOAT, base + 1, dw, x_stride, y_stride));
    frame.insert("B", Imf::Slice::Make(Imf::FLOAT, base + 2, dw, x_stride, y_stride));
  } else {
    frame.insert("Y", Imf::Slice::Make(Imf::FLOAT, base + 0, dw, x_stride, y_stride));
  }
  input.setFrameBuffer(frame);
  input.readPixels(dw.min.y, dw.max.y);
  if (!(r && g && b)) {
    for (glm::vec3& p : loaded.image.pixels) p = glm::vec3(p.x);
  }
  return loaded;
}

}  // namespace

Expected<LoadedImage> decodeExr(const std::string& bytes, const std::string& file,
                                const ReadOptions& options) {
  try {
    return decodeExrOrThrow(bytes, file, options);
  } catch (const std::bad_alloc&) {
    return fileError(file, "out of memory while reading the OpenEXR file");
  } catch (const std::exception& e) {  // Iex::BaseExc derives from std::exception
    return fileError(file, std::string("truncated or corrupt OpenEXR file: ") + e.what());
  } catch (...) {
    return fileError(file, "truncated or corrupt OpenEXR file");
  }
}

Expected<std::string> encodeExr(const Image& image, const ScalarImage* alpha, ExrPixelType type,
                                const std::string& file) {
  RELUME_REQUIRE(
      !image.empty() && image.pixels.size() == size_t(image.width) * size_t(image.height),
      "image is empty or its pixel count does not match its size");
  RELUME_REQUIRE(!alpha || (alpha->width == image.width && alpha->height == image.height &&
                            alpha->values.size() == image.pixels.size()),
                 "alpha image size does not match the colour image");
  const bool half = type == ExrPixelType::kHalf;
  const Imf::PixelType pixel_type = half ? Imf::HALF : Imf::FLOAT;
  const size_t pixel_count = image.pixels.size();

  // OpenEXR converts pixel types when reading but not when writing, so half data is converted
  // here; finite values beyond half's range (65504) are clamped so a bright light stays finite on
  // disk.
  std::vector<Imath::half> half_rgb, half_a;
  if (half) {
    constexpr float kHalfMax = 65504.0f;
    auto toHalf = [&](float v) {
      // Non-finite values stay as they are, for the reader's repair to count.
      return Imath::half(std::isfinite(v) ? std::clamp(v, -kHalfMax, kHalfMax) : v);
    };
    half_rgb.resize(pixel_count * 3);
    const float* rgb = image.data();
    for (size_t i = 0; i < pixel_count * 3; ++i) half_rgb[i] = toHalf(rgb[i]);
    if (alpha) {
      half_a.resize(pixel_count);
      for (size_t i = 0; i < pixel_count; ++i) half_a[i] = toHalf(alpha->values[i]);
    }
  }
  // OpenEXR's Slice takes a non-const pointer for reading and writing alike; it only reads here.
  char* rgb_base = half ? reinterpret_cast<char*>(half_rgb.data())
                        : const_cast<char*>(reinterpret_cast<const char*>(image.data()));
  char* a_base = !alpha ? nullptr
                 : half ? reinterpret_cast<char*>(half_a.data())
                        : const_cast<char*>(reinterpret_cast<const char*>(alpha->values.data()));
  const size_t channel_bytes = half ? sizeof(Imath::half) : sizeof(float);

  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.channels().insert("R", Imf::Channel(pixel_type));
    header.channels().insert("G", Imf::Channel(pixel_type));
    header.channels().insert("B", Imf::Channel(pixel_type));
    if (alpha) header.channels().insert("A", Imf::Channel(pixel_type));

    const size_t x_stride = channel_bytes * 3, y_stride = x_stride * size_t(image.width);
    Imf::FrameBuffer frame;
    frame.insert("R", Imf::Slice(pixel_type, rgb_base, x_stride, y_stride));
    frame.insert("G", Imf::Slice(pixel_type, rgb_base + channel_bytes, x_stride, y_stride));
    frame.insert("B", Imf::Slice(pixel_type, rgb_base + 2 * channel_bytes, x_stride, y_stride));
    if (alpha) {
      frame.insert(
          "A", Imf::Slice(pixel_type, a_base, channel_bytes, channel_bytes * size_t(image.width)));
    }
    MemoryOStream stream(file.c_str());
    {
      Imf::OutputFile output(stream, header);
      output.setFrameBuffer(frame);
      output.writePixels(image.height);
    }  // the destructor writes the line offset table
    return std::move(stream.bytes());
  } catch (const std::exception& e) {
    return Error{"cannot write '" + file + "': OpenEXR: " + e.what()};
  }
}

}  // namespace relume::hdr_io_detail
