#pragma once
// The modelling tools as state machines over window events (no ImGui, no GL), so each is tested
// by feeding synthetic mouse and key events and checking the edits they make to the model.
//
//   Navigate   left-drag turns the view (view_input.h), as in the plain viewer.
//   Line       left-drag draws a calibration line on the current axis; drag an end handle to
//              move it; a click selects the nearest line.
//   Wall       two clicks along a floor-wall edge (floor_edge picks); the edge's direction on
//              the floor gives the wall's axis.
//   Ceiling    a click on a wall's top edge: a ceiling_edge pick on the wall under the cursor,
//              and the ceiling primitive when there is none yet.
//   Rectangle  two diagonal corner clicks on a support (the first solved surface under the
//              cursor: a wall, the floor, the ceiling or a box's top).
//   Box        two diagonal base corners on the floor or a box's top, then a click for the height
//              above the base corner nearest the probe; optional snapping onto nearby walls.
//   Scale      two floor points a typed distance apart (kTwoPoints); the other kinds are typed.
//   Select     a click on a primitive's edge or face selects it; drag a pick handle of the
//              selected primitive to move that pick.
//
// In every tool the right or middle button drags the view (viewEvents), the scroll wheel
// zooms, Escape cancels a placement (or clears the selection), Delete removes the selected line
// or primitive. Keys (no modifier, outside text fields): N L W C T B M S choose the tool
// (Navigate, Line, Wall, Ceiling, recTangle, Box, Measure/scale, Select); X, Y, Z set the axis
// of the next lines, Shift+X/Y/Z moves the selected line to that axis; V toggles the
// vanishing-point extensions. Picks are always
// probe-frame unit directions (ViewCamera::rayDirection at the cursor).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/view_camera.h"
#include "ui/modelling_document.h"
#include "ui/view/view_input.h"
#include "ui/window_input.h"

namespace relume {

enum class Tool { kNavigate, kLine, kWall, kCeiling, kRectangle, kBox, kScale, kSelect };
inline constexpr int kToolCount = 8;
/// "Navigate", "Line", ...
const char* toolName(Tool tool);
/// The key that selects the tool ("N", "L", ...).
const char* toolKey(Tool tool);
/// What the tool does, in a sentence or two (its tooltip).
const char* toolHelp(Tool tool);

/// The tools' options, edited in the modelling panel (not part of the undoable document).
struct ToolOptions {
  Tool tool = Tool::kNavigate;
  Axis line_axis = Axis::kX;
  bool snap_to_walls = true;
  double snap_distance_m = 0.10;  // a box side this close to a wall snaps onto it
  double scale_metres = 1.0;      // the typed distance of the two-points scale
  bool show_vanishing = false;    // extend each line towards its vanishing point
  bool show_wireframe = true;
};

/// What is selected (not undoable; ids that undo removed are dropped by validSelection).
struct Selection {
  int line_id = -1;
  int primitive_id = -1;
  bool operator==(const Selection&) const = default;
};
/// `selection` without ids that `model` no longer has.
Selection validSelection(Selection selection, const ModelState& model);

/// The preview of a placement in progress, for the overlay: points relative to the probe centre
/// in the probe frame (unit directions or metres; overlay_projection.h draws both).
struct ToolPreview {
  std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;
  std::vector<glm::dvec3> points;  // the picks made so far
};

/// A tool's state between frames: the clicks of a placement, a drag in progress.
struct ToolState {
  Tool tool = Tool::kNavigate;        // the tool this state belongs to (a switch resets it)
  std::vector<glm::dvec3> clicks;     // picks of the placement so far (probe directions)
  std::optional<SupportRef> support;  // rectangle and box: the support of the first click
  bool drawing_line = false;
  enum class Drag { kNone, kLineEnd, kPick };
  Drag drag = Drag::kNone;
  int drag_id = -1;    // line or primitive id
  int drag_index = 0;  // line end (0: a, 1: b) or pick index
  glm::vec2 press_pixel{0.0f};
  glm::vec2 cursor{0.0f};  // last known cursor (window pixels)
  bool cursor_known = false;
  int gesture = 0;  // counts gestures, for merge keys
};

/// What one frame of tool input did.
struct ToolFrame {
  bool edited = false;          // the model (or selection) changed
  std::string merge_key;        // non-empty: the edit continues a gesture (one undo step)
  bool gesture_active = false;  // a drag is in progress: keep merging
  std::string message;          // for the status bar ("" : none)
  bool message_is_error = false;
  ToolPreview preview;
};

/// Applies this frame's events to the model with the current tool. `solution` is the last solve
/// of `model` (null when it failed: the tools that need a calibration say so). The camera is
/// the view after this frame's view input.
ToolFrame handleToolInput(const std::vector<InputEvent>& events, const InputCapture& capture,
                          int width, int height, const ViewCamera& camera,
                          const RoomSolution* solution, ToolOptions& options, ToolState& state,
                          Selection& selection, ModelState& model);

/// The events the view's own input (handleViewInput) should see with `tool` active: all of them
/// in Navigate; otherwise the left button is the tool's and the right or middle button turns the
/// view (passed on as the left button).
std::vector<InputEvent> viewEvents(const std::vector<InputEvent>& events, Tool tool);

/// Handle radius and pick distance of the tools, pixels.
inline constexpr float kHandleRadiusPx = 8.0f;
inline constexpr float kEdgePickPx = 6.0f;
/// A line drag shorter than this is a click.
inline constexpr float kMinLinePx = 5.0f;

}  // namespace relume
