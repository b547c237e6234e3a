#include "ui/modelling/overlay_shapes.h"

#include <algorithm>

#include <glm/geometric.hpp>

#include "ui/modelling/modelling_geometry.h"
#include "ui/overlay_projection.h"

namespace relume {

uint32_t axisColour(Axis axis, int alpha) {
  switch (axis) {
    case Axis::kX:
      return rgba(235, 64, 52, alpha);
    case Axis::kY:
      return rgba(60, 205, 70, alpha);
    case Axis::kZ:
      return rgba(70, 125, 255, alpha);
  }
  return rgba(255, 255, 255, alpha);
}

namespace {

uint32_t fromColour(const glm::vec3& c, int alpha) {
  auto byte = [](float v) { return static_cast<int>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return rgba(byte(c.r), byte(c.g), byte(c.b), alpha);
}

struct Painter {
  std::vector<OverlayShape>& shapes;
  const OverlayInput& in;

  bool segment(const glm::dvec3& a, const glm::dvec3& b, uint32_t colour, float thickness,
               double near) {
    const std::optional<ScreenSegment> s = projectEdge(in.camera, in.width, in.height, a, b, near);
    if (!s) return false;
    shapes.push_back({OverlayShape::Kind::kSegment, s->a, s->b, 0.0f, thickness, colour});
    return true;
  }
  std::optional<glm::vec2> point(const glm::dvec3& dir) const {
    glm::vec2 p;
    if (!in.camera.project(glm::vec3(dir), in.width, in.height, &p)) return std::nullopt;
    return p;
  }
  void handle(const glm::dvec3& dir, uint32_t colour, float radius, bool filled) {
    const std::optional<glm::vec2> p = point(dir);
    if (!p) return;
    shapes.push_back({filled ? OverlayShape::Kind::kDisc : OverlayShape::Kind::kCircle, *p, *p,
                      radius, 1.5f, colour});
  }
};

void drawWireframe(Painter& paint) {
  const RoomSolution& sol = *paint.in.solution;
  const ModelState& model = *paint.in.model;
  const glm::dvec3 centre = probeCentre(sol);
  for (const SolvedPrimitive& p : sol.primitives) {
    const int index = findPrimitive(model, p.id);
    const bool selected = p.id == paint.in.selection.primitive_id;
    glm::vec3 colour(0.9f);
    if (index >= 0) {
      const int m = model.primitives[index].material;
      if (m >= 0 && m < static_cast<int>(model.materials.size())) {
        colour = model.materials[m].display_colour;
      }
    }
    for (const Edge3& e : primitiveEdges(sol, p)) {
      const glm::dvec3 a = probeFromWorldPoint(sol.world_from_probe, centre, e.first);
      const glm::dvec3 b = probeFromWorldPoint(sol.world_from_probe, centre, e.second);
      if (selected) paint.segment(a, b, rgba(255, 255, 255, 230), 4.0f, 0.01);
      paint.segment(a, b, fromColour(colour, selected ? 255 : 220), selected ? 2.0f : 1.5f, 0.01);
    }
  }
}

void drawLines(Painter& paint) {
  const ModelState& model = *paint.in.model;
  const RoomSolution* sol = paint.in.solution;
  for (size_t i = 0; i < model.lines.size(); ++i) {
    const ModelLine& line = model.lines[i];
    const bool selected = line.id == paint.in.selection.line_id;
    const bool flagged =
        sol && i < sol->calibration.lines.size() && sol->calibration.lines[i].likely_misassigned;
    if (paint.in.options && paint.in.options->show_vanishing && sol) {
      const std::optional<VanishingDirection>& v =
          sol->calibration.axes[static_cast<int>(line.axis)];
      if (v) {
        const glm::dvec3 end = vanishingEnd(line.a, line.b, v->dir_in_probe);
        const glm::dvec3& from = glm::dot(line.b, end) > glm::dot(line.a, end) ? line.b : line.a;
        paint.segment(from, end, axisColour(line.axis, 90), 1.0f, 1e-3);
      }
    }
    if (flagged) paint.segment(line.a, line.b, rgba(255, 150, 0, 200), 7.0f, 1e-3);
    if (selected) paint.segment(line.a, line.b, rgba(255, 255, 255, 220), 5.0f, 1e-3);
    paint.segment(line.a, line.b, axisColour(line.axis), 2.0f, 1e-3);
    const float r = selected ? kHandleRadiusPx * 0.6f : 3.0f;
    paint.handle(line.a, axisColour(line.axis), r, !selected);
    paint.handle(line.b, axisColour(line.axis), r, !selected);
  }
}

void drawPicks(Painter& paint) {
  const ModelState& model = *paint.in.model;
  for (const Primitive& p : model.primitives) {
    const bool selected = p.id == paint.in.selection.primitive_id;
    for (const PrimitivePick& pick : p.picks) {
      if (selected) {
        paint.handle(pick.dir, rgba(255, 255, 255, 255), kHandleRadiusPx, false);
        paint.handle(pick.dir, rgba(255, 230, 80, 255), 2.5f, true);
      } else {
        paint.handle(pick.dir, rgba(255, 230, 80, 200), 2.0f, true);
      }
    }
  }
  if (model.scale && model.scale->kind == ScaleKind::kTwoPoints) {
    paint.segment(model.scale->pick_a, model.scale->pick_b, rgba(255, 255, 255, 160), 1.0f, 1e-3);
    paint.handle(model.scale->pick_a, rgba(255, 255, 255, 230), 4.0f, false);
    paint.handle(model.scale->pick_b, rgba(255, 255, 255, 230), 4.0f, false);
  }
}

void drawPreview(Painter& paint) {
  const ToolPreview& preview = *paint.in.preview;
  for (const auto& [a, b] : preview.edges) {
    paint.segment(a, b, rgba(0, 0, 0, 160), 4.0f, 1e-3);
    paint.segment(a, b, rgba(80, 230, 255, 255), 2.0f, 1e-3);
  }
  for (const glm::dvec3& p : preview.points) {
    paint.handle(p, rgba(80, 230, 255, 255), 4.0f, true);
  }
}

}  // namespace

std::vector<OverlayShape> buildModellingOverlay(const OverlayInput& in) {
  std::vector<OverlayShape> shapes;
  if (in.width <= 0 || in.height <= 0 || !in.model) return shapes;
  Painter paint{shapes, in};
  if (in.solution && (!in.options || in.options->show_wireframe)) drawWireframe(paint);
  drawLines(paint);
  drawPicks(paint);
  if (in.preview) drawPreview(paint);
  if (in.cursor_known && in.options && in.options->tool != Tool::kNavigate) {
    // A fine cross at the cursor: the pick lands at its centre.
    const glm::vec2 c = in.cursor;
    const uint32_t colour = rgba(255, 255, 255, 200);
    for (const glm::vec2 d :
         {glm::vec2(1, 0), glm::vec2(-1, 0), glm::vec2(0, 1), glm::vec2(0, -1)}) {
      shapes.push_back(
          {OverlayShape::Kind::kSegment, c + 3.0f * d, c + 12.0f * d, 0.0f, 1.0f, colour, true});
    }
  }
  return shapes;
}

}  // namespace relume
