#pragma once
// The irradiance volume (paper section 4.1, after Greger et al. 1998; issue 4 "Irradiance
// volume"): a regular grid over the room storing, per point, the irradiance for every normal
// direction, twice: from all light, and from all but the important lights (important_lights.h).
// A virtual object is lit from the first in the fast mode; in the accurate mode from the second
// plus the important lights recomputed with shadows, so moving shadows do not leak.
//
// Each point stores 9 spherical-harmonic coefficients per channel of the irradiance (order 2,
// the radiance's projection convolved with the clamped cosine, Ramamoorthi and Hanrahan 2001;
// its error against the exact irradiance is at most a few percent for smooth lighting and is
// reported by the tests for a lamp). The radiance arriving at a point is gathered by
// rays_per_point stratified rays over the sphere into the patches' scene; a ray that hits patch
// s brings L_s = B_s / pi. Small bright lamps catch only a few of those rays, so when the
// patches' geometry is given, the important lights' part of the first set is instead integrated
// over their area (important_samples stratified points per important patch, each with a shadow
// ray, weighted by its solid angle dA cos / r^2) and the sphere rays that hit them are dropped:
// each direction is counted by exactly one of the two estimators, as in the form factors. A grid
// point inside furniture (its rays hit back faces) or outside the room is marked and takes its
// values from its valid neighbours, so a lookup near a box never reads the dark inside.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/base/progress.h"
#include "reconstruct/base/result.h"
#include "reconstruct/radiometry/patches.h"
#include "reconstruct/radiometry/ray_scene.h"

namespace relume {

/// Order-2 spherical harmonics of an irradiance function: 9 RGB coefficients, in the usual
/// real basis order (l,m) = (0,0), (1,-1), (1,0), (1,1), (2,-2), (2,-1), (2,0), (2,1), (2,2).
using IrradianceSH = std::array<glm::vec3, 9>;

/// The irradiance for a unit normal from SH coefficients (already convolved with the cosine).
glm::vec3 evaluateIrradianceSH(const IrradianceSH& sh, const glm::dvec3& normal);

/// Adds to `sh` a small source seen in unit `direction`: its radiance times the solid angle it
/// subtends (E_lm += A_l L omega Y_lm(direction)).
void addSmallSourceSH(const glm::dvec3& direction, const glm::dvec3& radiance_solid_angle,
                      IrradianceSH* sh);

struct IrradianceVolumeOptions {
  /// Grid points per axis (>= 2 each).
  int resolution_x = 16, resolution_y = 16, resolution_z = 16;
  /// Rays per grid point (rounded up to a square for stratification).
  int rays_per_point = 1024;
  /// The grid spans the room's bounds shrunk by this much on every side, metres, so no point
  /// sits on a wall.
  double inset_m = 0.05;
  /// Area samples per important patch and grid point for the first set, when the patches are
  /// given (0: sphere rays only). Reduced to keep them under 2 * rays_per_point per point.
  int important_samples = 4;
  uint64_t seed = 1;

  bool check() const;
};

struct IrradianceVolume {
  glm::dvec3 origin{0.0};   // the first grid point, world metres
  glm::dvec3 spacing{1.0};  // between grid points per axis
  int nx = 0, ny = 0, nz = 0;
  std::vector<IrradianceSH> all;          // nx * ny * nz, x fastest
  std::vector<IrradianceSH> unimportant;  // the same without the important lights
  /// 1 where the point lies inside furniture or outside the room (values copied from neighbours).
  std::vector<uint8_t> invalid;
  int64_t rays_cast = 0;
  double milliseconds = 0.0;
  std::vector<std::string> warnings;

  int index(int x, int y, int z) const { return (z * ny + y) * nx + x; }
  glm::dvec3 point(int x, int y, int z) const { return origin + spacing * glm::dvec3(x, y, z); }
  /// The irradiance at a world point for a unit normal, trilinear between grid points (clamped
  /// to the grid's box); `unimportant_only` reads the second set.
  glm::vec3 irradiance(const glm::dvec3& point_in_world, const glm::dvec3& normal,
                       bool unimportant_only = false) const;
  /// The coefficients there, trilinear between grid points (clamped to the grid's box).
  IrradianceSH coefficients(const glm::dvec3& point_in_world, bool unimportant_only = false) const;
};

/// Computes the volume over [bounds_min, bounds_max] (the room, world metres). `radiosity` is B
/// per patch (index = the scene's triangle id); `important` marks the important lights' patches
/// (empty: none). `patches` (optional, indexed like `radiosity`) gives the important patches'
/// geometry for their area sampling. Errors on sizes that do not match, an empty box, or when
/// cancelled.
Expected<IrradianceVolume> computeIrradianceVolume(
    const RayScene& scene, const std::vector<glm::dvec3>& radiosity,
    const std::vector<uint8_t>& important, const glm::dvec3& bounds_min,
    const glm::dvec3& bounds_max, const IrradianceVolumeOptions& options,
    const ProgressFn& progress = {}, const std::vector<Patch>* patches = nullptr);

}  // namespace relume
