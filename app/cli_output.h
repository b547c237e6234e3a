#pragma once
// What the subcommands that write images share: the output's extension check, the tone of an
// 8-bit output (automatic exposure said on stdout), and elapsed times formatted apart from
// std::cout's flags.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

#include "reconstruct/base/image.h"
#include "reconstruct/base/tonemap.h"

namespace relume::cli {

/// Empty when writeImage can write `path` (.exr, .png, .hdr, .pfm), else the usage error naming
/// `what` ("OUT", "--confidence").
std::string checkOutputPath(const std::string& what, const std::filesystem::path& path);

/// "123 ms" since `start`.
std::string elapsedSince(std::chrono::steady_clock::time_point start);

/// The tone of an 8-bit output: `exposure` when given, else the automatic exposure of `image`
/// (autoExposure; a lat-long map weighted by solid angle), said on stdout naming `of_what`.
ToneMap toneFor(ToneMap tone, const std::optional<float>& exposure, const Image& image,
                bool latlong, const char* of_what);

}  // namespace relume::cli
