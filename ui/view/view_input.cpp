#include "ui/view/view_input.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "ui/view/view_controls.h"

namespace relume {

namespace {

void handleKey(const InputEvent& e, const InputCapture& capture, ViewCommands& out,
               ViewCamera& camera) {
  if (e.action == GLFW_RELEASE) {
    out.keys_released = true;
    return;
  }
  const bool ctrl = (e.mods & GLFW_MOD_CONTROL) != 0;
  const bool shift = (e.mods & GLFW_MOD_SHIFT) != 0;
  const bool press = e.action == GLFW_PRESS;
  if (e.key == GLFW_KEY_F12) {
    out.screenshot = out.screenshot || press;
    return;
  }
  if (ctrl) {
    if (press && e.key == GLFW_KEY_O) out.focus_open = true;
    if (press && e.key == GLFW_KEY_Q) out.quit = true;
    if (press && e.key == GLFW_KEY_S) out.save_view = true;
    if (capture.text_input) return;  // the text field's own undo
    if (e.key == GLFW_KEY_Z && !shift) out.undo = true;
    if ((e.key == GLFW_KEY_Z && shift) || e.key == GLFW_KEY_Y) out.redo = true;
    return;
  }
  if (capture.keyboard_to_ui || capture.text_input) return;
  const ViewCamera before = camera;
  switch (e.key) {
    case GLFW_KEY_LEFT:
      camera = turnCamera(camera, -1.0f, 0.0f);
      break;
    case GLFW_KEY_RIGHT:
      camera = turnCamera(camera, 1.0f, 0.0f);
      break;
    case GLFW_KEY_UP:
      camera = turnCamera(camera, 0.0f, 1.0f);
      break;
    case GLFW_KEY_DOWN:
      camera = turnCamera(camera, 0.0f, -1.0f);
      break;
    case GLFW_KEY_EQUAL:  // '+' is Shift+'=' on US layouts; accept both
    case GLFW_KEY_KP_ADD:
      camera = zoomCamera(camera, 1.0f);
      break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      camera = zoomCamera(camera, -1.0f);
      break;
    case GLFW_KEY_R:
      if (press) out.reset_view = true;
      break;
    default:
      break;
  }
  if (!(camera == before)) out.key_edit = true;
}

// A click without movement leaves the camera exactly as it was (no rounding, no undo step).
ViewCamera draggedCamera(const ViewDrag& drag, glm::vec2 cursor, int width, int height) {
  if (cursor == drag.start_pixel || width <= 0 || height <= 0) return drag.start;
  return dragCamera(drag.start, drag.start_pixel, cursor, width, height);
}

}  // namespace

ViewCommands handleViewInput(const std::vector<InputEvent>& events, const InputCapture& capture,
                             int width, int height, ViewDrag& drag, ViewCamera& camera) {
  ViewCommands out;
  for (const InputEvent& e : events) {
    switch (e.kind) {
      case InputEvent::Kind::kKey:
        handleKey(e, capture, out, camera);
        break;
      case InputEvent::Kind::kMouseButton:
        if (e.button != GLFW_MOUSE_BUTTON_LEFT) break;
        if (e.action == GLFW_PRESS && !capture.mouse_over_ui) {
          drag.active = true;
          drag.start = camera;
          drag.start_pixel = e.cursor;
        } else if (e.action == GLFW_RELEASE && drag.active) {
          camera = draggedCamera(drag, e.cursor, width, height);
          drag.active = false;
          out.drag_ended = true;
        }
        break;
      case InputEvent::Kind::kCursor:
        if (drag.active) camera = draggedCamera(drag, e.cursor, width, height);
        break;
      case InputEvent::Kind::kScroll:
        if (!capture.mouse_over_ui && e.scroll.y != 0.0f) {
          camera = zoomCamera(camera, e.scroll.y);
          out.scrolled = true;
        }
        break;
      default:
        break;  // characters, focus and enter/leave are the UI's
    }
  }
  if (out.reset_view) camera = ViewCamera{};
  return out;
}

std::vector<InputEvent> viewEvents(const std::vector<InputEvent>& events,
                                   bool left_button_is_tools) {
  if (!left_button_is_tools) return events;
  std::vector<InputEvent> out;
  out.reserve(events.size());
  for (InputEvent e : events) {
    if (e.kind == InputEvent::Kind::kMouseButton) {
      if (e.button == GLFW_MOUSE_BUTTON_LEFT) continue;
      if (e.button == GLFW_MOUSE_BUTTON_RIGHT || e.button == GLFW_MOUSE_BUTTON_MIDDLE) {
        e.button = GLFW_MOUSE_BUTTON_LEFT;
      }
    }
    out.push_back(e);
  }
  return out;
}

bool plainKeyToggled(const std::vector<InputEvent>& events, const InputCapture& capture, int key) {
  if (capture.text_input || capture.keyboard_to_ui) return false;
  bool toggled = false;
  for (const InputEvent& e : events) {
    if (e.kind == InputEvent::Kind::kKey && e.action == GLFW_PRESS && e.key == key &&
        (e.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) == 0) {
      toggled = !toggled;
    }
  }
  return toggled;
}

}  // namespace relume
