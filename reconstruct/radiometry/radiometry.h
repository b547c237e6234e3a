#pragma once
// The radiometry pipeline (DESIGN.md section 2, "Radiometry"; paper sections 3.2, 3.3 and the
// precomputation of 4.1): from the lat-long map and the room mesh, what every material is made
// of and where the light comes from.
//
//   subdivideAndObserve (patches.h)      patches, what the probe saw of each, adaptive refinement
//   computeFormFactors  (form_factors.h) sparse F with visibility; the bright patches by area
//   estimateReflectance (reflectance.h)  rho per material, emitters, hole filling (Table 1)
//   findImportantLights (important_lights.h)
//   computeIrradianceVolume (irradiance_volume.h)  twice: all light, all but the important lights
//
// One call runs them in order with progress and cancel; each step's time is kept, and every
// note a step makes is gathered for the user.
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/base/progress.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/radiometry/form_factors.h"
#include "reconstruct/radiometry/important_lights.h"
#include "reconstruct/radiometry/irradiance_volume.h"
#include "reconstruct/radiometry/patches.h"
#include "reconstruct/radiometry/reflectance.h"

namespace relume {

struct RadiometryOptions {
  PatchOptions patches;
  ObserveOptions observe;
  FormFactorOptions form_factors;
  /// Seen patches whose luminance radiosity exceeds this multiple of the seen patches'
  /// area-weighted median are integrated as explicit sources (form_factors.h).
  double explicit_source_ratio = 4.0;
  ReflectanceOptions reflectance;
  LightOptions lights;
  bool compute_volume = true;
  IrradianceVolumeOptions volume;

  bool check() const;
};

struct RadiometryTimings {
  double patches_ms = 0.0, form_factors_ms = 0.0, reflectance_ms = 0.0, lights_ms = 0.0,
         volume_ms = 0.0, total_ms = 0.0;
};

struct Radiometry {
  ObservedPatches observed;  // patches, their ray scene, what the probe saw
  FormFactors form_factors;
  ReflectanceResult reflectance;
  ImportantLights lights;
  std::optional<IrradianceVolume> volume;
  RadiometryTimings timings;
  /// Every step's warnings and notes, in order.
  std::vector<std::string> notes;
};

/// Runs the whole pipeline. `bounds_min/max` bound the irradiance volume (the room). Errors from
/// any step (with the step named), or kCancelledMessage.
Expected<Radiometry> estimateRadiometry(const RoomMesh& mesh, const EnvironmentMap& map,
                                        const ProbePose& pose, const glm::dvec3& bounds_min,
                                        const glm::dvec3& bounds_max,
                                        const RadiometryOptions& options,
                                        const ProgressFn& progress = {});

/// The report `relume estimate --report` writes (docs/project-format.md, "Estimate report"):
/// per-material reflectances with their spread, the iterations' table, emitters, important
/// lights, counts, timings and notes.
std::string radiometryReportJson(const Radiometry& radiometry,
                                 const std::vector<MaterialGroup>& materials);

}  // namespace relume
