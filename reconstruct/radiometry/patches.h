#pragma once
// Patches and what the probe saw of them (paper section 3.2; issue 4 "Patches", "What the probe
// saw").
//
// Every face of the room mesh is split into patches under an area threshold, then refined only
// where the photograph's radiance varies across a patch (a shadow edge, a lamp): flat evenly lit
// walls stay coarse, so the model holds only what the scene needs. For every patch the probe's
// view gives the fraction of its area visible from the probe centre and its mean radiance L from
// the lat-long map (solid-angle weighted, visible pixels only); its radiosity is B = pi L.
//
// How: each lat-long pixel's ray from the probe centre is cast once into the patches' RayScene
// (patch id per triangle); the pixel's solid angle and radiance go to the patch it hits. The
// visible fraction is measured apart from the pixels, by stratified points on the patch with a
// shadow ray to the probe centre, so small or distant patches that catch few pixels still get an
// exact visibility. Refinement reuses the pixels' hit points (a split patch hands each hit point
// to the child that contains it) and casts visibility rays only for the new patches.
#include <array>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/progress.h"
#include "reconstruct/base/result.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/probe/probe_mapping.h"
#include "reconstruct/radiometry/ray_scene.h"

namespace relume {

/// A planar convex patch: a triangle or a quadrilateral, corners counter-clockwise seen from its
/// front (the side its normal points to, into the room).
struct Patch {
  std::array<glm::dvec3, 4> corners{};
  int corner_count = 4;  // 3 or 4
  glm::dvec3 centre{0.0};
  glm::dvec3 normal{0.0, 0.0, 1.0};  // unit
  double area_m2 = 0.0;
  int face = -1;       // the RoomMesh face it lies in (OpenMesh face index)
  int material = -1;   // index into RoomMesh::materials
  int primitive = -1;  // the face's primitive id (-1 for an imported mesh)
  int level = 0;       // 0: from the area threshold; each refinement adds 1
};

struct PatchOptions {
  /// The first subdivision's area threshold, m^2 (paper 3.3: "based on an area threshold").
  /// Quads become a grid of near-square cells, other faces triangles split 4 to 1.
  double max_area_m2 = 0.05;
  /// Refinement never makes patches smaller than this, m^2.
  double min_area_m2 = 0.003;
  /// A seen patch is split in four when its pixels' luminance varies more than this across it
  /// (coefficient of variation, solid-angle weighted): shadow edges and lamps.
  double refine_contrast = 0.25;
  /// A patch needs at least this many pixels for its variation to be judged.
  int refine_min_pixels = 8;
  int max_refine_levels = 3;
  /// Refusal above this many patches (a threshold far too small for the room).
  int max_patches = 200000;

  bool check() const;
};

struct PatchSet {
  std::vector<Patch> patches;
  double total_area_m2 = 0.0;
  int refined = 0;  // patches that were split by refinement
  std::vector<std::string> warnings;

  int size() const { return static_cast<int>(patches.size()); }
};

/// Splits every face of the mesh into patches of at most options.max_area_m2 (no refinement).
/// Errors when a face is not planar and convex, or the count would exceed max_patches.
Expected<PatchSet> subdivideFaces(const RoomMesh& mesh, const PatchOptions& options);

/// Splits a patch in four (a quad into 2 x 2, a triangle at its edge midpoints), level + 1.
std::array<Patch, 4> splitPatch(const Patch& patch);

/// The patches' triangles for ray casting, each with its patch index as id.
Expected<RayScene> buildPatchScene(const PatchSet& patches);

/// Where the probe was and how it was turned: probe-frame directions go to the world by
/// world_from_probe (reconstruct/probe/latlong.h: probe frame +Z up, +Y forward).
struct ProbePose {
  glm::dvec3 centre_in_world{0.0, 0.0, 1.0};
  glm::dmat3 world_from_probe{1.0};
};

struct PatchObservation {
  /// Fraction of the patch's area with an unobstructed line to the probe centre, on its front.
  double visible_fraction = 0.0;
  /// Mean radiance of the pixels whose rays hit the patch, weighted by solid angle (linear RGB).
  glm::dvec3 radiance{0.0};
  double solid_angle_sr = 0.0;  // of those pixels
  int pixels = 0;
  /// Coefficient of variation of those pixels' luminance (0 with fewer than 2 pixels).
  double luminance_cv = 0.0;
  /// Cosine between the patch normal and the direction to the probe at its centre (negative when
  /// the probe is behind it): near 0 the patch is seen only at a grazing angle.
  double view_cos = 0.0;

  /// The probe saw it: some of it is visible and it caught pixels.
  bool seen() const { return visible_fraction > 0.0 && pixels > 0; }
};

struct ObserveOptions {
  /// Stratified visibility samples per patch (rounded up to a square).
  int visibility_samples = 16;
  /// Pixels whose map confidence is below this are not used (the mirror ball's blind spot).
  float min_confidence = 0.5f;
  /// Rays per pixel per axis (1: the pixel centre).
  int pixel_supersampling = 1;

  bool check() const;
};

struct Observation {
  std::vector<PatchObservation> patches;  // one per patch
  /// Solid angle of used pixels whose ray hit nothing or hit a face from behind (an open or
  /// badly oriented mesh), sr, and of pixels left out for low confidence.
  double missed_solid_angle_sr = 0.0;
  double unused_solid_angle_sr = 0.0;
  std::vector<std::string> warnings;  // e.g. "12% of the probe's view hits no face: ..."
};

/// Observes `patches` (with their ray scene) from the probe. The map is a lat-long map
/// (EnvironmentMap::radiance, any size). Errors on an empty map or a probe centre outside every
/// face's front (behind a wall, inside a box), and when cancelled.
Expected<Observation> observePatches(const PatchSet& patches, const RayScene& scene,
                                     const EnvironmentMap& map, const ProbePose& pose,
                                     const ObserveOptions& options,
                                     const ProgressFn& progress = {});

/// Patches, their scene and their observation after adaptive refinement.
struct ObservedPatches {
  PatchSet patches;
  RayScene scene;
  Observation observation;
};

/// subdivideFaces, then observePatches, then up to max_refine_levels rounds of refinement of
/// the seen patches whose radiance varies (PatchOptions::refine_contrast) down to min_area_m2.
Expected<ObservedPatches> subdivideAndObserve(const RoomMesh& mesh, const EnvironmentMap& map,
                                              const ProbePose& pose,
                                              const PatchOptions& patch_options,
                                              const ObserveOptions& observe_options,
                                              const ProgressFn& progress = {});

}  // namespace relume
