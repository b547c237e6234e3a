#pragma once
// Synthetic window input events (ui/window_input.h) for the tests of ui/: what GLFW's callbacks
// would queue, built without a window. Header-only, since only the ui/ tests include it.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <glm/vec2.hpp>

#include "ui/window_input.h"

namespace relume::test {

inline InputEvent key(int k, int mods = 0, int action = GLFW_PRESS) {
  InputEvent e;
  e.kind = InputEvent::Kind::kKey;
  e.key = k;
  e.mods = mods;
  e.action = action;
  return e;
}
inline InputEvent button(int action, glm::vec2 at, int which = GLFW_MOUSE_BUTTON_LEFT) {
  InputEvent e;
  e.kind = InputEvent::Kind::kMouseButton;
  e.button = which;
  e.action = action;
  e.cursor = at;
  return e;
}
inline InputEvent cursor(glm::vec2 at) {
  InputEvent e;
  e.kind = InputEvent::Kind::kCursor;
  e.cursor = at;
  return e;
}
inline InputEvent wheel(float y) {
  InputEvent e;
  e.kind = InputEvent::Kind::kScroll;
  e.scroll = {0.0f, y};
  return e;
}

}  // namespace relume::test
