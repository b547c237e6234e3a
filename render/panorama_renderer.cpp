#include "render/panorama_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <glm/mat3x3.hpp>

#include "render/gl_context.h"
#include "render/gl_util.h"

namespace relume {
namespace {

// The view ray is ViewCamera::rayDirection, the (u, v) latlong::uvFromDirection, the curve
// toneMapChannel (reconstruct/probe/view_camera.cpp, latlong.cpp, tonemap.cpp); tests compare.
//
// Texture gradients are analytic, from the derivative of (longitude, latitude) with respect to
// the ray, rather than dFdx/dFdy of uv: the u jump at the seam then never reaches the LOD
// computation (no line of coarsest-mip texels along the seam). The longitude derivative is
// scaled by min(1, max_stretch * cos(latitude)): near a pole one pixel spans many texel columns
// that all show nearly the same direction; the true u footprint would push the LOD to the
// coarsest level there (a blurred "hole" at the pole). Up to the anisotropy the sampler
// supports (max_stretch) the true footprint is kept and filtered anisotropically; beyond it
// the footprint is capped so the LOD follows the angular size of the pixel.
// FROM_CACHE 1: the photograph's view was drawn before into the `cached` texture (linear, the
// same numbers), and this pass composites and tone maps it.
constexpr const char* kFragmentShader = R"glsl(
layout(location = 0) uniform mat3 probe_from_view;
layout(location = 1) uniform vec4 viewport;      // origin x, y; width, height in pixels
layout(location = 2) uniform float focal;        // focal length in pixels
layout(location = 3) uniform float max_stretch;  // see above
layout(location = 4) uniform int tone_map;       // 0: linear radiance out
layout(location = 5) uniform float exposure;     // 2^stops
layout(location = 6) uniform vec4 curve;         // linear_limit, linear_slope, scale, power
layout(location = 7) uniform float curve_offset; // subtracted after the power
layout(location = 8) uniform int layers_on;       // ViewLayers given
layout(binding = 0) uniform sampler2D latlong;
layout(binding = 1) uniform sampler2D overlay;
layout(binding = 2) uniform sampler2D shadow;
layout(binding = 3) uniform sampler2D cached;
layout(location = 0) out vec4 colour;

const float kInvTwoPi = 0.15915494309189535;
const float kInvPi = 0.31830988618379067;

void main() {
  // gl_FragCoord has y up; ViewCamera's pixel y points down, so its (0.5*H - y) is ours
  // (y - 0.5*H).
  vec2 p = gl_FragCoord.xy - viewport.xy;
#if FROM_CACHE
  vec3 c = texelFetch(cached, ivec2(p), 0).rgb;
#else
  vec3 d = probe_from_view * vec3(p.x - 0.5 * viewport.z, p.y - 0.5 * viewport.w, -focal);
  float h2 = d.x * d.x + d.y * d.y;
  float r2 = h2 + d.z * d.z;
  float r = sqrt(r2);
  float h = sqrt(h2);
  vec2 uv = vec2(h > 0.0 ? atan(d.x, d.y) * kInvTwoPi + 0.5 : 0.5,
                 0.5 - atan(d.z, h) * kInvPi);

  // d(direction)/d(pixel) is the view's right (x) and up (y) axis in the probe frame.
  vec3 ex = probe_from_view[0];
  vec3 ey = probe_from_view[1];
  float hs = max(h, 1e-7 * r);
  // dphi = (y dx - x dy) / h^2, times min(1, max_stretch * cos(lat)), cos(lat) = h / r.
  float u_scale = min(1.0, max_stretch * hs / r) / (hs * hs) * kInvTwoPi;
  // dtheta = (h^2 dz - z (x dx + y dy)) / (h r^2); v = 0.5 - theta / pi.
  float v_scale = -kInvPi / (hs * r2);
  vec2 grad_x = vec2((d.y * ex.x - d.x * ex.y) * u_scale,
                     (h2 * ex.z - d.z * (d.x * ex.x + d.y * ex.y)) * v_scale);
  vec2 grad_y = vec2((d.y * ey.x - d.x * ey.y) * u_scale,
                     (h2 * ey.z - d.z * (d.x * ey.x + d.y * ey.y)) * v_scale);
  vec3 c = textureGrad(latlong, uv, grad_x, grad_y).rgb;
#endif
  if (layers_on != 0) {
    // Render mode (panorama_renderer.h ViewLayers): where nothing changed this is c exactly.
    ivec2 q = ivec2(p);
    vec4 o = texelFetch(overlay, q, 0);
    vec3 s = texelFetch(shadow, q, 0).rgb;
    c = (1.0 - o.a) * (c - min(s, max(c, vec3(0.0)))) + o.rgb;
  }

  if (tone_map != 0) {
    // sRGB: 12.92 x below 0.0031308, else 1.055 x^(1/2.4) - 0.055; gamma: x^(1/gamma).
    vec3 x = max(c * exposure, vec3(0.0));
    vec3 encoded = mix(curve.z * pow(x, vec3(curve.w)) - curve_offset, curve.y * x,
                       lessThanEqual(x, vec3(curve.x)));
    c = clamp(encoded, 0.0, 1.0);
  }
  colour = vec4(c, 1.0);
}
)glsl";

// Uniform locations, as in kFragmentShader.
constexpr GLint kProbeFromView = 0, kViewport = 1, kFocal = 2, kMaxStretch = 3, kToneMapOn = 4,
                kExposure = 5, kCurve = 6, kCurveOffset = 7, kLayersOn = 8;

/// The largest anisotropy used: 16 is where quality stops improving visibly, and llvmpipe's cost
/// grows with the number of taps.
constexpr float kMaxAnisotropy = 16.0f;

/// The anisotropy the lat-long texture gets: 1 (off) on Mesa's software rasterisers, whose
/// anisotropic path (Mesa 22.3 llvmpipe) fetches wrong texels next to the GL_REPEAT seam
/// (measured: isolated bright pixels along the seam meridian near the poles) and filters with
/// coarser weights than its bilinear path (errors of 1e-3 instead of 1e-6 against
/// renderViewCpu). There the footprint cap (max_stretch = 1) alone keeps the poles sharp.
float supportedAnisotropy() {
  const GLubyte* renderer = glGetString(GL_RENDERER);
  const std::string name = renderer != nullptr ? reinterpret_cast<const char*>(renderer) : "";
  if (name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos) {
    return 1.0f;
  }
  if (!epoxy_has_gl_extension("GL_ARB_texture_filter_anisotropic") &&
      !epoxy_has_gl_extension("GL_EXT_texture_filter_anisotropic")) {
    return 1.0f;
  }
  GLfloat max_anisotropy = 1.0f;
  glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY, &max_anisotropy);
  return std::clamp(max_anisotropy, 1.0f, kMaxAnisotropy);
}

}  // namespace

PanoramaRenderer::PanoramaRenderer() {
  const std::string direct =
      std::string("#version 450 core\n#define FROM_CACHE 0\n") + kFragmentShader;
  const std::string cached =
      std::string("#version 450 core\n#define FROM_CACHE 1\n") + kFragmentShader;
  program_ = gl::linkProgram("PanoramaRenderer", gl::kFullScreenTriangleVertex, direct.c_str());
  cached_program_ =
      gl::linkProgram("PanoramaRendererCached", gl::kFullScreenTriangleVertex, cached.c_str());
  glCreateVertexArrays(1, &vao_);
  // Warm-up: the first draw with a new program compiles its code on llvmpipe (75-310 ms,
  // DESIGN.md section 6); draw one pixel now so the first real frame is not slow.
  GLint previous_framebuffer = 0, previous_viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  glGetIntegerv(GL_VIEWPORT, previous_viewport);
  GLuint texture = 0, target = 0, framebuffer = 0;
  const float black[3] = {0.0f, 0.0f, 0.0f};
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  glTextureStorage2D(texture, 1, GL_RGB32F, 1, 1);
  glTextureSubImage2D(texture, 0, 0, 0, 1, 1, GL_RGB, GL_FLOAT, black);
  glCreateTextures(GL_TEXTURE_2D, 1, &target);
  glTextureStorage2D(target, 1, GL_RGBA8, 1, 1);
  glCreateFramebuffers(1, &framebuffer);
  glNamedFramebufferTexture(framebuffer, GL_COLOR_ATTACHMENT0, target, 0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, 1, 1);
  texture_ = texture;
  env_width_ = env_height_ = 1;
  draw(PanoramaView{}, 1, 1);
  draw(PanoramaView{}, 1, 1);  // the same view again: the kept view's program
  glFinish();
  glDeleteTextures(1, &cache_);
  glDeleteFramebuffers(1, &cache_fbo_);
  cache_ = cache_fbo_ = 0;
  cache_key_ = last_key_ = ViewKey{};
  texture_ = 0;
  env_width_ = env_height_ = 0;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
  glViewport(previous_viewport[0], previous_viewport[1], previous_viewport[2],
             previous_viewport[3]);
  glDeleteFramebuffers(1, &framebuffer);
  glDeleteTextures(1, &target);
  glDeleteTextures(1, &texture);
}

PanoramaRenderer::~PanoramaRenderer() {
  glDeleteTextures(1, &texture_);
  glDeleteTextures(1, &cache_);
  glDeleteFramebuffers(1, &cache_fbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
  glDeleteProgram(cached_program_);
}

Status PanoramaRenderer::setEnvironment(const Image& latlong) {
  Expected<uint32_t> texture = gl::createLatlongTexture(latlong, "panorama");
  if (!texture) return texture.error();
  const float anisotropy = supportedAnisotropy();
  if (anisotropy > 1.0f) glTextureParameterf(*texture, GL_TEXTURE_MAX_ANISOTROPY, anisotropy);
  glDeleteTextures(1, &texture_);
  texture_ = *texture;
  env_width_ = latlong.width;
  env_height_ = latlong.height;
  ++environment_;
  return Status::success();
}

void PanoramaRenderer::setView(GLuint program, const PanoramaView& view, int width, int height,
                               glm::ivec2 origin) const {
  const glm::mat3 probe_from_view = view.camera.probeFromView();
  glProgramUniformMatrix3fv(program, kProbeFromView, 1, GL_FALSE, &probe_from_view[0][0]);
  glProgramUniform4f(program, kViewport, static_cast<float>(origin.x), static_cast<float>(origin.y),
                     static_cast<float>(width), static_cast<float>(height));
  glProgramUniform1f(program, kFocal, view.camera.focalPixels(height));
  GLfloat anisotropy = 1.0f;
  glGetTextureParameterfv(texture_, GL_TEXTURE_MAX_ANISOTROPY, &anisotropy);
  glProgramUniform1f(program, kMaxStretch, std::max(anisotropy, 1.0f));
}

void PanoramaRenderer::fillCache(const PanoramaView& view, const ViewKey& key) const {
  if (cache_ == 0 || cache_key_.width != key.width || cache_key_.height != key.height) {
    glDeleteTextures(1, &cache_);
    glDeleteFramebuffers(1, &cache_fbo_);
    glCreateTextures(GL_TEXTURE_2D, 1, &cache_);
    glTextureStorage2D(cache_, 1, GL_RGBA32F, key.width, key.height);
    glCreateFramebuffers(1, &cache_fbo_);
    glNamedFramebufferTexture(cache_fbo_, GL_COLOR_ATTACHMENT0, cache_, 0);
  }
  GLint previous_framebuffer = 0, previous_viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  glGetIntegerv(GL_VIEWPORT, previous_viewport);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cache_fbo_);
  glViewport(0, 0, key.width, key.height);
  setView(program_, view, key.width, key.height, glm::ivec2(0));
  glProgramUniform1i(program_, kToneMapOn, 0);
  glProgramUniform1i(program_, kLayersOn, 0);
  glUseProgram(program_);
  glBindTextureUnit(0, texture_);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
  glViewport(previous_viewport[0], previous_viewport[1], previous_viewport[2],
             previous_viewport[3]);
  cache_key_ = key;
}

void PanoramaRenderer::draw(const PanoramaView& view, int width, int height,
                            const ViewLayers& layers) const {
  RELUME_REQUIRE(hasEnvironment(), "no lat-long map: call setEnvironment first");
  RELUME_REQUIRE(width > 0 && height > 0,
                 "view size " + std::to_string(width) + "x" + std::to_string(height));
  GLint viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_VIEWPORT, viewport);

  // A background pass: it covers every pixel, so it neither tests nor writes depth, and it
  // replaces colour rather than blending.
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);

  // The photograph's view: kept from the previous draw of the same view, or sampled now.
  const ViewKey key{view.camera, width, height, environment_};
  const bool keep = key == last_key_ &&
                    static_cast<int64_t>(width) * static_cast<int64_t>(height) <= kMaxCachedPixels;
  last_key_ = key;
  if (keep && !(cache_key_ == key)) fillCache(view, key);
  last_cached_ = keep;
  const GLuint program = keep ? cached_program_ : program_;
  if (keep) {
    // (The kept view's program reads only its pixel: the view's other uniforms are not in it.)
    glProgramUniform4f(program, kViewport, static_cast<float>(viewport[0]),
                       static_cast<float>(viewport[1]), static_cast<float>(width),
                       static_cast<float>(height));
  } else {
    setView(program, view, width, height, glm::ivec2(viewport[0], viewport[1]));
  }

  // The same numbers toneMapChannel uses (reconstruct/base/tonemap.cpp).
  const ToneMap& tone = view.tone;
  glProgramUniform1i(program, kToneMapOn, view.tone_map ? 1 : 0);
  glProgramUniform1f(program, kExposure, std::exp2(tone.exposure_stops));
  if (tone.srgb) {
    glProgramUniform4f(program, kCurve, 0.0031308f, 12.92f, 1.055f, 1.0f / 2.4f);
    glProgramUniform1f(program, kCurveOffset, 0.055f);
  } else {
    // x <= 0 takes the linear branch with slope 0: pow(0, p) is undefined in GLSL.
    glProgramUniform4f(program, kCurve, 0.0f, 0.0f, 1.0f, 1.0f / std::max(tone.gamma, 1e-3f));
    glProgramUniform1f(program, kCurveOffset, 0.0f);
  }
  glProgramUniform1i(program, kLayersOn, layers.empty() ? 0 : 1);
  glUseProgram(program);
  glBindTextureUnit(0, texture_);
  if (keep) glBindTextureUnit(3, cache_);
  if (!layers.empty()) {
    glBindTextureUnit(1, layers.overlay);
    glBindTextureUnit(2, layers.shadow);
  }
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
}

}  // namespace relume
