#include "reconstruct/base/image.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "reconstruct/base/tonemap.h"

namespace relume {

Image::Image(int w, int h, glm::vec3 fill)
    : width(w), height(h), pixels(static_cast<size_t>(std::max(w, 0)) * std::max(h, 0), fill) {}

ScalarImage::ScalarImage(int w, int h, float fill)
    : width(w), height(h), values(static_cast<size_t>(std::max(w, 0)) * std::max(h, 0), fill) {}

ImageStats computeStats(const Image& image, float floor) {
  ImageStats stats;
  if (image.empty()) return stats;
  double sum = 0.0;
  float lo = INFINITY;
  float hi = 0.0f;
  std::vector<float> lit;
  lit.reserve(image.pixels.size());
  for (const glm::vec3& p : image.pixels) {
    const float y = luminance(p);
    sum += y;
    if (y <= floor) {
      ++stats.black_pixels;
      continue;
    }
    lit.push_back(y);
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  stats.mean_luminance = static_cast<float>(sum / static_cast<double>(image.pixels.size()));
  if (hi > 0.0f) {
    stats.min_luminance = lo;
    stats.max_luminance = hi;
    stats.dynamic_range = static_cast<double>(hi) / lo;
    stats.dynamic_range_stops = std::log2(stats.dynamic_range);
    const size_t last = lit.size() - 1;
    const size_t low_rank = static_cast<size_t>(0.001 * static_cast<double>(last));
    const size_t high_rank = last - low_rank;
    std::nth_element(lit.begin(), lit.begin() + low_rank, lit.end());
    const float p_low = lit[low_rank];
    std::nth_element(lit.begin(), lit.begin() + high_rank, lit.end());
    stats.robust_range_stops = std::log2(static_cast<double>(lit[high_rank]) / p_low);
  }
  return stats;
}

float ldrResolvedFloor() {
  static const float floor = [] {
    for (int code = 1; code < 255; ++code) {
      const float value = srgbToLinear(code / 255.0f);
      const float next = srgbToLinear((code + 1) / 255.0f);
      if (next - value <= 0.1f * value) return value;
    }
    return 1.0f;
  }();
  return floor;
}

ImageStats computeStats(const Image& image, bool low_dynamic_range) {
  return computeStats(image, low_dynamic_range ? ldrResolvedFloor() : 1e-6f);
}

glm::vec3 sampleBilinear(const Image& image, float px, float py, bool wrap_x) {
  const float fx = px - 0.5f;
  const float fy = std::clamp(py - 0.5f, 0.0f, static_cast<float>(image.height - 1));
  const int x0 = static_cast<int>(std::floor(fx));
  const int y0 = static_cast<int>(std::floor(fy));
  const float tx = fx - x0;
  const float ty = fy - y0;
  auto column = [&](int x) {
    if (wrap_x) return ((x % image.width) + image.width) % image.width;
    return std::clamp(x, 0, image.width - 1);
  };
  const int xa = column(x0);
  const int xb = column(x0 + 1);
  const int ya = std::clamp(y0, 0, image.height - 1);
  const int yb = std::clamp(y0 + 1, 0, image.height - 1);
  const glm::vec3 top = image.at(xa, ya) * (1.0f - tx) + image.at(xb, ya) * tx;
  const glm::vec3 bottom = image.at(xa, yb) * (1.0f - tx) + image.at(xb, yb) * tx;
  return top * (1.0f - ty) + bottom * ty;
}

}  // namespace relume
