#pragma once
// Automatic exposure, as HDR viewers choose it: the image's key (the log-average luminance,
// Reinhard et al. 2002) brought to middle grey. Views and the window start at it; the user's
// exposure overrides it.
#include "reconstruct/base/image.h"

namespace relume {

/// Middle grey: the display value the key is brought to.
inline constexpr double kMiddleGrey = 0.18;

struct AutoExposure {
  float exposure_stops = 0.0f;  // log2(kMiddleGrey / key), clamped to [-24, 24]
  double key = 0.0;             // the log-average luminance it was computed from (0: no light)
  /// The fraction (solid-angle weighted for a lat-long map) of the image brighter than white at
  /// that exposure: what is clipped on display.
  double clipped_fraction = 0.0;
};

/// The exposure that maps the key of `image` to kMiddleGrey. The key is the log-average of the
/// luminance of the pixels between the 1st and the 99th percentile (lamps, windows and black
/// borders do not move it); rows of a lat-long map (`latlong`) are weighted by their solid
/// angle. An image without light gets exposure 0.
AutoExposure autoExposure(const Image& image, bool latlong = false);

}  // namespace relume
