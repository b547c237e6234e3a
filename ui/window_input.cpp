#include "ui/window_input.h"

#include <algorithm>
#include <utility>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

namespace relume {

size_t frameEventCount(const std::vector<InputEvent>& queue) {
  std::vector<int> keys, buttons;  // pressed in this run
  for (size_t i = 0; i < queue.size(); ++i) {
    const InputEvent& e = queue[i];
    if (e.kind == InputEvent::Kind::kKey || e.kind == InputEvent::Kind::kMouseButton) {
      std::vector<int>& pressed = e.kind == InputEvent::Kind::kKey ? keys : buttons;
      const int id = e.kind == InputEvent::Kind::kKey ? e.key : e.button;
      if (e.action == GLFW_PRESS) {
        pressed.push_back(id);
      } else if (e.action == GLFW_RELEASE &&
                 std::find(pressed.begin(), pressed.end(), id) != pressed.end()) {
        return std::max<size_t>(i, 1);
      }
    }
  }
  return queue.size();
}

WindowInput* WindowInput::self(GLFWwindow* window) {
  return static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
}

void WindowInput::add(InputEvent e) {
  e.cursor = cursor_;
  events_.push_back(e);
}

WindowInput::WindowInput(GLFWwindow* window) : window_(window) {
  double x = 0.0, y = 0.0;
  glfwGetCursorPos(window, &x, &y);
  cursor_ = glm::vec2(x, y);
  glfwSetWindowUserPointer(window, this);
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int scancode, int action, int mods) {
    InputEvent e;
    e.kind = InputEvent::Kind::kKey;
    e.key = key;
    e.scancode = scancode;
    e.action = action;
    e.mods = mods;
    self(w)->add(e);
  });
  glfwSetCharCallback(window, [](GLFWwindow* w, unsigned codepoint) {
    InputEvent e;
    e.kind = InputEvent::Kind::kChar;
    e.codepoint = codepoint;
    self(w)->add(e);
  });
  glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int mods) {
    InputEvent e;
    e.kind = InputEvent::Kind::kMouseButton;
    e.button = button;
    e.action = action;
    e.mods = mods;
    self(w)->add(e);
  });
  glfwSetCursorPosCallback(window, [](GLFWwindow* w, double cx, double cy) {
    WindowInput* in = self(w);
    in->cursor_ = glm::vec2(cx, cy);
    InputEvent e;
    e.kind = InputEvent::Kind::kCursor;
    in->add(e);
  });
  glfwSetScrollCallback(window, [](GLFWwindow* w, double sx, double sy) {
    InputEvent e;
    e.kind = InputEvent::Kind::kScroll;
    e.scroll = glm::vec2(sx, sy);
    self(w)->add(e);
  });
  glfwSetWindowFocusCallback(window, [](GLFWwindow* w, int focused) {
    InputEvent e;
    e.kind = InputEvent::Kind::kFocus;
    e.flag = focused != 0;
    self(w)->add(e);
  });
  glfwSetCursorEnterCallback(window, [](GLFWwindow* w, int entered) {
    InputEvent e;
    e.kind = InputEvent::Kind::kCursorEnter;
    e.flag = entered != 0;
    self(w)->add(e);
  });
  glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
    WindowInput* in = self(w);
    for (int i = 0; i < count; ++i) in->drops_.emplace_back(paths[i]);
  });
}

WindowInput::~WindowInput() {
  glfwSetKeyCallback(window_, nullptr);
  glfwSetCharCallback(window_, nullptr);
  glfwSetMouseButtonCallback(window_, nullptr);
  glfwSetCursorPosCallback(window_, nullptr);
  glfwSetScrollCallback(window_, nullptr);
  glfwSetWindowFocusCallback(window_, nullptr);
  glfwSetCursorEnterCallback(window_, nullptr);
  glfwSetDropCallback(window_, nullptr);
  if (self(window_) == this) glfwSetWindowUserPointer(window_, nullptr);
}

std::vector<InputEvent> WindowInput::takeFrameEvents() {
  const size_t n = frameEventCount(events_);
  std::vector<InputEvent> frame(events_.begin(), events_.begin() + static_cast<long>(n));
  events_.erase(events_.begin(), events_.begin() + static_cast<long>(n));
  return frame;
}

std::vector<std::string> WindowInput::takeDrops() { return std::exchange(drops_, {}); }

void forwardToImGui(GLFWwindow* window, const std::vector<InputEvent>& events,
                    ImGuiPointer& pointer) {
  for (const InputEvent& e : events) {
    switch (e.kind) {
      case InputEvent::Kind::kKey:
        ImGui_ImplGlfw_KeyCallback(window, e.key, e.scancode, e.action, e.mods);
        break;
      case InputEvent::Kind::kChar:
        ImGui_ImplGlfw_CharCallback(window, e.codepoint);
        break;
      case InputEvent::Kind::kMouseButton:
        ImGui_ImplGlfw_MouseButtonCallback(window, e.button, e.action, e.mods);
        if (e.button >= 0 && e.button < 8) pointer.down[e.button] = e.action == GLFW_PRESS;
        pointer.cursor = e.cursor;
        pointer.known = true;
        break;
      case InputEvent::Kind::kCursor:
        pointer.cursor = e.cursor;
        pointer.known = true;
        break;
      case InputEvent::Kind::kScroll:
        ImGui_ImplGlfw_ScrollCallback(window, e.scroll.x, e.scroll.y);
        break;
      case InputEvent::Kind::kFocus:
        ImGui_ImplGlfw_WindowFocusCallback(window, e.flag);
        break;
      case InputEvent::Kind::kCursorEnter:
        ImGui_ImplGlfw_CursorEnterCallback(window, e.flag);
        break;
    }
  }
}

void applyImGuiPointer(const ImGuiPointer& pointer, const std::vector<InputEvent>& events) {
  ImGuiIO& io = ImGui::GetIO();
  if (pointer.known) io.MousePos = ImVec2(pointer.cursor.x, pointer.cursor.y);
  for (int b = 0; b < 5; ++b) {
    bool pressed_now = false;  // a press this frame counts even if released by now
    for (const InputEvent& e : events) {
      if (e.kind == InputEvent::Kind::kMouseButton && e.button == b && e.action == GLFW_PRESS) {
        pressed_now = true;
      }
    }
    io.MouseDown[b] = pointer.down[b] || pressed_now;
  }
}

}  // namespace relume
