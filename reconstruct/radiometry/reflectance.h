#pragma once
// Reflectance of every material, emitters and hole filling (paper section 3.2, EQ1-EQ3, and its
// five-step iteration; issue 4 "Reflectance", "Hole filling").
//
// A patch the probe saw has its radiosity from the photograph (B = pi L); its irradiance is
// gathered from every patch (EQ3, form_factors.h), and rho = B / E per channel. Each material
// group's reflectance is a robust average of its patches' rho weighted by visible area
// (weighted median, then Huber-weighted mean about it), over the patches that vote: seen enough,
// not at a grazing angle, with irradiance well above zero. A patch brighter than any reflectance
// can explain (rho above ReflectanceOptions::emitter_reflectance) is an emitter: its emitted
// radiance is L - rho_material E / pi, and it does not vote.
//
// Hole filling (paper 3.2, steps 1-5): patches the probe never saw get their material's
// reflectance and a radiosity B = rho E from the irradiance of the current estimate of every
// patch; with those, the seen patches' irradiance (and so their rho) is gathered again; repeat
// until no material's reflectance changes by more than `tolerance`. Every iteration's table of
// material reflectances is kept (the paper's Table 1).
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/radiometry/form_factors.h"
#include "reconstruct/radiometry/patches.h"

namespace relume {

struct ReflectanceOptions {
  /// A patch's B comes from the photograph when at least this fraction of it is visible (and it
  /// caught pixels); below, it is hidden and filled.
  double min_observed_fraction = 0.05;
  /// A patch votes for its material's reflectance when at least this fraction of it is visible,
  /// ...
  double min_vote_fraction = 0.5;
  /// ... it is seen at least this steeply (cosine to the probe; grazing pixels mix neighbours)
  double min_vote_view_cos = 0.15;
  /// ... and its irradiance (luminance) is at least this fraction of the area-weighted median
  /// irradiance of the seen patches.
  double min_vote_irradiance = 0.02;
  /// A seen patch whose luminance reflectance B/E exceeds this is an emitter (no surface
  /// reflects more than it receives; the margin covers noise).
  double emitter_reflectance = 1.5;
  /// Huber threshold of the robust average, in robust standard deviations (MAD * 1.4826).
  double huber_k = 1.5;
  /// Hole filling stops when no material's reflectance (any channel) changes more than this...
  double tolerance = 1e-3;
  /// ... or after this many iterations (1: the paper's first iteration only, no filling).
  int max_iterations = 20;
  /// The reflectance given to a material no patch votes for (with a note), per channel.
  glm::dvec3 unknown_reflectance{0.5};

  bool check() const;
};

enum class PatchRole {
  kSeen,     // radiosity from the photograph; may vote
  kHidden,   // radiosity filled by hole filling, B = rho_material E
  kEmitter,  // seen, and brighter than any reflectance explains
};
const char* patchRoleName(PatchRole role);  // "seen", "hidden", "emitter"

struct PatchRadiometry {
  PatchRole role = PatchRole::kHidden;
  bool voted = false;          // counted in its material's average (last iteration)
  glm::dvec3 radiosity{0.0};   // B (final: photograph for seen, rho E for hidden)
  glm::dvec3 irradiance{0.0};  // E (final)
  glm::dvec3 irradiance_sigma{0.0};
  glm::dvec3 reflectance{
      0.0};  // B/E for seen patches (0 where E vanishes); the material's for hidden
  glm::dvec3 emitted_radiance{0.0};  // emitters only: L - rho E / pi, clamped at 0
};

struct MaterialReflectance {
  glm::dvec3 reflectance{0.0};     // final, per channel
  glm::dvec3 spread{0.0};          // robust standard deviation of the voters' rho
  glm::dvec3 standard_error{0.0};  // spread / sqrt(effective voter count)
  int voters = 0;
  double voting_area_m2 = 0.0;
  double visible_area_m2 = 0.0;  // sum of area * visible fraction over all its patches
  double total_area_m2 = 0.0;
  int emitter_patches = 0;
  /// False when no patch voted: reflectance is unknown_reflectance (or, for a material whose
  /// seen patches are all emitters, 0), and `note` says why.
  bool estimated = false;
  std::string note;
};

/// One row of the paper's Table 1: every material's reflectance after an iteration.
struct HoleFillIteration {
  std::vector<glm::dvec3> reflectance;  // per material
  double max_change = 0.0;              // largest change from the previous iteration (any channel)
};

struct ReflectanceResult {
  std::vector<PatchRadiometry> patches;
  std::vector<MaterialReflectance> materials;
  std::vector<HoleFillIteration> iterations;  // at least one
  bool converged = false;
  double final_change = 0.0;
  std::vector<int> emitters;  // patch indices
  /// Things the user should know: no emitter seen, a material with no voter, a large hidden
  /// area, irradiance that vanishes for seen patches, ...
  std::vector<std::string> notes;
  double milliseconds = 0.0;
};

/// Estimates every material's reflectance. `material_count` is the number of material groups
/// (patch material indices must be below it). Never produces NaN.
ReflectanceResult estimateReflectance(const PatchSet& patches, const Observation& observation,
                                      const FormFactors& form_factors, int material_count,
                                      const ReflectanceOptions& options = {});

}  // namespace relume
