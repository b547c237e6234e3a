#pragma once
// Important lights (paper section 3.3; issue 4 "Important lights"): the patches, or clusters of
// adjacent patches, of highest flux phi = B A, as in progressive refinement radiosity. Shadows of
// virtual objects are cast from these, and their direct light is recomputed when objects move;
// all other light comes from the irradiance volume (irradiance_volume.h).
//
// Candidates are the emitters (reflectance.h); when no emitter was found, every patch. Adjacent
// candidates (sharing a corner) of one material are merged into one light. Each light's share of
// the direct irradiance is the power it delivers to all patches, sum_e A_e F(e, s) B_s over its
// patches s, divided by the same sum over all candidates. N is the user's, or automatically the
// smallest N whose lights together carry `flux_fraction` of it.
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/radiometry/form_factors.h"
#include "reconstruct/radiometry/patches.h"
#include "reconstruct/radiometry/reflectance.h"

namespace relume {

struct LightOptions {
  /// The number of important lights; 0 chooses it automatically from flux_fraction.
  int count = 0;
  /// Automatic N: the smallest N carrying at least this fraction of the direct irradiance.
  double flux_fraction = 0.9;
  /// Never more than this many lights (shadow volumes cost per light).
  int max_count = 32;
  /// Merge adjacent candidate patches of one material into one light.
  bool cluster = true;

  bool check() const;
};

struct ImportantLight {
  std::vector<int> patches;          // patch indices
  glm::dvec3 flux{0.0};              // sum of B A per channel (W-like units: radiance * pi * m^2)
  glm::dvec3 centroid{0.0};          // area-weighted, world metres
  glm::dvec3 normal{0.0, 0.0, 1.0};  // area-weighted, unit
  double area_m2 = 0.0;
  int material = -1;
  bool emitter = false;
  /// Its share of the direct irradiance, and the running total of the lights up to this one.
  double share = 0.0;
  double cumulative_share = 0.0;
};

struct ImportantLights {
  std::vector<ImportantLight> lights;       // by decreasing share
  std::vector<uint8_t> patch_is_important;  // per patch
  double carried_share = 0.0;               // of the direct irradiance, by the chosen lights
  int candidates = 0;                       // lights (clusters) before choosing N
  std::vector<std::string> notes;  // e.g. "no emitter was found: lights are the brightest patches"
};

/// Chooses the important lights.
ImportantLights findImportantLights(const PatchSet& patches, const ReflectanceResult& reflectance,
                                    const FormFactors& form_factors,
                                    const LightOptions& options = {});

/// Where a light is, as a user names it, seen from the probe: the surface it lies on (by its
/// normal: "ceiling", "floor" or "wall"), the direction from the probe in its own frame (ahead,
/// ahead right, right, ..., ahead left: eight sectors of 45 degrees, forward +Y), the
/// horizontal distance and the height above or below the probe centre:
/// "ceiling, ahead left, 2.1 m away, 1.2 m above the probe". A light straight above or below
/// the probe (within 0.1 m horizontally) has no direction: "ceiling, straight above, 1.2 m".
std::string lightPlace(const ImportantLight& light, const ProbePose& pose);

}  // namespace relume
