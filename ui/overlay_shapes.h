#pragma once
// The modelling overlays as a list of flat screen shapes (no ImGui, so what is drawn is tested
// headless): the calibration lines coloured by axis (X red, Y green, Z blue) with their end
// handles, lines flagged as likely mis-assigned under an orange band, optional extensions towards
// the vanishing points, the solved model as a wireframe in its material colours (edges clipped at
// the near plane, overlay_projection.h), the picks as small handles, the selection highlighted,
// the preview of a placement in progress and a fine cross at the cursor. overlay_draw.h paints
// them into ImGui's background draw list.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/view_camera.h"
#include "ui/modelling_document.h"
#include "ui/modelling_tools.h"

namespace relume {

struct OverlayInput {
  ViewCamera camera;
  int width = 0, height = 0;  // the view, window pixels
  const ModelState* model = nullptr;
  const RoomSolution* solution = nullptr;  // null: no wireframe
  Selection selection;
  const ToolPreview* preview = nullptr;
  const ToolOptions* options = nullptr;
  glm::vec2 cursor{0.0f};
  bool cursor_known = false;
};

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

/// The shapes in drawing order (later ones on top).
std::vector<OverlayShape> buildModellingOverlay(const OverlayInput& in);

/// The colour of calibration lines on `axis`.
uint32_t axisColour(Axis axis, int alpha = 255);

}  // namespace relume
