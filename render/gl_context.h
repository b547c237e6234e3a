#pragma once
// GL context creation, apart from drawing (STYLE.md: Filament's Platform vs Driver). A window
// or a headless EGL context makes an OpenGL 4.5 core context current; the renderer draws into
// whatever is current. GL entry points come from libepoxy, which works under both GLX and EGL.
#include <memory>
#include <string>

#include <glm/vec2.hpp>

#include "reconstruct/base/result.h"

struct GLFWwindow;

namespace relume {

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void makeCurrent() = 0;
  /// GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core
  /// Profile) Mesa 22.3.6".
  std::string description() const;
};

/// A headless OpenGL 4.5 core context through EGL with no display and no surface: the
/// surfaceless Mesa platform first, then the device platform (NVIDIA). Render into FBOs.
Expected<std::unique_ptr<GlContext>> createHeadlessContext();

struct WindowOptions {
  std::string title = "Relume";
  int width = 1280;
  int height = 720;
  bool visible = true;
  bool vsync = false;
};

/// A GLFW window with an OpenGL 4.5 core context (GLX under X11: presents fast on llvmpipe).
class Window : public GlContext {
 public:
  static Expected<std::unique_ptr<Window>> create(const WindowOptions& options);
  ~Window() override;
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  void makeCurrent() override;
  GLFWwindow* glfw() const { return window_; }
  bool shouldClose() const;
  void requestClose();
  void swapBuffers();
  glm::ivec2 framebufferSize() const;
  glm::ivec2 windowSize() const;

 private:
  explicit Window(GLFWwindow* window) : window_(window) {}
  GLFWwindow* window_ = nullptr;
};

/// Throws nothing; returns "" when there is no GL error, else the names of pending errors
/// (draining the queue), prefixed by `where`.
std::string takeGlErrors(const char* where);

}  // namespace relume
