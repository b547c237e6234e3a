#include "app/cli_output.h"

#include <iomanip>
#include <iostream>
#include <sstream>

#include "reconstruct/base/exposure.h"
#include "reconstruct/base/file_io.h"

namespace relume::cli {

std::string checkOutputPath(const std::string& what, const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".exr" || ext == ".png" || ext == ".hdr" || ext == ".pfm") return {};
  return what + " '" + path.string() + "': unsupported extension '" + ext +
         "' (use .exr, .png, .hdr or .pfm)";
}

std::string elapsedSince(std::chrono::steady_clock::time_point start) {
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream out;
  out << std::fixed << std::setprecision(0) << ms << " ms";
  return out.str();
}

ToneMap toneFor(ToneMap tone, const std::optional<float>& exposure, const Image& image,
                bool latlong, const char* of_what) {
  if (exposure) {
    tone.exposure_stops = *exposure;
    return tone;
  }
  const AutoExposure automatic = autoExposure(image, latlong);
  tone.exposure_stops = automatic.exposure_stops;
  // Formatted on its own stream, so std::cout's precision stays as it was for later lines.
  std::ostringstream out;
  out << "exposure: auto " << std::showpos << std::fixed << std::setprecision(2)
      << automatic.exposure_stops << std::noshowpos << " stops (the key of " << of_what << ", "
      << std::defaultfloat << std::setprecision(3) << automatic.key << ", to middle grey; "
      << std::fixed << std::setprecision(1) << 100.0 * automatic.clipped_fraction
      << " % clipped; --exposure overrides)\n";
  std::cout << out.str();
  return tone;
}

}  // namespace relume::cli
