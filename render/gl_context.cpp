#include "render/gl_context.h"

#include <string>

#include <epoxy/gl.h>

#include "render/gl_util.h"

namespace relume {

std::string GlContext::description() const {
  // The strings belong to a context, so ask this one: makeCurrent changes only which context
  // the thread draws into, not this object.
  const_cast<GlContext*>(this)->makeCurrent();
  auto text = [](GLenum name) {
    const GLubyte* value = glGetString(name);
    return value != nullptr ? std::string(reinterpret_cast<const char*>(value)) : std::string("?");
  };
  return text(GL_RENDERER) + ", " + text(GL_VERSION);
}

std::string takeGlErrors(const char* where) {
  std::string names;
  // Bounded: a lost context may keep reporting; 32 distinct errors say enough.
  for (int i = 0; i < 32; ++i) {
    const GLenum error = glGetError();
    if (error == GL_NO_ERROR) break;
    names += (names.empty() ? "" : ", ") + gl::errorName(error);
  }
  if (names.empty()) return "";
  return std::string(where != nullptr ? where : "GL") + ": " + names;
}

}  // namespace relume
