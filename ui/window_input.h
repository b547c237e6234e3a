#pragma once
// Every GLFW input event of a window, in order, handed out frame by frame. Dear ImGui 1.86 keeps
// only key *state* (io.KeysDown), so a key pressed and released between two frames (xdotool, a
// fast typist) would never be seen as pressed; here each frame takes the events up to the
// first release of a key or button pressed in the same frame, and the rest wait for the next
// frame ("trickling", as ImGui 1.87's input queue does). The same events go to ImGui
// (forwardToImGui) and to the view (view_input.h), so both see the same order.
#include <string>
#include <vector>

#include <glm/vec2.hpp>

struct GLFWwindow;

namespace relume {

struct InputEvent {
  enum class Kind { kKey, kChar, kMouseButton, kCursor, kScroll, kFocus, kCursorEnter };
  Kind kind = Kind::kKey;
  int key = 0;             // kKey: GLFW_KEY_*
  int scancode = 0;        // kKey
  int button = 0;          // kMouseButton: GLFW_MOUSE_BUTTON_*
  int action = 0;          // GLFW_PRESS / GLFW_RELEASE / GLFW_REPEAT
  int mods = 0;            // GLFW_MOD_* bits
  unsigned codepoint = 0;  // kChar
  bool flag = false;       // kFocus: focused; kCursorEnter: entered
  glm::vec2 cursor{0.0f};  // cursor position (window pixels) when the event happened
  glm::vec2 scroll{0.0f};  // kScroll offsets (y > 0: wheel up)
};

/// Splits a queue: the number of leading events one frame may take, which is all of them up to
/// (not including) the first release of a key or mouse button pressed earlier in the same run;
/// at least 1 when the queue is not empty.
size_t frameEventCount(const std::vector<InputEvent>& queue);

class WindowInput {
 public:
  /// Installs the callbacks (and the window's user pointer) on `window`. Initialise ImGui's GLFW
  /// back-end with install_callbacks = false: its input comes through forwardToImGui.
  explicit WindowInput(GLFWwindow* window);
  /// Removes them again.
  ~WindowInput();
  WindowInput(const WindowInput&) = delete;
  WindowInput& operator=(const WindowInput&) = delete;

  /// This frame's events, oldest first (see frameEventCount); later ones stay queued.
  std::vector<InputEvent> takeFrameEvents();
  /// Files dropped onto the window since the last call.
  std::vector<std::string> takeDrops();
  /// True when an event or a drop is waiting.
  bool pending() const { return !events_.empty() || !drops_.empty(); }

 private:
  static WindowInput* self(GLFWwindow* window);
  void add(InputEvent e);
  GLFWwindow* window_;
  std::vector<InputEvent> events_;
  std::vector<std::string> drops_;
  glm::vec2 cursor_{0.0f};
};

/// Keeps Dear ImGui's view of the pointer in step with the forwarded events.
struct ImGuiPointer {
  bool known = false;  // a cursor event has been seen
  glm::vec2 cursor{0.0f};
  bool down[8] = {};
};

/// Feeds `events` to ImGui's GLFW back-end (call before ImGui_ImplGlfw_NewFrame) and tracks the
/// pointer they describe.
void forwardToImGui(GLFWwindow* window, const std::vector<InputEvent>& events,
                    ImGuiPointer& pointer);
/// After ImGui_ImplGlfw_NewFrame, before ImGui::NewFrame: replaces the position and buttons the
/// back-end polled (the present state) by those of the events forwarded so far.
void applyImGuiPointer(const ImGuiPointer& pointer, const std::vector<InputEvent>& events);

}  // namespace relume
