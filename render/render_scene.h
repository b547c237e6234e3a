#pragma once
// The read-only render scene of an augmentation session (DESIGN.md section 3, render mode): the
// GPU copy of what the estimate knows of the real room, built once after the estimate and shared
// by every frame: the room's triangles with their reflectance, the photograph as a float
// lat-long texture, the irradiance volume (both sets), and the important lights with the real
// room's shadow maps of each. Virtual objects are separate (ObjectGpuMesh): they change while the
// room does not.
//
// Lights: each important light (reconstruct/radiometry/important_lights.h) is a cluster of
// patches, kept on the GPU as a disk of its area at its centroid facing its normal, with the
// radiance L = flux / (pi A) it sends. Its irradiance at a receiver is the disk's on-axis form,
// L A cos_r cos_l / (d^2 + A / pi), exact on the axis of a disk and finite as d goes to 0.
//
// Real shadows: per light a distance cube map of the room seen from the light (rendered once, a
// cube-map array); a receiver is lit by the light where its distance to it is not beyond the
// map's, filtered over a few taps so the test is not a hard step.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"
#include "reconstruct/model/object_mesh.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/radiometry/radiometry.h"

namespace relume {

/// An important light as the renderer sees it.
struct RenderLight {
  glm::vec3 centre{0.0f};  // world metres, on the emitting surface
  glm::vec3 normal{0.0f, 0.0f, -1.0f};
  float area_m2 = 0.0f;
  glm::vec3 radiance{0.0f};  // L = flux / (pi A), per channel
};

/// The renderer's light list from an estimate: its important lights in order of share.
std::vector<RenderLight> renderLights(const ImportantLights& lights);

/// The irradiance of a disk light at a receiver (point, unit normal), the formula the shaders use.
glm::vec3 diskLightIrradiance(const RenderLight& light, const glm::vec3& point,
                              const glm::vec3& normal);

struct RenderSceneOptions {
  int real_shadow_resolution = 256;  // per cube face
};

class RenderScene {
 public:
  /// Needs a current GL 4.5 context. `latlong` is the probe's map (probe frame), `pose` where it
  /// was taken. The radiometry must come from this mesh (its volume present). Errors name what
  /// is missing or cannot be uploaded.
  static Expected<std::unique_ptr<RenderScene>> build(const RoomMesh& mesh,
                                                      const Radiometry& radiometry,
                                                      const Image& latlong, const ProbePose& pose,
                                                      const RenderSceneOptions& options = {});
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  const ProbePose& pose() const { return pose_; }
  const std::vector<RenderLight>& lights() const { return lights_; }
  int lightCount() const { return static_cast<int>(lights_.size()); }
  int mapWidth() const { return map_width_; }
  int mapHeight() const { return map_height_; }
  glm::vec3 boundsMin() const { return bounds_min_; }
  glm::vec3 boundsMax() const { return bounds_max_; }
  int roomTriangles() const { return room_vertex_count_ / 3; }
  double buildMilliseconds() const { return build_ms_; }
  /// Unique among the scenes this process builds (what a renderer keeps of a scene's view is
  /// keyed by it: a new scene at the same address is still new).
  uint64_t id() const { return id_; }

  // For render/ passes.
  uint32_t latlongTexture() const { return latlong_; }
  uint32_t volumeTexture() const { return volume_; }
  uint32_t lightBuffer() const { return light_buffer_; }
  uint32_t realShadowTexture() const { return real_shadows_; }
  /// Draws the room's triangles (attributes 0 position, 1 normal, 2 reflectance), `instances`
  /// times (gl_InstanceID).
  void drawRoom(int instances = 1) const;
  /// The room's distance from each eye, in layers 6 e .. 6 e + 5 of `cube_array` (a float
  /// cube-map array, resolution per face; its red channel where other channels are masked off
  /// with glColorMask): the real shadow maps, and what each virtual object sees.
  Status renderRoomDistances(const std::vector<glm::vec3>& eyes, uint32_t cube_array,
                             int resolution) const;
  /// The camera of cube face `face` (GL's order +X, -X, +Y, -Y, +Z, -Z) that renderRoomDistances
  /// draws with: a texel at normalised device x, y of the face looks along
  /// forward + x right + y up.
  struct CubeFace {
    glm::vec3 forward, up, right;
  };
  static CubeFace cubeFace(int face);
  glm::ivec3 volumeSize() const { return volume_size_; }
  glm::vec3 volumeOrigin() const { return volume_origin_; }
  glm::vec3 volumeSpacing() const { return volume_spacing_; }
  /// The volume's coefficients at a world point, as the shaders' lookup gives them (trilinear,
  /// clamped to the grid): for what is constant over a draw, read once on the CPU.
  IrradianceSH volumeCoefficients(const glm::vec3& point, bool unimportant_only) const {
    return volume_data_.coefficients(glm::dvec3(point), unimportant_only);
  }

 private:
  RenderScene() = default;
  Status uploadRoom(const RoomMesh& mesh, const Radiometry& radiometry);
  Status uploadVolume(const IrradianceVolume& volume);
  Status uploadLights();
  Status renderRealShadows(int resolution);

  ProbePose pose_;
  std::vector<RenderLight> lights_;
  int map_width_ = 0, map_height_ = 0;
  glm::vec3 bounds_min_{0.0f}, bounds_max_{0.0f};
  uint32_t latlong_ = 0, volume_ = 0, light_buffer_ = 0, real_shadows_ = 0;
  uint32_t room_vao_ = 0, room_vbo_ = 0, distance_program_ = 0;
  uint32_t layered_distance_program_ = 0;  // 0 where the driver cannot pick a layer per vertex
  int room_vertex_count_ = 0;
  glm::ivec3 volume_size_{0};
  glm::vec3 volume_origin_{0.0f}, volume_spacing_{1.0f};
  IrradianceVolume volume_data_;  // the uploaded volume, for volumeCoefficients
  double build_ms_ = 0.0;
  uint64_t id_ = 0;
};

/// A virtual object's mesh on the GPU (one vertex buffer, one draw range per material).
class ObjectGpuMesh {
 public:
  /// Needs a current GL context. Errors when the mesh is empty or a texture cannot be uploaded.
  static Expected<std::unique_ptr<ObjectGpuMesh>> upload(const ObjectMesh& mesh);
  ~ObjectGpuMesh();
  ObjectGpuMesh(const ObjectGpuMesh&) = delete;
  ObjectGpuMesh& operator=(const ObjectGpuMesh&) = delete;

  struct Range {
    int first = 0, count = 0;  // vertices
    glm::vec3 diffuse{0.8f}, specular{0.0f};
    float roughness = 1.0f;
    uint32_t texture = 0;  // 0: none
  };
  const std::vector<Range>& ranges() const { return ranges_; }
  uint32_t vao() const { return vao_; }
  int triangleCount() const { return vertex_count_ / 3; }
  /// The shadow proxy (object_mesh.h ShadowProxy): attribute 0 its positions, indexed.
  uint32_t shadowVao() const { return shadow_vao_; }
  int shadowIndexCount() const { return shadow_index_count_; }
  double shadowProxyError() const { return shadow_proxy_error_m_; }
  /// The proxy is closed and turned outward (isClosedOutward): from a point outside it, its
  /// faces turned away are hidden, and its shadow maps cull them.
  bool shadowProxyClosed() const { return shadow_proxy_closed_; }
  /// Bounds in the object frame, and a sphere around the mesh and its shadow proxy (xyz
  /// centre, w radius; enclosingSphere): what the lights' shadow maps are fitted to.
  glm::vec3 boundsMin() const { return bounds_min_; }
  glm::vec3 boundsMax() const { return bounds_max_; }
  glm::vec4 boundingSphere() const { return bounding_sphere_; }
  /// Spheres standing in for the object when it blocks the room's indirect light (object frame:
  /// xyz centre, w radius): its triangles in up to kMaxOccluders area-weighted clusters, each a
  /// sphere of the cluster's mean projected area (a quarter of its surface, Cauchy's formula
  /// for convex bodies), and the surface's area-weighted mean albedo.
  static constexpr int kMaxOccluders = 16;
  const std::vector<glm::vec4>& occluders() const { return occluders_; }
  glm::vec3 meanAlbedo() const { return mean_albedo_; }

 private:
  ObjectGpuMesh() = default;
  uint32_t vao_ = 0, vbo_ = 0;
  int vertex_count_ = 0;
  uint32_t shadow_vao_ = 0, shadow_vbo_ = 0, shadow_ebo_ = 0;
  int shadow_index_count_ = 0;
  double shadow_proxy_error_m_ = 0.0;
  bool shadow_proxy_closed_ = false;
  std::vector<Range> ranges_;
  std::vector<uint32_t> textures_;
  glm::vec3 bounds_min_{0.0f}, bounds_max_{0.0f};
  glm::vec4 bounding_sphere_{0.0f};
  std::vector<glm::vec4> occluders_;
  glm::vec3 mean_albedo_{0.0f};
};

/// A sphere around every point (xyz centre, w radius; all zero without points): the smaller of
/// the one about the points' box centre and Ritter's (a far pair's sphere, grown to take in each
/// point outside it), whose radius is within about a fifth of the smallest sphere's. Exact for
/// points on a sphere, and for a box's corners.
glm::vec4 enclosingSphere(const std::vector<glm::vec3>& points);

/// The occluder spheres of a mesh (ObjectGpuMesh::occluders): k-means of the triangles'
/// centroids weighted by area, `clusters` at most; a cluster of area A becomes a sphere of
/// radius sqrt(A / (4 pi)) at its centroid. A compact mesh, whose enclosing sphere is within 1.1
/// of the sphere of its area (a ball), is that one sphere.
std::vector<glm::vec4> occluderSpheres(const ObjectMesh& mesh, int clusters);

}  // namespace relume
