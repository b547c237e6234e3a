#include "ui/modelling/modelling_mode.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cstdio>

#include "render/panorama_renderer.h"
#include "ui/modelling/modelling_panel.h"
#include "ui/modelling/overlay_draw.h"

namespace relume {

std::string oneLineSolve(const ModelSolver& solver) {
  const RoomSolution* s = solver.solution();
  if (!s) return "solve failed: " + solver.error();
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "solved: %zu primitives, tilt %.2f deg, probe %.3f m, room %.2f x %.2f x %.2f m, "
                "RMS lines %.3f deg, picks %.3f deg, %zu warnings (%.2f ms)",
                s->primitives.size(), s->calibration.tilt_deg, s->probe_height.metres,
                s->room.width.metres, s->room.length.metres, s->room.height.metres,
                s->rms_line_residual_deg, s->rms_pick_residual_deg, s->warnings.size(),
                solver.lastMs());
  return buf;
}

void ModellingMode::publish(ModeShared& shared) const {
  shared.left_drag_is_tool = options_.tool != Tool::kNavigate;
  shared.tool = static_cast<int>(options_.tool);
  shared.wireframe = options_.show_wireframe;
}

void ModellingMode::input(Frame& frame) {
  // While the Render panel is shown, B is its before/after (not the Box tool) and Delete removes
  // its selected object (not the model's selection).
  std::vector<InputEvent> events = frame.events;
  if (frame.shared.render_shown) {
    std::erase_if(events, [](const InputEvent& e) {
      return e.kind == InputEvent::Kind::kKey &&
             (e.key == GLFW_KEY_B || e.key == GLFW_KEY_DELETE || e.key == GLFW_KEY_BACKSPACE);
    });
  }
  // The camera is the view after this frame's view input (the view mode's, before this).
  tool_frame_ = handleToolInput(events, frame.capture, frame.window.x, frame.window.y,
                                frame.edited.settings.camera, solver_.solution(), options_, state_,
                                selection_, frame.edited.model);
  if (plainKeyToggled(frame.events, frame.capture, GLFW_KEY_G)) toggleLoupe(loupe_settings_);
  if (!tool_frame_.message.empty()) {
    message_.set(tool_frame_.message, tool_frame_.message_is_error);
    services_.log.line(std::string(tool_frame_.message_is_error ? "tool error: " : "tool: ") +
                       tool_frame_.message);
  }
  if (!tool_frame_.merge_key.empty()) frame.merge_key = tool_frame_.merge_key;
  frame.gesture_active |= tool_frame_.gesture_active;
  publish(frame.shared);
}

void ModellingMode::panels(Frame& frame) {
  if (frame.menu.tool >= 0) options_.tool = static_cast<Tool>(frame.menu.tool);
  PanelVisibility& visible = services_.visible;
  if (visible.modelling_panel) {
    PlaceDocked(frame.dock, DockSide::kRight, "Modelling", /*fill=*/true);
    const ModellingPanelResult result = DrawModellingPanel(
        "Modelling", &visible.modelling_panel, frame.edited.model, options_, selection_,
        solver_.solution(), solver_.error(), solver_.lastMs(), &loupe_settings_);
    if (!result.message.empty()) message_.set(result.message, false);
    if (!result.merge_key.empty()) frame.merge_key = result.merge_key;
    services_.log.place("modelling panel", "modelling panel: " + result.anchor);
  }
  publish(frame.shared);
}

void ModellingMode::update(Frame& frame) {
  // Re-solve when the model changed (well under a frame for a small room).
  solver_.update(frame.doc.model);
  if (frame.gesture_active) return;
  const std::string line = oneLineSolve(solver_);
  if (line != announced_solve_ && !frame.doc.model.lines.empty()) {
    services_.log.line(line);
    announced_solve_ = line;
  }
}

void ModellingMode::overlay(Frame& frame, ImDrawList* background) {
  OverlayInput overlay;
  overlay.camera = frame.doc.settings.camera;
  overlay.width = frame.window.x;
  overlay.height = frame.window.y;
  overlay.model = &frame.doc.model;
  overlay.solution = solver_.solution();
  overlay.selection = selection_;
  overlay.preview = &tool_frame_.preview;
  overlay.options = &options_;
  overlay.cursor = state_.cursor;
  overlay.cursor_known = state_.cursor_known && !frame.capture.mouse_over_ui;
  DrawModellingOverlay(background, overlay);
  // The magnifier beside the cursor while a tool is active, with the same overlays.
  loupe_.shown = false;
  if (options_.tool == Tool::kNavigate || !overlay.cursor_known) return;
  PanoramaView view;
  view.camera = frame.doc.settings.camera;
  view.tone = frame.doc.settings.tone;
  DrawLoupe(services_.renderer, view, state_.cursor, frame.window, loupe_settings_, loupe_,
            [&](ImDrawList* list, const ViewCamera& camera, glm::ivec2 size) {
              OverlayInput in = overlay;
              in.camera = camera;
              in.width = size.x;
              in.height = size.y;
              in.cursor_known = false;
              DrawModellingOverlay(list, in);
            });
}

void ModellingMode::undone(const DocumentState& doc) {
  state_.drag = ToolState::Drag::kNone;
  state_.drawing_line = false;
  selection_ = validSelection(selection_, doc.model);
}

void ModellingMode::documentReplaced(const DocumentState& /*doc*/) {
  selection_ = {};
  state_ = ToolState{};
}

std::string ModellingMode::statusField() const {
  std::string field = toolName(options_.tool);
  if (options_.tool == Tool::kLine) field += std::string(" ") + axisName(options_.line_axis);
  return field;
}

}  // namespace relume
