#pragma once
// Float images: linear radiance, RGB, row-major, row 0 at the top. No clamping (DESIGN.md 4).
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

namespace relume {

/// A linear float RGB image; pixel (x, y) has its centre at (x + 0.5, y + 0.5), y down.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> pixels;  // width * height, row-major

  Image() = default;
  Image(int w, int h, glm::vec3 fill = glm::vec3(0.0f));

  bool empty() const { return width <= 0 || height <= 0; }
  glm::vec3& at(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
  const glm::vec3& at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
  const float* data() const { return &pixels.data()->x; }
  float* data() { return &pixels.data()->x; }
};

/// A single-channel float image (validity/confidence in [0,1], depth, ...).
struct ScalarImage {
  int width = 0;
  int height = 0;
  std::vector<float> values;

  ScalarImage() = default;
  ScalarImage(int w, int h, float fill = 0.0f);

  bool empty() const { return width <= 0 || height <= 0; }
  float& at(int x, int y) { return values[static_cast<size_t>(y) * width + x]; }
  float at(int x, int y) const { return values[static_cast<size_t>(y) * width + x]; }
};

/// Luminance (Rec. 709 / sRGB primaries) of linear RGB.
inline float luminance(glm::vec3 rgb) {
  return 0.2126f * rgb.r + 0.7152f * rgb.g + 0.0722f * rgb.b;
}

/// Summary statistics of an image's luminance: dynamic range is max/min over pixels with
/// luminance above `floor` (so black pixels do not make it infinite).
struct ImageStats {
  float min_luminance = 0.0f;  // smallest luminance > floor
  float max_luminance = 0.0f;
  float mean_luminance = 0.0f;
  double dynamic_range = 1.0;      // max / min (1 for a constant image)
  double dynamic_range_stops = 0;  // log2 of dynamic_range
  size_t black_pixels = 0;         // luminance <= floor
  /// Robust range: log2 of the 99.9th over the 0.1st percentile of the luminance above floor,
  /// insensitive to a few noisy or ringing pixels (lossy EXR compression) that make the
  /// absolute max/min meaningless.
  double robust_range_stops = 0;
};
ImageStats computeStats(const Image& image, float floor = 1e-6f);

/// The darkest linear value an 8-bit sRGB code resolves to within 10 % (one code step at most a
/// tenth of the value: code 11 of 255, about 0.0033). An 8-bit photograph holds no measurable
/// radiance below it, so its statistics count from here: its range is never reported above what
/// 8 bits can hold (about 8.2 stops), however many codes of 1 its shadows have.
float ldrResolvedFloor();

/// computeStats with the floor an image of that kind resolves: ldrResolvedFloor() for an 8-bit
/// source, 1e-6 otherwise.
ImageStats computeStats(const Image& image, bool low_dynamic_range);

/// Bilinear sample at continuous pixel coordinates (centre of pixel x is x + 0.5); clamps at the
/// borders in y; in x wraps when `wrap_x` (lat-long maps), clamps otherwise.
glm::vec3 sampleBilinear(const Image& image, float px, float py, bool wrap_x);

}  // namespace relume
