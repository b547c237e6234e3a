#pragma once
// Small GL helpers shared by the render/ passes: error names, shader compilation and linking.
#include <cstdint>
#include <string>

namespace relume::gl {

/// "GL_INVALID_ENUM" etc. for a glGetError code; the hex value for an unknown one.
std::string errorName(uint32_t error);

/// "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT" etc. for a glCheckFramebufferStatus value.
std::string framebufferStatusName(uint32_t status);

/// Compiles and links a vertex + fragment program. Throws PreconditionError naming `name`, the
/// failing stage and the driver's info log: shader sources are part of the program, so a
/// compile error is a programming error, not a user's bad input.
uint32_t linkProgram(const char* name, const char* vertex_source, const char* fragment_source);

}  // namespace relume::gl
