#pragma once
// A flat screen shape for the overlays over the photograph (the modelling wireframe, the
// estimate's light outlines): no ImGui, so what is drawn is tested headless.
#include <cstdint>

#include <glm/vec2.hpp>

namespace relume {

/// A colour as ImGui packs it (IM_COL32): red in the low byte, alpha in the high one.
constexpr uint32_t rgba(int r, int g, int b, int a = 255) {
  return static_cast<uint32_t>(r) | (static_cast<uint32_t>(g) << 8) |
         (static_cast<uint32_t>(b) << 16) | (static_cast<uint32_t>(a) << 24);
}

struct OverlayShape {
  enum class Kind { kSegment, kCircle, kDisc };
  Kind kind = Kind::kSegment;
  glm::vec2 a{0.0f}, b{0.0f};  // segment ends; a circle's centre is a
  float radius = 0.0f;
  float thickness = 1.0f;
  uint32_t colour = rgba(255, 255, 255);
  bool cursor = false;  // part of the cursor cross
};

}  // namespace relume
