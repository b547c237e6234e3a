#pragma once
// Paints the modelling overlays (overlay_shapes.h) into an ImGui draw list: the thin view.
#include "ui/modelling/overlay_shapes.h"

struct ImDrawList;

namespace relume {

/// Draws the overlays into `list` (the background list: over the photograph, under the panels);
/// returns the number of shapes drawn.
int DrawModellingOverlay(ImDrawList* list, const OverlayInput& in);

}  // namespace relume
