#pragma once
// Display tone mapping: exposure then sRGB (or a plain gamma). Used only for display and 8-bit
// export (DESIGN.md section 4); the display shader implements the same curve.
#include <cstdint>

#include <glm/vec3.hpp>

namespace relume {

struct ToneMap {
  float exposure_stops = 0.0f;  // radiance is multiplied by 2^exposure_stops
  bool srgb = true;             // sRGB transfer curve; otherwise 1/gamma power
  float gamma = 2.2f;

  bool operator==(const ToneMap&) const = default;
};

/// Display value in [0,1] of one linear channel (clamped after the curve).
float toneMapChannel(float linear, const ToneMap& tone);
glm::vec3 toneMap(glm::vec3 linear, const ToneMap& tone);
/// 8-bit code of one linear channel, rounded.
uint8_t toneMapToByte(float linear, const ToneMap& tone);
/// Inverse of the sRGB transfer curve: code value in [0,1] -> linear.
float srgbToLinear(float encoded);

}  // namespace relume
