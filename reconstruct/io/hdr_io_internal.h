#pragma once
// Private to the hdr_io*.cpp files: one decoder and encoder per format, sharing the error
// wording and the dimension check. Decoders take the whole file as bytes (read once by
// readImage) and never allocate pixels before the header's size has passed checkDimensions.
#include <cstdint>
#include <optional>
#include <string>

#include "reconstruct/io/hdr_io.h"

namespace relume::hdr_io_detail {

/// "<file>: <what>", the one wording every read error uses.
Error fileError(const std::string& file, const std::string& what);

/// An Error when width x height is not positive or exceeds `options`; checked before allocating.
std::optional<Error> checkDimensions(const std::string& file, int64_t width, int64_t height,
                                     const ReadOptions& options);

Expected<LoadedImage> decodeExr(const std::string& bytes, const std::string& file,
                                const ReadOptions& options);
Expected<LoadedImage> decodeRadianceHdr(const std::string& bytes, const std::string& file,
                                        const ReadOptions& options);
Expected<LoadedImage> decodePfm(const std::string& bytes, const std::string& file,
                                const ReadOptions& options);
/// PNG and JPEG through OpenCV, decoded from sRGB to linear.
Expected<LoadedImage> decodeLdr(const std::string& bytes, const std::string& file,
                                ImageFormat format, const ReadOptions& options);

/// Whole-file encodings; the public writers add the atomic write.
Expected<std::string> encodeExr(const Image& image, const ScalarImage* alpha, ExrPixelType type,
                                const std::string& file);
std::string encodeRadianceHdr(const Image& image);
std::string encodePfm(const Image& image);
Expected<std::string> encodePng(const Image& image, const ToneMap& tone, const std::string& file);

}  // namespace relume::hdr_io_detail
