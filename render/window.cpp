// The GLFW window: an OpenGL 4.5 core, forward-compatible context through GLX under X11 (GLFW's
// native API). GLX presents a frame in well under a millisecond on llvmpipe under Xvfb, EGL
// takes 4-18 ms (DESIGN.md section 6), so EGL is deliberately not requested here.
#include <cstdio>
#include <mutex>
#include <string>

#include <epoxy/gl.h>
// GLFW after epoxy: GLFW must not include a GL header of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "render/gl_context.h"

namespace relume {
namespace {

// glfwInit/glfwTerminate are process-wide (GLFW holds the X connection), so the library stays
// initialised while any Window lives and is terminated with the last one. The count is the
// only state kept here; GLFW itself requires its calls on the main thread, the mutex just
// makes the count itself safe.
struct GlfwUsers {
  std::mutex mutex;
  int windows = 0;
};
GlfwUsers& glfwUsers() {
  static GlfwUsers users;
  return users;
}

std::string glfwErrorText() {
  const char* description = nullptr;
  const int code = glfwGetError(&description);
  if (code == GLFW_NO_ERROR) return "no GLFW error reported";
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%05X", static_cast<unsigned>(code));
  return std::string(description != nullptr ? description : "unknown GLFW error") +
         " (GLFW error " + hex + ")";
}

}  // namespace

Expected<std::unique_ptr<Window>> Window::create(const WindowOptions& options) {
  if (options.width <= 0 || options.height <= 0) {
    return Error{"window \"" + options.title + "\": bad size " + std::to_string(options.width) +
                 "x" + std::to_string(options.height)};
  }
  GlfwUsers& users = glfwUsers();
  std::lock_guard lock(users.mutex);
  if (users.windows == 0) {
    glfwGetError(nullptr);  // forget errors of an earlier session
    if (glfwInit() != GLFW_TRUE) {
      return Error{"window \"" + options.title + "\": glfwInit failed: " + glfwErrorText()};
    }
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* window =
      glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (window == nullptr) {
    const std::string message = "window \"" + options.title +
                                "\": cannot create an OpenGL 4.5 core window: " + glfwErrorText();
    if (users.windows == 0) glfwTerminate();
    return Error{message};
  }
  ++users.windows;
  glfwMakeContextCurrent(window);
  glfwSwapInterval(options.vsync ? 1 : 0);
  return std::unique_ptr<Window>(new Window(window));
}

Window::~Window() {
  GlfwUsers& users = glfwUsers();
  std::lock_guard lock(users.mutex);
  glfwDestroyWindow(window_);
  if (--users.windows == 0) glfwTerminate();
}

void Window::makeCurrent() { glfwMakeContextCurrent(window_); }
bool Window::shouldClose() const { return glfwWindowShouldClose(window_) == GLFW_TRUE; }
void Window::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::swapBuffers() { glfwSwapBuffers(window_); }

glm::ivec2 Window::framebufferSize() const {
  glm::ivec2 size(0);
  glfwGetFramebufferSize(window_, &size.x, &size.y);
  return size;
}

glm::ivec2 Window::windowSize() const {
  glm::ivec2 size(0);
  glfwGetWindowSize(window_, &size.x, &size.y);
  return size;
}

}  // namespace relume
