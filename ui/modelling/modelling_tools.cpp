#include "ui/modelling/modelling_tools.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/geometric.hpp>

#include "ui/modelling/modelling_geometry.h"
#include "ui/overlay_projection.h"

namespace relume {

const char* toolName(Tool tool) {
  constexpr const char* kNames[] = {"Navigate",  "Line", "Wall",  "Ceiling",
                                    "Rectangle", "Box",  "Scale", "Select"};
  return kNames[static_cast<int>(tool)];
}

const char* toolKey(Tool tool) {
  constexpr const char* kKeys[] = {"N", "L", "W", "C", "T", "B", "M", "S"};
  return kKeys[static_cast<int>(tool)];
}

const char* toolHelp(Tool tool) {
  constexpr const char* kHelp[] = {
      "Left-drag turns the view, the wheel zooms. In every tool the right or middle button "
      "turns the view too.",
      "Left-drag along a straight edge of the room to draw a calibration line on the current "
      "axis (X, Y, Z keys); drag an end to move it. Two lines on each of two axes calibrate.",
      "Two clicks along the edge where a wall meets the floor: the wall stands on that edge.",
      "A click on a wall's top edge: the ceiling's height (and the ceiling, the first time).",
      "Two clicks on diagonal corners of a flat thing on a wall, the floor, the ceiling or a "
      "box top (a window, a picture, a rug).",
      "Two clicks on diagonal base corners on the floor (or a box top), then one for the "
      "height: a bed, a table, a cupboard. Snaps onto nearby walls.",
      "Two clicks on floor points a known distance apart (typed in the Scale section): the "
      "room's size in metres.",
      "A click on a primitive selects it (edit it in the panel, Delete removes it); drag a "
      "handle of the selected one to move that pick."};
  return kHelp[static_cast<int>(tool)];
}

Selection validSelection(Selection selection, const ModelState& model) {
  if (selection.line_id >= 0 && findLine(model, selection.line_id) < 0) selection.line_id = -1;
  if (selection.primitive_id >= 0 && findPrimitive(model, selection.primitive_id) < 0) {
    selection.primitive_id = -1;
  }
  return selection;
}

std::vector<InputEvent> viewEvents(const std::vector<InputEvent>& events, Tool tool) {
  return viewEvents(events, /*left_button_is_tools=*/tool != Tool::kNavigate);
}

namespace {

// Per-frame context shared by the handlers.
struct Context {
  int width, height;
  const ViewCamera& camera;
  const RoomSolution* solution;
  ToolOptions& options;
  ToolState& state;
  Selection& selection;
  ModelState& model;
  ToolFrame& out;

  glm::dvec3 dirAt(glm::vec2 pixel) const {
    // Unit in double precision, whatever the float ray's rounding.
    return glm::normalize(glm::dvec3(camera.rayDirection(pixel, width, height)));
  }
  std::optional<glm::vec2> pixelOf(const glm::dvec3& dir) const {
    glm::vec2 p;
    if (!camera.project(glm::vec3(dir), width, height, &p)) return std::nullopt;
    return p;
  }
  void say(std::string text, bool error = false) {
    out.message = std::move(text);
    out.message_is_error = error;
  }
  glm::dvec3 toProbe(const glm::dvec3& world) const {
    return probeFromWorldPoint(solution->world_from_probe, probeCentre(*solution), world);
  }
  void resetPlacement() {
    state.clicks.clear();
    state.support.reset();
    state.drawing_line = false;
    state.drag = ToolState::Drag::kNone;
  }
  bool needSolution() {
    if (solution) return true;
    say(std::string(toolName(options.tool)) +
            " needs a solved calibration: draw two or more lines on each of two axes first",
        true);
    return false;
  }
};

// The line end handle nearest `pixel` within the handle radius: (line id, end).
std::optional<std::pair<int, int>> lineEndAt(const Context& c, glm::vec2 pixel) {
  float best = kHandleRadiusPx;
  std::optional<std::pair<int, int>> found;
  for (const ModelLine& line : c.model.lines) {
    for (int end = 0; end < 2; ++end) {
      const std::optional<glm::vec2> p = c.pixelOf(end == 0 ? line.a : line.b);
      if (!p) continue;
      const float d = glm::length(*p - pixel);
      if (d <= best) best = d, found = std::make_pair(line.id, end);
    }
  }
  return found;
}

// The line whose drawn segment passes nearest `pixel`, within kEdgePickPx.
int lineAt(const Context& c, glm::vec2 pixel) {
  float best = kEdgePickPx;
  int found = -1;
  for (const ModelLine& line : c.model.lines) {
    const std::optional<ScreenSegment> s =
        projectEdge(c.camera, c.width, c.height, line.a, line.b, 1e-3, 0.5f);
    if (!s) continue;
    const float d = distanceToSegment(pixel, *s);
    if (d <= best) best = d, found = line.id;
  }
  return found;
}

// The primitive under `pixel`: the nearest wireframe edge within kEdgePickPx, else the first
// face the ray meets.
int primitiveAt(const Context& c, glm::vec2 pixel) {
  if (!c.solution) return -1;
  float best = kEdgePickPx;
  int found = -1;
  for (const SolvedPrimitive& p : c.solution->primitives) {
    for (const Edge3& e : primitiveEdges(*c.solution, p)) {
      const std::optional<ScreenSegment> s = projectEdge(
          c.camera, c.width, c.height, c.toProbe(e.first), c.toProbe(e.second), 0.01, 0.5f);
      if (!s) continue;
      const float d = distanceToSegment(pixel, *s);
      // Inner edges win ties with the room shell they lie against.
      const bool shell = p.kind == PrimitiveKind::kWall || p.kind == PrimitiveKind::kFloor ||
                         p.kind == PrimitiveKind::kCeiling;
      if (d < best || (d <= best + 1.0f && found >= 0 && !shell)) best = d, found = p.id;
    }
  }
  if (found >= 0) return found;
  const std::optional<SurfaceHit> hit = firstSurfaceHit(*c.solution, c.dirAt(pixel), true);
  return hit ? hit->primitive_id : -1;
}

// The pick handle of the selected primitive nearest `pixel`.
std::optional<int> pickHandleAt(const Context& c, glm::vec2 pixel) {
  const int index = findPrimitive(c.model, c.selection.primitive_id);
  if (index < 0) return std::nullopt;
  const Primitive& p = c.model.primitives[index];
  float best = kHandleRadiusPx;
  std::optional<int> found;
  for (size_t k = 0; k < p.picks.size(); ++k) {
    const std::optional<glm::vec2> at = c.pixelOf(p.picks[k].dir);
    if (!at) continue;
    const float d = glm::length(*at - pixel);
    if (d <= best) best = d, found = static_cast<int>(k);
  }
  return found;
}

std::optional<glm::dvec3> floorPoint(const Context& c, const glm::dvec3& dir) {
  Expected<glm::dvec3> p = pointOnSupport(*c.solution, SupportRef{}, dir);
  if (!p) return std::nullopt;
  return p.value();
}

// ---- placements -----------------------------------------------------------------------------

// The floor (z = 0 by the world frame's definition) has no picks, so no tool places it: it comes
// with the first primitive that stands on it or meets it, in the same undo step, so a room
// modelled in the window has a floor face in its mesh. It goes first in the list, as in a
// project written by hand. Returns " and the floor" when it added it.
std::string ensureFloor(Context& c) {
  if (findPrimitiveOfKind(c.model, PrimitiveKind::kFloor) >= 0) return "";
  Primitive floor;
  floor.id = nextPrimitiveId(c.model);
  floor.kind = PrimitiveKind::kFloor;
  floor.material = defaultMaterialFor(c.model, floor.kind, floor.support);
  c.model.primitives.insert(c.model.primitives.begin(), floor);
  return " and the floor";
}

void clickWall(Context& c, const glm::dvec3& dir) {
  if (!c.needSolution()) return;
  const std::optional<glm::dvec3> p = floorPoint(c, dir);
  if (!p) {
    c.say("Wall: click where the wall meets the floor (this point is not on the floor)", true);
    return;
  }
  c.state.clicks.push_back(dir);
  if (c.state.clicks.size() < 2) {
    c.say("Wall: click a second point along the same floor-wall edge");
    return;
  }
  const std::optional<glm::dvec3> p0 = floorPoint(c, c.state.clicks[0]);
  const glm::dvec3 d = *p - p0.value_or(*p);
  if (glm::length(glm::dvec2(d)) < 1e-3) {
    c.state.clicks.pop_back();
    c.say("Wall: the two points coincide; click further along the edge", true);
    return;
  }
  // An edge running along X bounds the plane y = const.
  Primitive wall;
  wall.id = nextPrimitiveId(c.model);
  wall.kind = PrimitiveKind::kWall;
  wall.wall_axis = std::abs(d.x) >= std::abs(d.y) ? Axis::kY : Axis::kX;
  wall.material = defaultMaterialFor(c.model, wall.kind, wall.support);
  for (const glm::dvec3& pick : c.state.clicks) {
    wall.picks.push_back({pick, PickRole::kFloorEdge, 0});
  }
  c.model.primitives.push_back(wall);
  const std::string floor = ensureFloor(c);
  c.selection = {-1, wall.id};
  c.out.edited = true;
  c.say("added wall " + std::to_string(wall.id) + " (plane " + axisName(wall.wall_axis) +
        " = const)" + floor);
  c.resetPlacement();
}

void clickCeiling(Context& c, const glm::dvec3& dir) {
  if (!c.needSolution()) return;
  const glm::dvec3 origin = probeCentre(*c.solution);
  const glm::dvec3 ray = glm::normalize(c.solution->world_from_probe * dir);
  int wall_id = -1;
  double best = std::numeric_limits<double>::infinity();
  for (const SolvedPrimitive& w : c.solution->primitives) {
    if (w.kind != PrimitiveKind::kWall) continue;
    const int axis = w.wall_axis == Axis::kY ? 1 : 0;
    if (std::abs(ray[axis]) < 1e-9) continue;
    const double t = (w.offset.metres - origin[axis]) / ray[axis];
    if (!(t > 0.0) || t >= best) continue;
    const glm::dvec3 hit = origin + t * ray;
    const int along = 1 - axis;
    const double lo = std::min(w.min[along], w.max[along]);
    const double hi = std::max(w.min[along], w.max[along]);
    const double margin = 0.05 * std::max(hi - lo, 1.0);
    if (hi - lo > 1e-6 && (hit[along] < lo - margin || hit[along] > hi + margin)) continue;
    if (hit.z <= origin.z) continue;  // a wall's top edge is above the probe
    best = t;
    wall_id = w.id;
  }
  const int index = findPrimitive(c.model, wall_id);
  if (index < 0) {
    c.say("Ceiling: click on the top edge of a wall (no wall above the horizon there)", true);
    return;
  }
  c.model.primitives[index].picks.push_back({dir, PickRole::kCeilingEdge, 0});
  std::string text = "ceiling-edge pick on " + primitiveLabel(c.model.primitives[index]);
  if (findPrimitiveOfKind(c.model, PrimitiveKind::kCeiling) < 0) {
    Primitive ceiling;
    ceiling.id = nextPrimitiveId(c.model);
    ceiling.kind = PrimitiveKind::kCeiling;
    ceiling.material = defaultMaterialFor(c.model, ceiling.kind, ceiling.support);
    c.model.primitives.push_back(ceiling);
    text += "; added the ceiling";
  }
  c.out.edited = true;
  c.say(text);
}

void clickRectangle(Context& c, const glm::dvec3& dir) {
  if (!c.needSolution()) return;
  if (c.state.clicks.empty()) {
    const std::optional<SurfaceHit> hit = firstSurfaceHit(*c.solution, dir, false);
    if (!hit || !hit->support) {
      c.say("Rectangle: click on a wall, the floor, the ceiling or a box's top", true);
      return;
    }
    c.state.support = hit->support;
    c.state.clicks.push_back(dir);
    c.say("Rectangle: click the opposite corner");
    return;
  }
  if (!pointOnSupport(*c.solution, *c.state.support, dir)) {
    c.say("Rectangle: the opposite corner must lie on the same surface", true);
    return;
  }
  Primitive r;
  r.id = nextPrimitiveId(c.model);
  r.kind = PrimitiveKind::kRectangle;
  r.support = *c.state.support;
  r.material = defaultMaterialFor(c.model, r.kind, r.support);
  r.picks = {{c.state.clicks[0], PickRole::kCorner, 0}, {dir, PickRole::kCorner, 1}};
  c.model.primitives.push_back(r);
  const std::string floor = r.support.kind == SupportRef::Kind::kFloor ? ensureFloor(c) : "";
  c.selection = {-1, r.id};
  c.out.edited = true;
  c.say("added rectangle " + std::to_string(r.id) + " on the " + supportKindName(r.support.kind) +
        floor);
  c.resetPlacement();
}

// The base corners (world) of the box being placed and the one nearest the probe.
struct BoxBase {
  std::vector<glm::dvec3> corners;
  int nearest = 0;
};
std::optional<BoxBase> boxBase(const Context& c, const glm::dvec3& dir_a, const glm::dvec3& dir_b) {
  Expected<glm::dvec3> a = pointOnSupport(*c.solution, *c.state.support, dir_a);
  Expected<glm::dvec3> b = pointOnSupport(*c.solution, *c.state.support, dir_b);
  if (!a || !b) return std::nullopt;
  BoxBase base;
  base.corners = rectangleCorners(*a, *b, 2);
  const glm::dvec2 foot(probeCentre(*c.solution));
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const double d = glm::length(glm::dvec2(base.corners[k]) - foot);
    if (d < best) best = d, base.nearest = k;
  }
  return base;
}

std::optional<double> boxHeight(const Context& c, const BoxBase& base, const glm::dvec3& dir) {
  Expected<glm::dvec3> top = pointAboveBase(*c.solution, base.corners[base.nearest], dir);
  if (!top) return std::nullopt;
  return top->z - base.corners[base.nearest].z;
}

std::vector<WallSnap> snapsFor(const Context& c, const BoxBase& base) {
  std::vector<WallSnap> snaps;
  if (!c.options.snap_to_walls) return snaps;
  glm::dvec3 lo = base.corners[0], hi = base.corners[0];
  for (const glm::dvec3& p : base.corners) lo = glm::min(lo, p), hi = glm::max(hi, p);
  for (int axis = 0; axis < 2; ++axis) {
    int best_id = -1;
    double best = c.options.snap_distance_m;
    for (const SolvedPrimitive& w : c.solution->primitives) {
      if (w.kind != PrimitiveKind::kWall || (w.wall_axis == Axis::kY ? 1 : 0) != axis) continue;
      const double d =
          std::min(std::abs(lo[axis] - w.offset.metres), std::abs(hi[axis] - w.offset.metres));
      if (d <= best) best = d, best_id = w.id;
    }
    if (best_id >= 0) snaps.push_back({best_id});
  }
  return snaps;
}

void clickBox(Context& c, const glm::dvec3& dir) {
  if (!c.needSolution()) return;
  if (c.state.clicks.empty()) {
    const std::optional<SurfaceHit> hit = firstSurfaceHit(*c.solution, dir, false);
    if (!hit || !hit->support ||
        (hit->support->kind != SupportRef::Kind::kFloor &&
         hit->support->kind != SupportRef::Kind::kBoxTop)) {
      c.say("Box: click a base corner on the floor or on a box's top", true);
      return;
    }
    c.state.support = hit->support;
    c.state.clicks.push_back(dir);
    c.say("Box: click the opposite base corner");
    return;
  }
  if (c.state.clicks.size() == 1) {
    if (!pointOnSupport(*c.solution, *c.state.support, dir)) {
      c.say("Box: the opposite base corner must lie on the same support", true);
      return;
    }
    c.state.clicks.push_back(dir);
    c.say("Box: click the top above the nearer base corner");
    return;
  }
  const std::optional<BoxBase> base = boxBase(c, c.state.clicks[0], c.state.clicks[1]);
  const std::optional<double> height = base ? boxHeight(c, *base, dir) : std::nullopt;
  if (!height || *height < 0.01) {
    c.say("Box: click above the base corner (the height must be positive)", true);
    return;
  }
  Primitive box;
  box.id = nextPrimitiveId(c.model);
  box.kind = PrimitiveKind::kBox;
  box.support = *c.state.support;
  box.material = defaultMaterialFor(c.model, box.kind, box.support);
  box.picks = {{c.state.clicks[0], PickRole::kCorner, 0},
               {c.state.clicks[1], PickRole::kCorner, 1},
               {dir, PickRole::kTop, base->nearest}};
  box.snaps = snapsFor(c, *base);
  c.model.primitives.push_back(box);
  const std::string floor = box.support.kind == SupportRef::Kind::kFloor ? ensureFloor(c) : "";
  c.selection = {-1, box.id};
  c.out.edited = true;
  char text[200];
  std::snprintf(text, sizeof text, "added box %d (height %.2f m%s)%s", box.id, *height,
                box.snaps.empty() ? "" : ", snapped to walls", floor.c_str());
  c.say(text);
  c.resetPlacement();
}

void clickScale(Context& c, const glm::dvec3& dir) {
  if (c.solution && !floorPoint(c, dir)) {
    c.say("Scale: click points on the floor", true);
    return;
  }
  c.state.clicks.push_back(dir);
  if (c.state.clicks.size() < 2) {
    c.say("Scale: click the second floor point");
    return;
  }
  KnownDistance scale;
  scale.kind = ScaleKind::kTwoPoints;
  scale.metres = std::max(c.options.scale_metres, 1e-3);
  scale.pick_a = c.state.clicks[0];
  scale.pick_b = c.state.clicks[1];
  c.model.scale = scale;
  c.out.edited = true;
  char text[128];
  std::snprintf(text, sizeof text, "scale: the two floor points are %.3f m apart", scale.metres);
  c.say(text);
  c.resetPlacement();
}

void click(Context& c, glm::vec2 pixel) {
  const glm::dvec3 dir = c.dirAt(pixel);
  switch (c.options.tool) {
    case Tool::kWall:
      clickWall(c, dir);
      break;
    case Tool::kCeiling:
      clickCeiling(c, dir);
      break;
    case Tool::kRectangle:
      clickRectangle(c, dir);
      break;
    case Tool::kBox:
      clickBox(c, dir);
      break;
    case Tool::kScale:
      clickScale(c, dir);
      break;
    default:
      break;
  }
}

// ---- the mouse ------------------------------------------------------------------------------

void press(Context& c, glm::vec2 pixel) {
  ToolState& s = c.state;
  s.press_pixel = pixel;
  switch (c.options.tool) {
    case Tool::kLine:
      if (const std::optional<std::pair<int, int>> end = lineEndAt(c, pixel)) {
        s.drag = ToolState::Drag::kLineEnd;
        s.drag_id = end->first;
        s.drag_index = end->second;
        ++s.gesture;
        c.selection = {end->first, -1};
      } else {
        s.drawing_line = true;
        s.clicks = {c.dirAt(pixel)};
      }
      break;
    case Tool::kSelect:
      if (const std::optional<int> pick = pickHandleAt(c, pixel)) {
        s.drag = ToolState::Drag::kPick;
        s.drag_id = c.selection.primitive_id;
        s.drag_index = *pick;
        ++s.gesture;
      } else if (const int line = lineAt(c, pixel); line >= 0) {
        c.selection = {line, -1};
      } else {
        c.selection = {-1, primitiveAt(c, pixel)};
        if (c.selection.primitive_id >= 0) {
          const int index = findPrimitive(c.model, c.selection.primitive_id);
          if (index >= 0) c.say("selected " + primitiveLabel(c.model.primitives[index]));
        }
      }
      break;
    case Tool::kNavigate:
      break;
    default:
      click(c, pixel);
      break;
  }
}

void move(Context& c, glm::vec2 pixel) {
  ToolState& s = c.state;
  if (s.drag == ToolState::Drag::kLineEnd) {
    const int index = findLine(c.model, s.drag_id);
    if (index < 0) return;
    ModelLine& line = c.model.lines[index];
    (s.drag_index == 0 ? line.a : line.b) = c.dirAt(pixel);
    c.out.edited = true;
    c.out.merge_key = "line-end-" + std::to_string(s.gesture);
  } else if (s.drag == ToolState::Drag::kPick) {
    const int index = findPrimitive(c.model, s.drag_id);
    if (index < 0 || s.drag_index >= static_cast<int>(c.model.primitives[index].picks.size())) {
      return;
    }
    c.model.primitives[index].picks[s.drag_index].dir = c.dirAt(pixel);
    c.out.edited = true;
    c.out.merge_key = "move-pick-" + std::to_string(s.gesture);
  }
}

void release(Context& c, glm::vec2 pixel) {
  ToolState& s = c.state;
  if (s.drawing_line) {
    s.drawing_line = false;
    if (glm::length(pixel - s.press_pixel) < kMinLinePx) {
      // A click: select the line under it (or nothing).
      c.selection = {lineAt(c, pixel), -1};
    } else {
      ModelLine line;
      line.id = nextLineId(c.model);
      line.axis = c.options.line_axis;
      line.a = s.clicks[0];
      line.b = c.dirAt(pixel);
      c.model.lines.push_back(line);
      c.selection = {line.id, -1};
      c.out.edited = true;
      c.say("added line " + std::to_string(line.id) + " (" + axisName(line.axis) + ")");
    }
    s.clicks.clear();
  }
  s.drag = ToolState::Drag::kNone;
}

// ---- keys -----------------------------------------------------------------------------------

void key(Context& c, const InputEvent& e) {
  if (e.action != GLFW_PRESS) return;
  if ((e.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) != 0) return;
  constexpr int kToolKeys[kToolCount] = {GLFW_KEY_N, GLFW_KEY_L, GLFW_KEY_W, GLFW_KEY_C,
                                         GLFW_KEY_T, GLFW_KEY_B, GLFW_KEY_M, GLFW_KEY_S};
  for (int t = 0; t < kToolCount; ++t) {
    if (e.key == kToolKeys[t]) {
      c.options.tool = static_cast<Tool>(t);
      return;
    }
  }
  switch (e.key) {
    case GLFW_KEY_X:
    case GLFW_KEY_Y:
    case GLFW_KEY_Z: {
      const Axis axis =
          e.key == GLFW_KEY_X ? Axis::kX : (e.key == GLFW_KEY_Y ? Axis::kY : Axis::kZ);
      c.options.line_axis = axis;
      // Shift reassigns the selected line; a plain key only picks the axis of the next lines,
      // so choosing the axis for the next line never changes the one just drawn.
      const int index = findLine(c.model, c.selection.line_id);
      if ((e.mods & GLFW_MOD_SHIFT) != 0 && index >= 0 && c.model.lines[index].axis != axis) {
        c.model.lines[index].axis = axis;
        c.out.edited = true;
        c.say("line " + std::to_string(c.selection.line_id) + " is now on axis " + axisName(axis));
      }
      break;
    }
    case GLFW_KEY_V:
      c.options.show_vanishing = !c.options.show_vanishing;
      break;
    case GLFW_KEY_ESCAPE:
      if (!c.state.clicks.empty() || c.state.drawing_line) {
        c.resetPlacement();
        c.say(std::string(toolName(c.options.tool)) + ": placement cancelled");
      } else {
        c.selection = {};
      }
      break;
    case GLFW_KEY_DELETE:
    case GLFW_KEY_BACKSPACE:
      if (c.selection.line_id >= 0 && deleteLine(c.model, c.selection.line_id)) {
        c.say("deleted line " + std::to_string(c.selection.line_id));
        c.selection.line_id = -1;
        c.out.edited = true;
      } else if (c.selection.primitive_id >= 0) {
        const std::string text = deletePrimitive(c.model, c.selection.primitive_id);
        if (!text.empty()) {
          c.say(text);
          c.out.edited = true;
        }
        c.selection.primitive_id = -1;
      }
      break;
    default:
      break;
  }
}

// ---- previews -------------------------------------------------------------------------------

void addRectangle(ToolPreview& preview, const std::vector<glm::dvec3>& c) {
  preview.edges.push_back({c[0], c[3]});
  preview.edges.push_back({c[3], c[1]});
  preview.edges.push_back({c[1], c[2]});
  preview.edges.push_back({c[2], c[0]});
}

void buildPreview(Context& c) {
  ToolState& s = c.state;
  ToolPreview& preview = c.out.preview;
  preview.points = s.clicks;
  if (!s.cursor_known) return;
  const glm::dvec3 cursor = c.dirAt(s.cursor);
  if (s.drawing_line && !s.clicks.empty()) {
    preview.edges.push_back({s.clicks[0], cursor});
    return;
  }
  if (!c.solution || s.clicks.empty()) return;
  const RoomSolution& sol = *c.solution;
  switch (c.options.tool) {
    case Tool::kWall:
    case Tool::kScale: {
      const std::optional<glm::dvec3> a = floorPoint(c, s.clicks[0]);
      const std::optional<glm::dvec3> b = floorPoint(c, cursor);
      if (a && b) preview.edges.push_back({c.toProbe(*a), c.toProbe(*b)});
      break;
    }
    case Tool::kRectangle: {
      Expected<glm::dvec3> a = pointOnSupport(sol, *s.support, s.clicks[0]);
      Expected<glm::dvec3> b = pointOnSupport(sol, *s.support, cursor);
      if (!a || !b) break;
      std::vector<glm::dvec3> corners = rectangleCorners(*a, *b, supportFlatAxis(sol, *s.support));
      for (glm::dvec3& p : corners) p = c.toProbe(p);
      addRectangle(preview, corners);
      break;
    }
    case Tool::kBox: {
      const glm::dvec3 second = s.clicks.size() >= 2 ? s.clicks[1] : cursor;
      const std::optional<BoxBase> base = boxBase(c, s.clicks[0], second);
      if (!base) break;
      std::vector<glm::dvec3> bottom = base->corners;
      for (glm::dvec3& p : bottom) p = c.toProbe(p);
      addRectangle(preview, bottom);
      if (s.clicks.size() < 2) break;
      const std::optional<double> height = boxHeight(c, *base, cursor);
      if (!height || *height <= 0.0) break;
      std::vector<glm::dvec3> top = base->corners;
      for (glm::dvec3& p : top) p = c.toProbe(p + glm::dvec3(0.0, 0.0, *height));
      addRectangle(preview, top);
      for (int k = 0; k < 4; ++k) preview.edges.push_back({bottom[k], top[k]});
      break;
    }
    default:
      break;
  }
}

}  // namespace

ToolFrame handleToolInput(const std::vector<InputEvent>& events, const InputCapture& capture,
                          int width, int height, const ViewCamera& camera,
                          const RoomSolution* solution, ToolOptions& options, ToolState& state,
                          Selection& selection, ModelState& model) {
  ToolFrame out;
  Context c{width, height, camera, solution, options, state, selection, model, out};
  selection = validSelection(selection, model);
  for (const InputEvent& e : events) {
    if (state.tool != options.tool) {
      c.resetPlacement();
      state.tool = options.tool;
    }
    switch (e.kind) {
      case InputEvent::Kind::kKey:
        if (!capture.keyboard_to_ui && !capture.text_input) key(c, e);
        break;
      case InputEvent::Kind::kMouseButton:
        state.cursor = e.cursor;
        state.cursor_known = true;
        if (e.button != GLFW_MOUSE_BUTTON_LEFT) break;
        if (e.action == GLFW_PRESS && !capture.mouse_over_ui) {
          press(c, e.cursor);
        } else if (e.action == GLFW_RELEASE) {
          move(c, e.cursor);
          release(c, e.cursor);
        }
        break;
      case InputEvent::Kind::kCursor:
        state.cursor = e.cursor;
        state.cursor_known = true;
        move(c, e.cursor);
        break;
      default:
        break;
    }
  }
  if (state.tool != options.tool) {
    c.resetPlacement();
    state.tool = options.tool;
  }
  out.gesture_active = state.drag != ToolState::Drag::kNone || state.drawing_line;
  buildPreview(c);
  return out;
}

}  // namespace relume
