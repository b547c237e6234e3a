#pragma once
// Small GL helpers shared by the render/ passes: error names, shader compilation and linking.
#include <cstdint>
#include <string>
#include <vector>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"

namespace relume::gl {

/// A vertex shader drawing one triangle that covers the viewport from gl_VertexID alone (no
/// vertex buffer; corners (-1,-1), (3,-1), (-1,3)): glDrawArrays(GL_TRIANGLES, 0, 3).
extern const char* const kFullScreenTriangleVertex;

/// The image's floats with non-finite radiance made finite for a texture (it would spread through
/// filtering and every mip level): NaN and -inf become 0, +inf the largest half float.
std::vector<float> finitePixels(const Image& image);

/// Uploads a lat-long map as an RGB32F texture with its full mip chain, longitude wrapping
/// (GL_REPEAT), latitude clamped, trilinear. Image row 0 (the top, v = 0) is texture row 0, so
/// shaders sample (u, v) directly, non-finite radiance cleaned (finitePixels). Errors name `what`
/// and the size when the map is empty or larger than GL_MAX_TEXTURE_SIZE, or GL fails.
Expected<uint32_t> createLatlongTexture(const Image& latlong, const std::string& what);

/// "GL_INVALID_ENUM" etc. for a glGetError code; the hex value for an unknown one.
std::string errorName(uint32_t error);

/// "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT" etc. for a glCheckFramebufferStatus value.
std::string framebufferStatusName(uint32_t status);

/// Compiles and links a vertex + fragment program. Throws PreconditionError naming `name`, the
/// failing stage and the driver's info log: shader sources are part of the program, so a
/// compile error is a programming error, not a user's bad input.
uint32_t linkProgram(const char* name, const char* vertex_source, const char* fragment_source);

}  // namespace relume::gl
