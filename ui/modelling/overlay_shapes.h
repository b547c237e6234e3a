#pragma once
// The modelling overlays as a list of flat screen shapes (no ImGui, so what is drawn is tested
// headless): the calibration lines coloured by axis (X red, Y green, Z blue) with their end
// handles, lines flagged as likely mis-assigned under an orange band, optional extensions towards
// the vanishing points, the solved model as a wireframe in its material colours (edges clipped at
// the near plane, overlay_projection.h), the picks as small handles, the selection highlighted,
// the preview of a placement in progress and a fine cross at the cursor. overlay_draw.h paints
// them into ImGui's background draw list.
#include <vector>

#include <glm/vec2.hpp>

#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/view_camera.h"
#include "ui/modelling/modelling_tools.h"
#include "ui/modelling_document.h"
#include "ui/overlay_shape.h"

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

/// The shapes in drawing order (later ones on top).
std::vector<OverlayShape> buildModellingOverlay(const OverlayInput& in);

/// The colour of calibration lines on `axis`.
uint32_t axisColour(Axis axis, int alpha = 255);

}  // namespace relume
