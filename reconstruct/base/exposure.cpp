#include "reconstruct/base/exposure.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace relume {

AutoExposure autoExposure(const Image& image, bool latlong) {
  AutoExposure out;
  if (image.empty()) return out;
  // (luminance, weight) of every lit pixel; a lat-long row's weight is its solid angle, cos(lat).
  // At most about 1024 x 512 samples: the key of a large panorama does not need every pixel.
  const int step = std::max(1, (std::max(image.width / 2, image.height) + 511) / 512);
  std::vector<std::pair<float, double>> lit;
  lit.reserve(image.pixels.size() / (static_cast<size_t>(step) * step) + 1);
  double total_weight = 0.0;
  for (int y = 0; y < image.height; y += step) {
    const double lat = std::numbers::pi * (0.5 - (y + 0.5) / image.height);
    const double weight = latlong ? std::cos(lat) : 1.0;
    for (int x = 0; x < image.width; x += step) {
      const float l = luminance(image.at(x, y));
      total_weight += weight;
      if (std::isfinite(l) && l > 0.0f) lit.emplace_back(l, weight);
    }
  }
  if (lit.empty() || total_weight <= 0.0) return out;
  std::sort(lit.begin(), lit.end());
  double lit_weight = 0.0;
  for (const auto& [l, w] : lit) lit_weight += w;
  // The log-average between the 1st and the 99th weighted percentile.
  double below = 0.0, log_sum = 0.0, used = 0.0;
  for (const auto& [l, w] : lit) {
    const double centre = (below + 0.5 * w) / lit_weight;
    below += w;
    if (centre < 0.01 || centre > 0.99) continue;
    log_sum += w * std::log(static_cast<double>(l));
    used += w;
  }
  if (used <= 0.0) {  // fewer pixels than percentiles: all of them
    for (const auto& [l, w] : lit) log_sum += w * std::log(static_cast<double>(l));
    used = lit_weight;
  }
  out.key = std::exp(log_sum / used);
  out.exposure_stops =
      static_cast<float>(std::clamp(std::log2(kMiddleGrey / out.key), -24.0, 24.0));
  const double white = 1.0 / std::exp2(static_cast<double>(out.exposure_stops));
  double clipped = 0.0;
  for (const auto& [l, w] : lit) {
    if (l > white) clipped += w;
  }
  out.clipped_fraction = clipped / total_weight;
  return out;
}

}  // namespace relume
