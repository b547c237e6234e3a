#pragma once
// Render mode's passes (issue 11; paper section 4.1): virtual objects drawn into the photograph,
// lit by the room, casting differential shadows onto the real surfaces.
//
// A frame renders two layers for a view from the probe centre, then composites them over the
// photograph:
//   1. object shadow maps: per important light (the first N), the virtual objects' depth seen
//      from the light, in a frustum fitted to the objects' bounding sphere (a 160-degree one
//      along the light's normal when the light lies inside that sphere);
//   2. overlay (4x multisampled): the room's depth, then the objects shaded (fast: the volume's
//      total irradiance; accurate: the volume without the important lights plus each light
//      with its real and virtual visibility; glossy from the photograph), resolved to
//      premultiplied colour and coverage: anti-aliased edges against the photograph;
//   3. shadow layer: on every visible real surface, the light the objects newly take away,
//      dL = rho / pi * sum_i E_i V_real,i B_virt,i, where V_real is the room's own visibility of
//      light i (so light that real geometry already blocks is not taken twice, and no shadow
//      reaches through a wall) and B_virt the fraction of light i the objects block, from its
//      shadow map with percentage-closer soft shadows (blocker search, then a filter as wide as
//      the penumbra the light's disk, foreshortened as the receiver sees it, gives at the
//      farthest blocker found); computed at 1 / shadow_scale of the view's pixels (the room's
//      surfaces there, without the objects and kept while the view stays; its lost indirect
//      light; then a pass per light over the room pixels its objects' outer penumbra can reach,
//      found with the stencil, reading V_real from the frame before where the view stayed) and
//      upsampled along the room's surfaces (the pixels where that fails evaluate the lights whose
//      map frustum reaches their 16x16 tile). The objects hide the indirect light as spheres seen
//      from the receiver, with the radiance (order-2 harmonics) arriving at each object's middle;
//      the important lights beyond the first N, which have no maps, are added to that radiance, so
//      they are hidden too, only more blurred;
//   4. composite: out = (1 - alpha) (photo - min(dL, photo)) + overlay, where photo is the
//      probe's radiance in the pixel's direction. Where nothing changed (alpha = 0, dL = 0) out
//      is the photograph bit for bit.
// The perspective composite is PanoramaRenderer's (it samples the photograph exactly as the
// viewer does); the lat-long panorama renders the layers into six cube faces and composites them
// per panorama pixel.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>

#include "reconstruct/probe/view_camera.h"
#include "reconstruct/scene/augmentation.h"
#include "render/panorama_renderer.h"
#include "render/render_scene.h"

namespace relume {

struct AugmentObject {
  const ObjectGpuMesh* mesh = nullptr;
  glm::mat4 world_from_object{1.0f};
};

struct AugmentSettings {
  /// Lights with shadow maps: -1 all of the scene's, else at most this many (>= 0); the others are
  /// hidden by the objects as the indirect light is (see 3. above).
  int lights = -1;
  ShadingMode mode = ShadingMode::kAccurate;
  /// The photograph alone (objects and their shadows left out): the window's before/after.
  bool before = false;
  /// Per light, the objects' shadow maps' size (each fitted around the objects' bounding
  /// sphere): against Cycles, the armchair's object error -3.3 % at 192 and -3.8 % at 128 (its
  /// own shadows), the sphere's shadow error 0.00252 and 0.00257; 128 drew the 32-light maps in
  /// 14 ms instead of 24 (llvmpipe).
  int shadow_resolution = 128;
  int samples = 4;  // multisampling of the overlay (1: off)
  /// The shadow layer's pixel in the view's pixels (1 to 8): the light lost in shadows is
  /// computed at 1 / scale of the view's resolution and upsampled along the room's surfaces,
  /// exactly where that fails (edges in the room, beside the objects). 0: automatic, from the
  /// view's angular resolution (resolvedShadowScale).
  int shadow_scale = 0;
  /// Soft shadows from each light's disk (percentage-closer soft shadows); false: each light a
  /// point at its centre with one shadow-map tap (hard shadows, the benchmark's baseline).
  bool soft_shadows = true;
};

/// GPU time per stage of the last frame (timer queries), milliseconds. `composite_ms` is the
/// panorama's composite; a perspective view's is PanoramaRenderer::draw, the viewer's own pass,
/// which is not timed here. A panorama's objects and shadows are its last face's (of six).
struct AugmentTimings {
  double shadow_maps_ms = 0.0, objects_ms = 0.0, shadows_ms = 0.0, composite_ms = 0.0;
  double total_ms = 0.0;
  int lights = 0;        // with shadows
  int shadow_scale = 0;  // the shadow layer's (resolvedShadowScale); 0: none drawn
};

/// The shadow layer's angular pixel that the automatic shadow scale keeps to at a view's centre,
/// degrees: the 400x400 view of 70 degrees at 1/2 (0.40 degrees), 1280x720 at 1/3 (0.33), the
/// panorama's cube faces at 1/2 (0.45 at 2048x1024, where the benchmark measures the shadow
/// error: its shadow pixel is the coarsest of the three).
inline constexpr double kAutoShadowPixelDeg = 0.35;

/// The shadow layer's pixel in the view's pixels for AugmentSettings::shadow_scale in a view of
/// `focal_pixels` (its height / 2 tan(fov_y / 2)): `shadow_scale` itself when it is 1 to 8, and
/// for 0 (automatic) the whole number nearest to kAutoShadowPixelDeg in the view's pixels, 1 to
/// 4, so that the shadows' detail and cost follow the view's angle, not its pixel count.
int resolvedShadowScale(int shadow_scale, double focal_pixels);

/// The layers of a perspective view, for PanoramaRenderer::draw (panorama_renderer.h).
using AugmentLayers = ViewLayers;

class AugmentRenderer {
 public:
  /// Needs a current GL 4.5 context; compiles and warms up the shaders.
  AugmentRenderer();
  ~AugmentRenderer();
  AugmentRenderer(const AugmentRenderer&) = delete;
  AugmentRenderer& operator=(const AugmentRenderer&) = delete;

  /// The layers of a perspective view from the probe centre, width x height. Empty layers (both
  /// 0) when there is nothing to draw: no object, or `before`.
  AugmentLayers renderLayers(const RenderScene& scene, const std::vector<AugmentObject>& objects,
                             const AugmentSettings& settings, const ViewCamera& camera, int width,
                             int height);

  /// The full lat-long panorama (width x height, probe frame as reconstruct/probe/latlong.h)
  /// into the bound framebuffer's viewport, linear radiance.
  void drawPanorama(const RenderScene& scene, const std::vector<AugmentObject>& objects,
                    const AugmentSettings& settings, int width, int height);

  const AugmentTimings& timings() const { return timings_; }
  /// Whether the last perspective view's lights' passes read each light's loss past the room
  /// (its reflectance, irradiance and visibility) kept from the frame before (the view
  /// unchanged: an object moving), rather than computing it.
  bool keptVisibility() const { return kept_visibility_; }

  /// Whether the shadow maps are drawn all at once (one layered framebuffer, each vertex picking
  /// its light's layer) where the driver can, and each object view's hidden light a cube at a
  /// time; false: a layer at a time, as on drivers without ARB_shader_viewport_layer_array (the
  /// two give the same maps and views).
  void setLayeredShadowMaps(bool on) { layered_maps_ = on; }
  bool layeredShadowMaps() const { return layered_maps_ && layered_map_program_ != 0; }

 private:
  struct Targets;
  /// A light's shadow map: the corners of its frustum within the room, an octagonal pyramid cut
  /// at the map's near plane and the room's far side (0-7 near, 8-15 far, in the same order),
  /// and its projection as the shaders take it (kCommonGlsl's ShadowMap).
  struct LightFrustum {
    std::array<glm::vec3, 16> corners{};
    glm::mat4 clip_from_world{1.0f};
    glm::vec4 params{0.0f}, eye{0.0f};
  };
  struct Face {
    glm::mat3 probe_from_view{1.0f};
    float tan_half_fov_y = 1.0f;
    int width = 1, height = 1;
  };
  /// What the room's surfaces in a face's shadow layer depend on (scene 0: none).
  struct FaceKey {
    uint64_t scene = 0;
    glm::mat3 probe_from_view{1.0f};
    float tan_half_fov_y = 0.0f;
    bool operator==(const FaceKey&) const = default;
  };
  void renderShadowMaps(const RenderScene& scene, const std::vector<AugmentObject>& objects,
                        int count, int resolution);
  void renderFace(const RenderScene& scene, const std::vector<AugmentObject>& objects,
                  const AugmentSettings& settings, int shadow_count, const Face& face,
                  Targets& targets);
  /// Makes targets' kept visibility hold the first shadow_count lights for `key`'s view (drawn
  /// now unless it already does); false where it would exceed kMaxKeptVisibilityTexels.
  bool keepVisibility(const RenderScene& scene, Targets& targets, const FaceKey& key,
                      int shadow_count, bool soft_shadows);
  /// The kept visibility's largest size, texels (16 bytes each, RGBA32F): 64 lights of a
  /// 1920x1080 view's shadow layer at the automatic 1/4, about 133 MB. Beyond it (a large view's
  /// shadow layer at full resolution) the lights' passes compute it every frame.
  static constexpr int64_t kMaxKeptVisibilityTexels = int64_t{480} * 270 * 64;
  void bindCommon(const RenderScene& scene, uint32_t program, int light_count, int shadow_count,
                  bool soft_shadows) const;
  /// Which of the first `shadow_count` lights' frusta reach each 16x16 tile of a view: a bit per
  /// light into the tile buffer; returns the grid (tiles a row, words a tile).
  glm::ivec2 lightTiles(const glm::mat4& clip_from_world, int width, int height, int shadow_count);
  /// Sets a light pass's light and map uniforms (kLightLossFragmentHead) in `program`, whose
  /// locations are `locations`.
  void setPassLight(uint32_t program, const std::array<int, 6>& locations, const RenderScene& scene,
                    int light) const;
  void beginTimers();
  void stamp(int index);
  void endTimers(int lights);

  // The objects' shading, [1] with the photograph's glossy reflection, [0] without.
  uint32_t fast_object_program_[2] = {0, 0}, accurate_object_program_[2] = {0, 0};
  uint32_t surface_program_ = 0, coverage_program_ = 0, room_surface_program_ = 0,
           indirect_loss_program_ = 0, visibility_program_ = 0, exact_program_ = 0,
           upsample_program_ = 0, depth_program_ = 0, volume_depth_program_ = 0, map_program_ = 0,
           panorama_program_ = 0, empty_vao_ = 0;
  uint32_t layered_map_program_ = 0;  // 0 where the driver cannot pick a layer per vertex
  bool layered_maps_ = true;
  uint32_t shadow_maps_ = 0, shadow_fbo_ = 0, shadow_buffer_ = 0;
  uint32_t occluder_buffer_ = 0, occluding_buffer_ = 0, object_views_ = 0;
  uint32_t hidden_program_ = 0, hidden_fbo_ = 0;  // object_views_' hidden light (gba)
  uint32_t layered_hidden_program_ = 0;  // the same a cube at a time (0: as layered_map_program_)
  uint32_t light_tile_buffer_ = 0, volume_buffer_ = 0, volume_vao_ = 0;
  // The lights' passes, [1] reading the kept visibility (Targets::visibility), [0] not.
  uint32_t light_loss_program_[2] = {0, 0}, light_loss_screen_program_[2] = {0, 0};
  std::array<int, 6> light_loss_locations_[2]{}, light_loss_screen_locations_[2]{};
  std::vector<LightFrustum> light_frusta_;  // of the last shadow maps
  int occluding_count_ = 0, object_views_layers_ = 0;
  int shadow_map_resolution_ = 0, shadow_map_layers_ = 0;
  std::unique_ptr<Targets> view_targets_, face_targets_;
  uint32_t face_overlay_ = 0, face_shadow_ = 0;
  int face_size_ = 0;
  uint32_t queries_[5] = {0, 0, 0, 0, 0};
  AugmentTimings timings_;
  bool kept_visibility_ = false;
};

}  // namespace relume
