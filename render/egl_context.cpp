// Headless OpenGL 4.5 core contexts through EGL with no window system (DESIGN.md section 6):
// the Mesa surfaceless platform first (llvmpipe on these machines), then the device platform
// (NVIDIA and other GPUs with no X server). No config and no surface: render into FBOs.
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include "render/gl_context.h"

namespace relume {
namespace {

std::string eglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return "EGL error " + std::to_string(error);
  }
}

/// "step failed (EGL_BAD_MATCH)" with the error eglGetError reports now.
std::string failed(const std::string& step) {
  return step + " failed (" + eglErrorName(eglGetError()) + ")";
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t length = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + 1, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[length] == '\0' || p[length] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// eglGetPlatformDisplay returns the same EGLDisplay for the same platform and device, and
// eglTerminate destroys every context on it. Two headless contexts alive at once (a test
// fixture and a worker, say) would kill each other, so initialise/terminate are counted per
// display. The table is process-wide because EGL displays are: it is the one piece of shared
// state this file keeps, guarded by a mutex, and it holds only displays with live contexts.
struct DisplayCounts {
  std::mutex mutex;
  std::map<EGLDisplay, int> count;
};
DisplayCounts& displayCounts() {
  static DisplayCounts counts;
  return counts;
}

/// eglInitialize, counted (see DisplayCounts).
bool initializeDisplay(EGLDisplay display) {
  DisplayCounts& counts = displayCounts();
  std::lock_guard lock(counts.mutex);
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) return false;
  ++counts.count[display];
  return true;
}

/// The last user of `display` lets go: it stays initialised for the rest of the process.
/// eglTerminate would unload Mesa's driver, and the few allocations Mesa keeps per initialisation
/// (56 bytes, twice, on llvmpipe) would then be reported as leaks from an unloaded module by
/// the sanitizer build; initialising the same display again is cheap and reuses the driver.
void releaseDisplay(EGLDisplay display) {
  DisplayCounts& counts = displayCounts();
  std::lock_guard lock(counts.mutex);
  auto it = counts.count.find(display);
  if (it == counts.count.end()) return;
  if (--it->second == 0) counts.count.erase(it);
}

class EglContext : public GlContext {
 public:
  EglContext(EGLDisplay display, EGLContext context) : display_(display), context_(context) {}
  ~EglContext() override {
    if (eglGetCurrentContext() == context_) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    eglDestroyContext(display_, context_);
    releaseDisplay(display_);
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void makeCurrent() override {
    // Cannot fail for a context this class created except on context loss; a later GL call
    // then reports the error through takeGlErrors.
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
  }

 private:
  EGLDisplay display_;
  EGLContext context_;
};

/// Initialises `display`, creates a 4.5 core context on it and makes it current with no
/// surface. On failure the display is released again and the message says which step failed.
Expected<std::unique_ptr<GlContext>> contextOnDisplay(EGLDisplay display, const std::string& what) {
  if (!initializeDisplay(display)) return Error{what + ": " + failed("eglInitialize")};
  auto fail = [&](const std::string& message) -> Expected<std::unique_ptr<GlContext>> {
    releaseDisplay(display);
    return Error{what + ": " + message};
  };
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_create_context")) {
    return fail("EGL_KHR_create_context is not supported");
  }
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context")) {
    return fail("EGL_KHR_surfaceless_context is not supported");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return fail(failed("eglBindAPI(EGL_OPENGL_API)"));

  // No config where the display allows it (EGL_KHR_no_config_context); otherwise any config
  // that can render desktop GL (the surfaceless context never uses its surface types).
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
    const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint count = 0;
    if (eglChooseConfig(display, config_attributes, &config, 1, &count) != EGL_TRUE) {
      return fail(failed("eglChooseConfig"));
    }
    if (count < 1) return fail("eglChooseConfig found no config for desktop OpenGL");
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION_KHR,
                                       4,
                                       EGL_CONTEXT_MINOR_VERSION_KHR,
                                       5,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK_KHR,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT_KHR,
                                       EGL_NONE};
  const EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT) return fail(failed("eglCreateContext (OpenGL 4.5 core)"));
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
    const std::string message = failed("eglMakeCurrent (no surface)");
    eglDestroyContext(display, context);
    return fail(message);
  }
  return std::unique_ptr<GlContext>(new EglContext(display, context));
}

}  // namespace

Expected<std::unique_ptr<GlContext>> createHeadlessContext() {
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client_extensions == nullptr) {
    return Error{"headless GL: " + failed("eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS)") +
                 ": EGL 1.5 client extensions are missing"};
  }
  if (!hasExtension(client_extensions, "EGL_EXT_platform_base")) {
    return Error{"headless GL: EGL_EXT_platform_base is not supported"};
  }
  std::vector<std::string> attempts;

  // 1. Mesa's surfaceless platform: no window system, no device needed (llvmpipe).
  if (hasExtension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    const EGLDisplay display =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) {
      attempts.push_back("surfaceless platform: " + failed("eglGetPlatformDisplayEXT"));
    } else {
      auto context = contextOnDisplay(display, "surfaceless platform");
      if (context.ok()) return context;
      attempts.push_back(context.error().message);
    }
  } else {
    attempts.push_back("surfaceless platform: EGL_MESA_platform_surfaceless is not supported");
  }

  // 2. The device platform: each EGL device (a GPU without X, e.g. NVIDIA) in turn.
  if (hasExtension(client_extensions, "EGL_EXT_platform_device") &&
      hasExtension(client_extensions, "EGL_EXT_device_enumeration")) {
    EGLint count = 0;
    if (eglQueryDevicesEXT(0, nullptr, &count) != EGL_TRUE) {
      attempts.push_back("device platform: " + failed("eglQueryDevicesEXT"));
      count = 0;
    }
    std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
    if (count > 0 && eglQueryDevicesEXT(count, devices.data(), &count) != EGL_TRUE) {
      attempts.push_back("device platform: " + failed("eglQueryDevicesEXT"));
      count = 0;
    }
    if (count == 0) attempts.push_back("device platform: no EGL devices");
    for (EGLint i = 0; i < count; ++i) {
      const std::string what = "device " + std::to_string(i);
      const EGLDisplay display =
          eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
      if (display == EGL_NO_DISPLAY) {
        attempts.push_back(what + ": " + failed("eglGetPlatformDisplayEXT"));
        continue;
      }
      auto context = contextOnDisplay(display, what);
      if (context.ok()) return context;
      attempts.push_back(context.error().message);
    }
  } else {
    attempts.push_back("device platform: EGL_EXT_platform_device is not supported");
  }

  std::string message = "cannot create a headless OpenGL 4.5 core context:";
  for (const std::string& attempt : attempts) message += "\n  " + attempt;
  return Error{message};
}

}  // namespace relume
