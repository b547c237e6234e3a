#include "render/gl_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "reconstruct/base/result.h"
#include "render/gl_context.h"

namespace relume::gl {
namespace {

std::string hexName(uint32_t value) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%04X", value);
  return buffer;
}

std::string shaderLog(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.data();
}

std::string programLog(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.data();
}

GLuint compileStage(const char* name, GLenum stage, const char* source) {
  const GLuint shader = glCreateShader(stage);
  RELUME_REQUIRE(shader != 0, std::string(name) + ": glCreateShader failed (no current context?)");
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = shaderLog(shader);
    glDeleteShader(shader);
    throw PreconditionError(std::string(name) + ": " +
                            (stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                            " shader does not compile:\n" + log);
  }
  return shader;
}

}  // namespace

std::string errorName(uint32_t error) {
  switch (error) {
    case GL_NO_ERROR:
      return "GL_NO_ERROR";
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_CONTEXT_LOST:
      return "GL_CONTEXT_LOST";
    default:
      return hexName(error);
  }
}

std::string framebufferStatusName(uint32_t status) {
  switch (status) {
    case GL_FRAMEBUFFER_COMPLETE:
      return "GL_FRAMEBUFFER_COMPLETE";
    case GL_FRAMEBUFFER_UNDEFINED:
      return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER:
      return "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER";
    case GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER:
      return "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER";
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
      return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS:
      return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
    case 0:
      return "0 (glCheckFramebufferStatus failed)";
    default:
      return hexName(status);
  }
}

uint32_t linkProgram(const char* name, const char* vertex_source, const char* fragment_source) {
  const GLuint vertex = compileStage(name, GL_VERTEX_SHADER, vertex_source);
  GLuint fragment = 0;
  try {
    fragment = compileStage(name, GL_FRAGMENT_SHADER, fragment_source);
  } catch (...) {
    glDeleteShader(vertex);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  // The program keeps the compiled code; the shader objects are no longer needed.
  glDetachShader(program, vertex);
  glDetachShader(program, fragment);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = programLog(program);
    glDeleteProgram(program);
    throw PreconditionError(std::string(name) + ": program does not link:\n" + log);
  }
  return program;
}

const char* const kFullScreenTriangleVertex = R"glsl(#version 450 core
void main() {
  vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
)glsl";

std::vector<float> finitePixels(const Image& image) {
  std::vector<float> values(image.data(), image.data() + image.pixels.size() * 3);
  for (float& x : values) {
    if (std::isnan(x) || x == -INFINITY) x = 0.0f;
    if (x == INFINITY) x = 65504.0f;
  }
  return values;
}

Expected<uint32_t> createLatlongTexture(const Image& latlong, const std::string& what) {
  const std::string size = std::to_string(latlong.width) + "x" + std::to_string(latlong.height);
  if (latlong.empty() ||
      latlong.pixels.size() != static_cast<size_t>(latlong.width) * latlong.height) {
    return Error{what + ": the lat-long map is empty or malformed (" + size + ")"};
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (latlong.width > max_size || latlong.height > max_size) {
    return Error{what + ": the lat-long map is " + size + ", larger than GL_MAX_TEXTURE_SIZE " +
                 std::to_string(max_size)};
  }
  // A copy only when something needs cleaning (a 2048-wide map is 25 MB).
  const float* source = latlong.data();
  std::vector<float> cleaned;
  if (!std::all_of(source, source + latlong.pixels.size() * 3,
                   [](float x) { return std::isfinite(x); })) {
    cleaned = finitePixels(latlong);
    source = cleaned.data();
  }
  (void)takeGlErrors("");
  const int levels =
      1 + static_cast<int>(std::floor(std::log2(std::max(latlong.width, latlong.height))));
  GLuint texture = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  glTextureStorage2D(texture, levels, GL_RGB32F, latlong.width, latlong.height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glTextureSubImage2D(texture, 0, 0, 0, latlong.width, latlong.height, GL_RGB, GL_FLOAT, source);
  glGenerateTextureMipmap(texture);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const std::string errors = takeGlErrors("GL");
  if (!errors.empty()) {
    glDeleteTextures(1, &texture);
    return Error{what + ": cannot upload the " + size + " lat-long map: " + errors};
  }
  return texture;
}

}  // namespace relume::gl
