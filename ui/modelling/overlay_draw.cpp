#include "ui/modelling/overlay_draw.h"

#include <imgui.h>

namespace relume {

int DrawModellingOverlay(ImDrawList* list, const OverlayInput& in) {
  if (!list) return 0;
  const std::vector<OverlayShape> shapes = buildModellingOverlay(in);
  for (const OverlayShape& s : shapes) {
    const ImVec2 a(s.a.x, s.a.y), b(s.b.x, s.b.y);
    switch (s.kind) {
      case OverlayShape::Kind::kSegment:
        list->AddLine(a, b, s.colour, s.thickness);
        break;
      case OverlayShape::Kind::kCircle:
        list->AddCircle(a, s.radius, s.colour, 12, s.thickness);
        break;
      case OverlayShape::Kind::kDisc:
        list->AddCircleFilled(a, s.radius, s.colour, 12);
        break;
    }
  }
  return static_cast<int>(shapes.size());
}

}  // namespace relume
