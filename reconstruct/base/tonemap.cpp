#include "reconstruct/base/tonemap.h"

#include <algorithm>
#include <cmath>

namespace relume {

float toneMapChannel(float linear, const ToneMap& tone) {
  if (!std::isfinite(linear)) linear = linear > 0.0f ? 1.0f : 0.0f;
  const float x = std::max(0.0f, linear * std::exp2(tone.exposure_stops));
  float encoded;
  if (tone.srgb) {
    encoded = x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
  } else {
    encoded = std::pow(x, 1.0f / std::max(tone.gamma, 1e-3f));
  }
  return std::clamp(encoded, 0.0f, 1.0f);
}

glm::vec3 toneMap(glm::vec3 linear, const ToneMap& tone) {
  return glm::vec3(toneMapChannel(linear.r, tone), toneMapChannel(linear.g, tone),
                   toneMapChannel(linear.b, tone));
}

uint8_t toneMapToByte(float linear, const ToneMap& tone) {
  return static_cast<uint8_t>(std::lround(toneMapChannel(linear, tone) * 255.0f));
}

float srgbToLinear(float encoded) {
  return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

}  // namespace relume
