#pragma once
// The panorama view's mouse and keyboard handling: turns queued window events into camera edits
// and commands. No ImGui and no GL, so it is tested with synthetic events.
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "reconstruct/probe/view_camera.h"
#include "ui/window_input.h"

namespace relume {

/// Who gets the input this frame (from ImGui's io.WantCapture* after NewFrame).
struct InputCapture {
  bool mouse_over_ui = false;   // ImGui wants the mouse: no view drags or zoom
  bool keyboard_to_ui = false;  // an ImGui item is active: no view keys
  bool text_input = false;      // a text field has focus: Ctrl+Z etc. belong to it
};

/// True when `key` (a GLFW key) was pressed without Ctrl, Alt or Super, outside text fields and
/// active widgets, an odd number of times this frame: a toggle's or a step's shortcut (G, O).
bool plainKeyToggled(const std::vector<InputEvent>& events, const InputCapture& capture, int key);

/// State of a drag in progress.
struct ViewDrag {
  bool active = false;
  ViewCamera start;
  glm::vec2 start_pixel{0.0f};
};

/// Commands the keyboard asked for this frame.
struct ViewCommands {
  bool undo = false;
  bool redo = false;
  bool screenshot = false;  // F12
  bool focus_open = false;  // Ctrl+O
  bool save_view = false;   // Ctrl+S
  bool quit = false;        // Ctrl+Q
  bool reset_view = false;  // R
  bool scrolled = false;    // a zoom step happened (the caller merges bursts by time)
  bool key_edit = false;    // arrows or +/- changed the camera
  bool keys_released = false;
  bool drag_ended = false;
};

/// Applies this frame's `events` to `camera` (window of width x height pixels). Left-drag outside
/// the UI turns the view (grab the picture), scroll zooms, arrows turn, +/- zoom, R resets the
/// camera.
/// The events the view's own input should see: all of them, or, when the left button belongs to a
/// tool (`left_button_is_tools`), none of its events, with the right or middle button's passed on
/// as the left button (they turn the view in every tool).
std::vector<InputEvent> viewEvents(const std::vector<InputEvent>& events,
                                   bool left_button_is_tools);

ViewCommands handleViewInput(const std::vector<InputEvent>& events, const InputCapture& capture,
                             int width, int height, ViewDrag& drag, ViewCamera& camera);

}  // namespace relume
