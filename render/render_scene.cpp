#include "render/render_scene.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "render/gl_context.h"
#include "render/gl_util.h"

namespace relume {
namespace {

struct RoomVertex {
  glm::vec3 position, normal, reflectance;
};

struct ObjectVertex {
  glm::vec3 position, normal;
  glm::vec2 uv;
};

/// std430 layout of one light in the light buffer (render/augment_shaders.h, `Light`).
struct GpuLight {
  glm::vec4 centre_area;  // xyz centre, w area
  glm::vec4 normal;       // xyz unit normal
  glm::vec4 radiance;     // rgb
};

// The room's distance from a light, per cube face: a distance (not depth) so the lookup needs
// no projection.
constexpr const char* kDistanceVertex = R"glsl(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 0) uniform mat4 clip_from_world;
out vec3 world;
void main() {
  world = position;
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)glsl";

// The same, a cube's six faces in one draw (instance i draws face i into layer i), where the
// driver can pick the layer in the vertex shader: on llvmpipe each face drawn into a framebuffer
// of its own had cost about 0.3 ms, mostly the framebuffer's change.
constexpr const char* kLayeredDistanceVertex = R"glsl(#version 450 core
#extension GL_ARB_shader_viewport_layer_array : require
layout(location = 0) in vec3 position;
layout(location = 2) uniform mat4 face_clip_from_world[6];
out vec3 world;
void main() {
  world = position;
  gl_Position = face_clip_from_world[gl_InstanceID] * vec4(position, 1.0);
  gl_Layer = gl_InstanceID;
}
)glsl";
constexpr const char* kDistanceFragment = R"glsl(#version 450 core
layout(location = 1) uniform vec3 light_position;
in vec3 world;
layout(location = 0) out float distance_out;
void main() { distance_out = length(world - light_position); }
)glsl";

/// The real shadow maps' eye sits this far in front of the light's surface, metres, so the
/// surface it lies on is not its own occluder.
constexpr float kLightLift = 0.01f;

}  // namespace

std::vector<RenderLight> renderLights(const ImportantLights& lights) {
  std::vector<RenderLight> out;
  for (const ImportantLight& l : lights.lights) {
    if (!(l.area_m2 > 0.0)) continue;
    RenderLight r;
    r.centre = glm::vec3(l.centroid);
    const double n = glm::length(l.normal);
    r.normal = n > 0.0 ? glm::vec3(l.normal / n) : glm::vec3(0.0f, 0.0f, -1.0f);
    r.area_m2 = static_cast<float>(l.area_m2);
    r.radiance = glm::vec3(glm::max(l.flux, glm::dvec3(0.0)) / (M_PI * l.area_m2));
    out.push_back(r);
  }
  return out;
}

glm::vec3 diskLightIrradiance(const RenderLight& light, const glm::vec3& point,
                              const glm::vec3& normal) {
  const glm::vec3 to_light = light.centre - point;
  const float d2 = glm::dot(to_light, to_light);
  if (!(d2 > 0.0f)) return glm::vec3(0.0f);
  const float d = std::sqrt(d2);
  const float cos_r = std::max(glm::dot(normal, to_light) / d, 0.0f);
  const float cos_l = std::max(-glm::dot(light.normal, to_light) / d, 0.0f);
  return light.radiance * (light.area_m2 * cos_r * cos_l / (d2 + light.area_m2 / float(M_PI)));
}

Expected<std::unique_ptr<RenderScene>> RenderScene::build(const RoomMesh& mesh,
                                                          const Radiometry& radiometry,
                                                          const Image& latlong,
                                                          const ProbePose& pose,
                                                          const RenderSceneOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (latlong.empty()) return Error{"render scene: the probe's lat-long map is empty"};
  if (!radiometry.volume) {
    return Error{"render scene: the estimate has no irradiance volume (estimate it with one)"};
  }
  if (options.real_shadow_resolution < 8 || options.real_shadow_resolution > 4096) {
    return Error{"render scene: real shadow resolution " +
                 std::to_string(options.real_shadow_resolution) + " is outside [8, 4096]"};
  }
  static std::atomic<uint64_t> built{0};
  std::unique_ptr<RenderScene> scene(new RenderScene());
  scene->id_ = ++built;
  scene->pose_ = pose;
  scene->lights_ = renderLights(radiometry.lights);
  (void)takeGlErrors("");

  // The photograph, sampled as the viewer samples it (gl_util.h).
  Expected<uint32_t> texture = gl::createLatlongTexture(latlong, "render scene");
  if (!texture) return texture.error();
  scene->latlong_ = *texture;
  scene->map_width_ = latlong.width;
  scene->map_height_ = latlong.height;

  if (Status s = scene->uploadRoom(mesh, radiometry); !s) return *s.failure;
  if (Status s = scene->uploadVolume(*radiometry.volume); !s) return *s.failure;
  if (Status s = scene->uploadLights(); !s) return *s.failure;
  if (Status s = scene->renderRealShadows(options.real_shadow_resolution); !s) return *s.failure;
  const std::string errors = takeGlErrors("GL");
  if (!errors.empty()) return Error{"render scene: " + errors};
  scene->build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return scene;
}

RenderScene::~RenderScene() {
  glDeleteTextures(1, &latlong_);
  glDeleteTextures(1, &volume_);
  glDeleteTextures(1, &real_shadows_);
  glDeleteProgram(distance_program_);
  glDeleteProgram(layered_distance_program_);
  glDeleteBuffers(1, &light_buffer_);
  glDeleteBuffers(1, &room_vbo_);
  glDeleteVertexArrays(1, &room_vao_);
}

Status RenderScene::uploadRoom(const RoomMesh& mesh, const Radiometry& radiometry) {
  const std::vector<MaterialReflectance>& materials = radiometry.reflectance.materials;
  std::vector<RoomVertex> vertices;
  bool first = true;
  for (const auto face : mesh.mesh.faces()) {
    const int material = mesh.mesh.property(mesh.material, face);
    glm::vec3 rho(0.0f);
    if (material >= 0 && material < static_cast<int>(materials.size())) {
      rho = glm::clamp(glm::vec3(materials[static_cast<size_t>(material)].reflectance), 0.0f, 1.0f);
    }
    const auto n = mesh.mesh.normal(face);
    const glm::vec3 normal(static_cast<float>(n[0]), static_cast<float>(n[1]),
                           static_cast<float>(n[2]));
    std::vector<glm::vec3> corners;
    for (const auto v : mesh.mesh.fv_range(face)) {
      const auto p = mesh.mesh.point(v);
      corners.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                           static_cast<float>(p[2]));
      if (first) {
        bounds_min_ = bounds_max_ = corners.back();
        first = false;
      }
      bounds_min_ = glm::min(bounds_min_, corners.back());
      bounds_max_ = glm::max(bounds_max_, corners.back());
    }
    // Faces are planar and convex (room_mesh.h, mesh_import.h): a fan.
    for (size_t i = 1; i + 1 < corners.size(); ++i) {
      vertices.push_back({corners[0], normal, rho});
      vertices.push_back({corners[i], normal, rho});
      vertices.push_back({corners[i + 1], normal, rho});
    }
  }
  if (vertices.empty()) return Error{"render scene: the room mesh has no faces"};
  room_vertex_count_ = static_cast<int>(vertices.size());
  glCreateBuffers(1, &room_vbo_);
  glNamedBufferStorage(room_vbo_, static_cast<GLsizeiptr>(vertices.size() * sizeof(RoomVertex)),
                       vertices.data(), 0);
  glCreateVertexArrays(1, &room_vao_);
  glVertexArrayVertexBuffer(room_vao_, 0, room_vbo_, 0, sizeof(RoomVertex));
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexArrayAttrib(room_vao_, a);
    glVertexArrayAttribFormat(room_vao_, a, 3, GL_FLOAT, GL_FALSE,
                              static_cast<GLuint>(a * sizeof(glm::vec3)));
    glVertexArrayAttribBinding(room_vao_, a, 0);
  }
  return Status::success();
}

void RenderScene::drawRoom(int instances) const {
  glBindVertexArray(room_vao_);
  glDrawArraysInstanced(GL_TRIANGLES, 0, room_vertex_count_, instances);
  glBindVertexArray(0);
}

Status RenderScene::uploadVolume(const IrradianceVolume& volume) {
  const size_t count = static_cast<size_t>(volume.nx) * volume.ny * volume.nz;
  if (volume.nx < 1 || volume.ny < 1 || volume.nz < 1 || volume.all.size() != count ||
      volume.unimportant.size() != count) {
    return Error{"render scene: the irradiance volume's grid and coefficients disagree"};
  }
  // Both sets' nine coefficients as 18 slabs along z (slab k holds coefficient k % 9 of the set
  // k / 9): lookups clamp to the grid's box, so trilinear filtering never mixes two slabs.
  volume_size_ = glm::ivec3(volume.nx, volume.ny, volume.nz);
  volume_origin_ = glm::vec3(volume.origin);
  volume_spacing_ = glm::vec3(volume.spacing);
  volume_data_ = volume;
  // RGBA, not RGB: llvmpipe filters four-channel float texels several times faster.
  std::vector<glm::vec4> texels(count * 18);
  for (int set = 0; set < 2; ++set) {
    const std::vector<IrradianceSH>& sh = set == 0 ? volume.all : volume.unimportant;
    for (int k = 0; k < 9; ++k) {
      const size_t slab = static_cast<size_t>(set * 9 + k) * count;
      for (size_t i = 0; i < count; ++i) {
        texels[slab + i] = glm::vec4(sh[i][static_cast<size_t>(k)], 0.0f);
      }
    }
  }
  glCreateTextures(GL_TEXTURE_3D, 1, &volume_);
  glTextureStorage3D(volume_, 1, GL_RGBA32F, volume.nx, volume.ny, volume.nz * 18);
  glTextureSubImage3D(volume_, 0, 0, 0, 0, volume.nx, volume.ny, volume.nz * 18, GL_RGBA, GL_FLOAT,
                      texels.data());
  glTextureParameteri(volume_, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(volume_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) {
    glTextureParameteri(volume_, wrap, GL_CLAMP_TO_EDGE);
  }
  return Status::success();
}

Status RenderScene::uploadLights() {
  std::vector<GpuLight> gpu;
  for (const RenderLight& l : lights_) {
    gpu.push_back(
        {glm::vec4(l.centre, l.area_m2), glm::vec4(l.normal, 0.0f), glm::vec4(l.radiance, 0.0f)});
  }
  if (gpu.empty()) gpu.push_back({});  // a buffer of size 0 cannot be bound
  glCreateBuffers(1, &light_buffer_);
  glNamedBufferStorage(light_buffer_, static_cast<GLsizeiptr>(gpu.size() * sizeof(GpuLight)),
                       gpu.data(), 0);
  return Status::success();
}

Status RenderScene::renderRealShadows(int resolution) {
  const int layers = std::max(lightCount(), 1);
  glCreateTextures(GL_TEXTURE_CUBE_MAP_ARRAY, 1, &real_shadows_);
  glTextureStorage3D(real_shadows_, 1, GL_R32F, resolution, resolution, layers * 6);
  glTextureParameteri(real_shadows_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(real_shadows_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  distance_program_ = gl::linkProgram("RoomDistances", kDistanceVertex, kDistanceFragment);
  if (epoxy_has_gl_extension("GL_ARB_shader_viewport_layer_array") &&
      epoxy_has_gl_extension("GL_ARB_texture_view")) {
    layered_distance_program_ =
        gl::linkProgram("RoomDistancesLayered", kLayeredDistanceVertex, kDistanceFragment);
  }
  std::vector<glm::vec3> eyes;
  for (const RenderLight& light : lights_) eyes.push_back(light.centre + kLightLift * light.normal);
  return renderRoomDistances(eyes, real_shadows_, resolution);
}

RenderScene::CubeFace RenderScene::cubeFace(int face) {
  // GL's cube-map order with its up axes (glm::lookAt's: right = forward x up).
  constexpr float kForward[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  constexpr float kUp[6][3] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1},
                               {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  const int f = std::clamp(face, 0, 5);
  CubeFace c;
  c.forward = glm::vec3(kForward[f][0], kForward[f][1], kForward[f][2]);
  const glm::vec3 up(kUp[f][0], kUp[f][1], kUp[f][2]);
  c.right = glm::normalize(glm::cross(c.forward, up));
  c.up = glm::cross(c.right, c.forward);
  return c;
}

Status RenderScene::renderRoomDistances(const std::vector<glm::vec3>& eyes, uint32_t cube_array,
                                        int resolution) const {
  // Nothing drawn: every lookup is "visible" (an infinite distance).
  const float cleared[4] = {1e30f, 0.0f, 0.0f, 0.0f};  // (the framebuffer clear reads four)
  glClearTexImage(cube_array, 0, GL_RED, GL_FLOAT, cleared);
  if (eyes.empty()) return Status::success();
  const float far_distance = 4.0f * glm::length(bounds_max_ - bounds_min_) + 1.0f;
  GLuint depth = 0, fbo = 0;
  glCreateRenderbuffers(1, &depth);
  glNamedRenderbufferStorage(depth, GL_DEPTH24_STENCIL8, resolution, resolution);
  glCreateFramebuffers(1, &fbo);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth);
  GLint previous_framebuffer = 0, previous_viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  glGetIntegerv(GL_VIEWPORT, previous_viewport);

  const glm::mat4 projection = glm::perspective(glm::radians(90.0f), 1.0f, 0.002f, far_distance);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);  // an eye sees the backs of boxes that block it too
  glViewport(0, 0, resolution, resolution);
  Status status = Status::success();
  if (layered_distance_program_ != 0) {
    // Each eye's cube in one draw: a view of its six layers, and a depth cube of its own.
    GLint format = 0;
    glGetTextureLevelParameteriv(cube_array, 0, GL_TEXTURE_INTERNAL_FORMAT, &format);
    GLuint depth_cube = 0;
    glCreateTextures(GL_TEXTURE_CUBE_MAP, 1, &depth_cube);
    glTextureStorage2D(depth_cube, 1, GL_DEPTH_COMPONENT24, resolution, resolution);
    glNamedFramebufferTexture(fbo, GL_DEPTH_STENCIL_ATTACHMENT, 0, 0);
    glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, depth_cube, 0);
    glUseProgram(layered_distance_program_);
    glm::mat4 faces[6];
    for (size_t e = 0; e < eyes.size() && status; ++e) {
      const glm::vec3 eye = eyes[e];
      for (int face = 0; face < 6; ++face) {
        const CubeFace c = cubeFace(face);
        faces[face] = projection * glm::lookAt(eye, eye + c.forward, c.up);
      }
      GLuint view = 0;
      glGenTextures(1, &view);
      glTextureView(view, GL_TEXTURE_CUBE_MAP, cube_array, static_cast<GLenum>(format), 0, 1,
                    static_cast<GLuint>(e) * 6, 6);
      glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, view, 0);
      const GLenum fb_status = glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER);
      if (fb_status != GL_FRAMEBUFFER_COMPLETE) {
        status = Error{"render scene: the distance maps' framebuffer is incomplete: " +
                       gl::framebufferStatusName(fb_status)};
      } else {
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
        glClearNamedFramebufferfv(fbo, GL_COLOR, 0, cleared);
        const float one = 1.0f;
        glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &one);
        glProgramUniform3fv(layered_distance_program_, 1, 1, &eye[0]);
        glProgramUniformMatrix4fv(layered_distance_program_, 2, 6, GL_FALSE, &faces[0][0][0]);
        drawRoom(6);
      }
      glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, 0, 0);
      glDeleteTextures(1, &view);
    }
    glDeleteTextures(1, &depth_cube);
  }
  glUseProgram(distance_program_);
  for (size_t e = 0; e < eyes.size() && status && layered_distance_program_ == 0; ++e) {
    const glm::vec3 eye = eyes[e];
    glProgramUniform3fv(distance_program_, 1, 1, &eye[0]);
    for (int face = 0; face < 6; ++face) {
      glNamedFramebufferTextureLayer(fbo, GL_COLOR_ATTACHMENT0, cube_array, 0,
                                     static_cast<GLint>(e) * 6 + face);
      const GLenum fb_status = glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER);
      if (fb_status != GL_FRAMEBUFFER_COMPLETE) {
        status = Error{"render scene: the distance maps' framebuffer is incomplete: " +
                       gl::framebufferStatusName(fb_status)};
        break;
      }
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
      glClearNamedFramebufferfv(fbo, GL_COLOR, 0, cleared);
      const float one = 1.0f;
      glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &one);
      const CubeFace c = cubeFace(face);
      const glm::mat4 view = glm::lookAt(eye, eye + c.forward, c.up);
      const glm::mat4 clip_from_world = projection * view;
      glProgramUniformMatrix4fv(distance_program_, 0, 1, GL_FALSE, &clip_from_world[0][0]);
      drawRoom();
    }
  }
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
  glViewport(previous_viewport[0], previous_viewport[1], previous_viewport[2],
             previous_viewport[3]);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &depth);
  glDisable(GL_DEPTH_TEST);
  return status;
}

Expected<std::unique_ptr<ObjectGpuMesh>> ObjectGpuMesh::upload(const ObjectMesh& mesh) {
  if (mesh.triangles.empty() || mesh.positions.empty()) {
    return Error{"object: the mesh has no triangles"};
  }
  if (mesh.triangle_material.size() != mesh.triangles.size() || mesh.materials.empty() ||
      mesh.normals.size() != mesh.positions.size() ||
      (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size())) {
    return Error{"object: the mesh's attributes disagree in size"};
  }
  std::unique_ptr<ObjectGpuMesh> gpu(new ObjectGpuMesh());
  (void)takeGlErrors("");
  // Triangles grouped by material, one draw range each.
  const int material_count = static_cast<int>(mesh.materials.size());
  const auto material_of = [&](int t) {
    return std::clamp(mesh.triangle_material[static_cast<size_t>(t)], 0, material_count - 1);
  };
  std::vector<int> order(mesh.triangles.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return material_of(a) < material_of(b); });
  std::vector<ObjectVertex> vertices;
  vertices.reserve(order.size() * 3);
  std::vector<int> range_material;
  for (const int t : order) {
    const int material = material_of(t);
    if (range_material.empty() || range_material.back() != material) {
      const ObjectMaterial& m = mesh.materials[static_cast<size_t>(material)];
      Range range;
      range.first = static_cast<int>(vertices.size());
      range.diffuse = glm::clamp(m.diffuse, 0.0f, 1.0f);
      range.specular = glm::clamp(m.specular, 0.0f, 1.0f);
      range.roughness = std::clamp(m.roughness, 0.0f, 1.0f);
      gpu->ranges_.push_back(range);
      range_material.push_back(material);
    }
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = mesh.triangles[static_cast<size_t>(t)][c];
      if (v >= mesh.positions.size()) return Error{"object: a triangle's index is out of range"};
      vertices.push_back(
          {mesh.positions[v], mesh.normals[v], mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[v]});
    }
    gpu->ranges_.back().count += 3;
  }
  // A texture per range whose material has one (and the mesh texture coordinates).
  for (size_t r = 0; r < gpu->ranges_.size() && !mesh.uvs.empty(); ++r) {
    const Image& image = mesh.materials[static_cast<size_t>(range_material[r])].texture;
    if (image.empty()) continue;
    GLuint texture = 0;
    const std::vector<float> texels = gl::finitePixels(image);
    const int levels =
        1 + static_cast<int>(std::floor(std::log2(std::max(image.width, image.height))));
    glCreateTextures(GL_TEXTURE_2D, 1, &texture);
    glTextureStorage2D(texture, levels, GL_RGB16F, image.width, image.height);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Image row 0 is the top and goes to t = 0; OBJ's v points up, so the shader samples
    // (u, 1 - v).
    glTextureSubImage2D(texture, 0, 0, 0, image.width, image.height, GL_RGB, GL_FLOAT,
                        texels.data());
    glGenerateTextureMipmap(texture);
    glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(texture, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTextureParameteri(texture, GL_TEXTURE_WRAP_T, GL_REPEAT);
    gpu->textures_.push_back(texture);
    gpu->ranges_[r].texture = texture;
  }

  gpu->vertex_count_ = static_cast<int>(vertices.size());
  glCreateBuffers(1, &gpu->vbo_);
  glNamedBufferStorage(gpu->vbo_, static_cast<GLsizeiptr>(vertices.size() * sizeof(ObjectVertex)),
                       vertices.data(), 0);
  glCreateVertexArrays(1, &gpu->vao_);
  glVertexArrayVertexBuffer(gpu->vao_, 0, gpu->vbo_, 0, sizeof(ObjectVertex));
  const GLuint sizes[3] = {3, 3, 2};
  const GLuint offsets[3] = {0, sizeof(glm::vec3), 2 * sizeof(glm::vec3)};
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexArrayAttrib(gpu->vao_, a);
    glVertexArrayAttribFormat(gpu->vao_, a, static_cast<GLint>(sizes[a]), GL_FLOAT, GL_FALSE,
                              offsets[a]);
    glVertexArrayAttribBinding(gpu->vao_, a, 0);
  }
  // The shadow proxy, made here when the mesh came without one.
  const ShadowProxy made = mesh.shadow_proxy.empty() ? makeShadowProxy(mesh) : ShadowProxy{};
  const ShadowProxy& proxy = mesh.shadow_proxy.empty() ? made : mesh.shadow_proxy;
  if (proxy.empty()) return Error{"object: its shadow proxy has no triangles"};
  gpu->shadow_index_count_ = static_cast<int>(3 * proxy.triangles.size());
  gpu->shadow_proxy_error_m_ = proxy.error_m;
  gpu->shadow_proxy_closed_ = isClosedOutward(proxy);
  glCreateBuffers(1, &gpu->shadow_vbo_);
  glNamedBufferStorage(gpu->shadow_vbo_,
                       static_cast<GLsizeiptr>(proxy.positions.size() * sizeof(glm::vec3)),
                       proxy.positions.data(), 0);
  glCreateBuffers(1, &gpu->shadow_ebo_);
  glNamedBufferStorage(gpu->shadow_ebo_,
                       static_cast<GLsizeiptr>(proxy.triangles.size() * sizeof(glm::uvec3)),
                       proxy.triangles.data(), 0);
  glCreateVertexArrays(1, &gpu->shadow_vao_);
  glVertexArrayVertexBuffer(gpu->shadow_vao_, 0, gpu->shadow_vbo_, 0, sizeof(glm::vec3));
  glVertexArrayElementBuffer(gpu->shadow_vao_, gpu->shadow_ebo_);
  glEnableVertexArrayAttrib(gpu->shadow_vao_, 0);
  glVertexArrayAttribFormat(gpu->shadow_vao_, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(gpu->shadow_vao_, 0, 0);
  gpu->bounds_min_ = mesh.positions.front();
  gpu->bounds_max_ = mesh.positions.front();
  for (const glm::vec3& p : mesh.positions) {
    gpu->bounds_min_ = glm::min(gpu->bounds_min_, p);
    gpu->bounds_max_ = glm::max(gpu->bounds_max_, p);
  }
  std::vector<glm::vec3> drawn = mesh.positions;
  drawn.insert(drawn.end(), proxy.positions.begin(), proxy.positions.end());
  gpu->bounding_sphere_ = enclosingSphere(drawn);
  gpu->occluders_ = occluderSpheres(mesh, kMaxOccluders);
  double area = 0.0;
  glm::dvec3 albedo(0.0);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    const double a = 0.5 * glm::length(glm::cross(mesh.positions[tri.y] - mesh.positions[tri.x],
                                                  mesh.positions[tri.z] - mesh.positions[tri.x]));
    if (!std::isfinite(a)) continue;
    const int m = std::clamp(mesh.triangle_material[t], 0, material_count - 1);
    albedo +=
        a * glm::dvec3(glm::clamp(mesh.materials[static_cast<size_t>(m)].diffuse, 0.0f, 1.0f));
    area += a;
  }
  gpu->mean_albedo_ = area > 0.0 ? glm::vec3(albedo / area) : glm::vec3(0.0f);
  const std::string errors = takeGlErrors("GL");
  if (!errors.empty()) return Error{"object: cannot upload the mesh: " + errors};
  return gpu;
}

glm::vec4 enclosingSphere(const std::vector<glm::vec3>& points) {
  if (points.empty()) return glm::vec4(0.0f);
  const auto farthestFrom = [&](const glm::dvec3& from) {
    size_t best = 0;
    double best_d2 = -1.0;
    for (size_t k = 0; k < points.size(); ++k) {
      const glm::dvec3 d = glm::dvec3(points[k]) - from;
      if (glm::dot(d, d) > best_d2) {
        best_d2 = glm::dot(d, d);
        best = k;
      }
    }
    return glm::dvec3(points[best]);
  };
  const auto radiusAbout = [&](const glm::dvec3& centre) {
    double r2 = 0.0;
    for (const glm::vec3& p : points) {
      const glm::dvec3 d = glm::dvec3(p) - centre;
      r2 = std::max(r2, glm::dot(d, d));
    }
    return std::sqrt(r2);
  };
  // About the box's centre.
  glm::dvec3 lo(points.front()), hi(points.front());
  for (const glm::vec3& p : points) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const glm::dvec3 box_centre = 0.5 * (lo + hi);
  const double box_radius = radiusAbout(box_centre);
  // Ritter's: the sphere on a far pair, grown over the points outside it.
  const glm::dvec3 a = farthestFrom(glm::dvec3(points.front()));
  const glm::dvec3 b = farthestFrom(a);
  glm::dvec3 centre = 0.5 * (a + b);
  double radius = 0.5 * glm::distance(a, b);
  for (const glm::vec3& q : points) {
    const glm::dvec3 p(q);
    const double d = glm::distance(p, centre);
    if (d <= radius) continue;
    const double grown = 0.5 * (radius + d);
    centre += (grown - radius) / d * (p - centre);
    radius = grown;
  }
  // Rounding in the growth can leave a point a hair outside: the radius about the final centre.
  radius = radiusAbout(centre);
  const bool ritter = radius < box_radius;
  const glm::dvec3 c = ritter ? centre : box_centre;
  return glm::vec4(glm::vec3(c), static_cast<float>(ritter ? radius : box_radius));
}

std::vector<glm::vec4> occluderSpheres(const ObjectMesh& mesh, int clusters) {
  struct Tri {
    glm::dvec3 centre;
    double area;
  };
  std::vector<Tri> tris;
  for (const glm::uvec3& t : mesh.triangles) {
    if (t.x >= mesh.positions.size() || t.y >= mesh.positions.size() ||
        t.z >= mesh.positions.size()) {
      continue;
    }
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
    if (area > 0.0 && std::isfinite(area)) tris.push_back({(a + b + c) / 3.0, area});
  }
  std::vector<glm::vec4> out;
  if (tris.empty()) return out;
  // A compact object (a sphere, a ball-like chair) is one sphere: when the sphere of its area is
  // nearly its bounding sphere, more clusters only move the occlusion onto its surface.
  double total_area = 0.0;
  for (const Tri& t : tris) total_area += t.area;
  const double area_radius = std::sqrt(total_area / (4.0 * M_PI));
  const glm::vec4 bounding = enclosingSphere(mesh.positions);
  if (bounding.w <= 1.1 * area_radius) {
    return {glm::vec4(glm::vec3(bounding), static_cast<float>(area_radius))};
  }
  const int k = std::clamp(clusters, 1, static_cast<int>(tris.size()));
  // Seeds spread through the triangles in file order (deterministic), then Lloyd iterations.
  std::vector<glm::dvec3> centres;
  for (int i = 0; i < k; ++i) {
    centres.push_back(tris[static_cast<size_t>(i) * tris.size() / static_cast<size_t>(k)].centre);
  }
  std::vector<int> owner(tris.size(), 0);
  std::vector<glm::dvec3> sums(static_cast<size_t>(k));
  std::vector<double> areas(static_cast<size_t>(k));
  for (int iteration = 0; iteration < 10; ++iteration) {
    std::fill(sums.begin(), sums.end(), glm::dvec3(0.0));
    std::fill(areas.begin(), areas.end(), 0.0);
    for (size_t i = 0; i < tris.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const glm::dvec3 d = tris[i].centre - centres[static_cast<size_t>(c)];
        const double d2 = glm::dot(d, d);
        if (d2 < best) {
          best = d2;
          owner[i] = c;
        }
      }
      sums[static_cast<size_t>(owner[i])] += tris[i].area * tris[i].centre;
      areas[static_cast<size_t>(owner[i])] += tris[i].area;
    }
    for (int c = 0; c < k; ++c) {
      if (areas[static_cast<size_t>(c)] > 0.0) {
        centres[static_cast<size_t>(c)] =
            sums[static_cast<size_t>(c)] / areas[static_cast<size_t>(c)];
      }
    }
  }
  for (int c = 0; c < k; ++c) {
    const double a = areas[static_cast<size_t>(c)];
    if (a <= 0.0) continue;
    out.emplace_back(glm::vec3(centres[static_cast<size_t>(c)]),
                     static_cast<float>(std::sqrt(a / (4.0 * M_PI))));
  }
  return out;
}

ObjectGpuMesh::~ObjectGpuMesh() {
  if (!textures_.empty()) {
    glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
  }
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteBuffers(1, &shadow_vbo_);
  glDeleteBuffers(1, &shadow_ebo_);
  glDeleteVertexArrays(1, &shadow_vao_);
}

}  // namespace relume
