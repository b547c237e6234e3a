// The radiometry pipeline (radiometry.h): the steps in order, their times and notes, and the
// estimate report.
#include "reconstruct/radiometry/radiometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include <nlohmann/json.hpp>

#include "reconstruct/base/image.h"

namespace relume {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

/// Maps a step's own progress [0,1] into its slice [lo, hi] of the whole run.
ProgressFn slice(const ProgressFn& progress, double lo, double hi) {
  if (!progress) return {};
  return [progress, lo, hi](double f, std::string_view stage) {
    return progress(lo + (hi - lo) * std::clamp(f, 0.0, 1.0), stage);
  };
}

/// Prefixes a step's error with the step's name (the cancel message stays as it is, so callers
/// can tell a cancel from a failure).
Error stepError(const char* step, const Error& error) {
  if (error.message == kCancelledMessage) return error;
  return Error{std::string(step) + ": " + error.message};
}

void addNotes(std::vector<std::string>& out, const char* step,
              const std::vector<std::string>& notes) {
  const std::string prefix = std::string(step) + ": ";
  for (const std::string& n : notes) {
    // Some steps name themselves already ("irradiance volume: 480 of ..."): keep one name.
    out.push_back(n.rfind(prefix, 0) == 0 ? n : prefix + n);
  }
}

/// The bright seen patches that form factors integrate by area sampling: luminance radiosity
/// above `ratio` times the area-weighted median of the seen patches, at most kMaxSources of them
/// (the brightest), so a scene of many mid-bright patches does not turn into O(n^2) shadow rays.
std::vector<int> explicitSources(const PatchSet& patches, const Observation& observation,
                                 double ratio) {
  constexpr size_t kMaxSources = 256;
  std::vector<std::pair<double, double>> lum_area;  // (luminance B, visible area)
  for (int i = 0; i < patches.size(); ++i) {
    const PatchObservation& o = observation.patches[static_cast<size_t>(i)];
    if (!o.seen()) continue;
    lum_area.emplace_back(kPi * luminance(o.radiance),
                          patches.patches[static_cast<size_t>(i)].area_m2 * o.visible_fraction);
  }
  if (lum_area.empty()) return {};
  std::sort(lum_area.begin(), lum_area.end());
  const double total =
      std::accumulate(lum_area.begin(), lum_area.end(), 0.0,
                      [](double a, const std::pair<double, double>& p) { return a + p.second; });
  double acc = 0.0, median = lum_area.back().first;
  for (const auto& [lum, area] : lum_area) {
    acc += area;
    if (acc >= 0.5 * total) {
      median = lum;
      break;
    }
  }
  const double threshold = ratio * median;
  std::vector<std::pair<double, int>> bright;
  for (int i = 0; i < patches.size(); ++i) {
    const PatchObservation& o = observation.patches[static_cast<size_t>(i)];
    const double b = kPi * luminance(o.radiance);
    if (o.seen() && b > threshold && b > 0.0) {
      bright.emplace_back(b * patches.patches[static_cast<size_t>(i)].area_m2, i);
    }
  }
  std::sort(bright.begin(), bright.end(), std::greater<>());
  if (bright.size() > kMaxSources) bright.resize(kMaxSources);
  std::vector<int> out;
  for (const auto& [flux, i] : bright) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

bool RadiometryOptions::check() const {
  return patches.check() && observe.check() && form_factors.check() && reflectance.check() &&
         lights.check() && (!compute_volume || volume.check()) && explicit_source_ratio > 0.0 &&
         std::isfinite(explicit_source_ratio);
}

Expected<Radiometry> estimateRadiometry(const RoomMesh& mesh, const EnvironmentMap& map,
                                        const ProbePose& pose, const glm::dvec3& bounds_min,
                                        const glm::dvec3& bounds_max,
                                        const RadiometryOptions& options,
                                        const ProgressFn& progress) {
  RELUME_REQUIRE(options.check(), "estimateRadiometry: options out of range");
  const Clock::time_point t_start = Clock::now();
  Radiometry out;
  // The slices of the progress bar follow the steps' usual share of the time.
  const double volume_share = options.compute_volume ? 0.3 : 0.0;
  const double ff_end = 0.35 + 0.3 * (1.0 - volume_share);

  // 1. Patches and what the probe saw of them (paper 3.2), refined where the radiance varies.
  Clock::time_point t0 = Clock::now();
  Expected<ObservedPatches> observed = subdivideAndObserve(
      mesh, map, pose, options.patches, options.observe, slice(progress, 0.0, 0.35));
  if (!observed) return stepError("patches", observed.error());
  out.observed = std::move(observed.value());
  out.timings.patches_ms = msSince(t0);
  addNotes(out.notes, "patches", out.observed.patches.warnings);
  addNotes(out.notes, "probe", out.observed.observation.warnings);

  // 2. Form factors with visibility (EQ3), the bright patches by area sampling.
  t0 = Clock::now();
  const std::vector<int> sources = explicitSources(out.observed.patches, out.observed.observation,
                                                   options.explicit_source_ratio);
  Expected<FormFactors> ff =
      computeFormFactors(out.observed.patches, out.observed.scene, sources, options.form_factors,
                         slice(progress, 0.35, ff_end));
  if (!ff) return stepError("form factors", ff.error());
  out.form_factors = std::move(ff.value());
  out.timings.form_factors_ms = msSince(t0);
  addNotes(out.notes, "form factors", out.form_factors.warnings);

  // 3. Reflectance per material, emitters, hole filling (EQ1/EQ3 and the five steps).
  t0 = Clock::now();
  if (!reportProgress(progress, ff_end, "reflectance")) return Error{kCancelledMessage};
  out.reflectance =
      estimateReflectance(out.observed.patches, out.observed.observation, out.form_factors,
                          static_cast<int>(mesh.materials.size()), options.reflectance);
  out.timings.reflectance_ms = msSince(t0);
  addNotes(out.notes, "reflectance", out.reflectance.notes);

  // 4. Important lights (3.3).
  t0 = Clock::now();
  out.lights =
      findImportantLights(out.observed.patches, out.reflectance, out.form_factors, options.lights);
  out.timings.lights_ms = msSince(t0);
  addNotes(out.notes, "lights", out.lights.notes);

  // 5. The irradiance volume (4.1): all light, and all but the important lights.
  if (options.compute_volume) {
    t0 = Clock::now();
    std::vector<glm::dvec3> radiosity(out.reflectance.patches.size());
    for (size_t i = 0; i < radiosity.size(); ++i) {
      radiosity[i] = out.reflectance.patches[i].radiosity;
    }
    Expected<IrradianceVolume> volume = computeIrradianceVolume(
        out.observed.scene, radiosity, out.lights.patch_is_important, bounds_min, bounds_max,
        options.volume, slice(progress, ff_end, 1.0), &out.observed.patches.patches);
    if (!volume) return stepError("irradiance volume", volume.error());
    out.volume = std::move(volume.value());
    out.timings.volume_ms = msSince(t0);
    addNotes(out.notes, "irradiance volume", out.volume->warnings);
  }
  if (!reportProgress(progress, 1.0, "done")) return Error{kCancelledMessage};
  out.timings.total_ms = msSince(t_start);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The report

namespace {

using json = nlohmann::ordered_json;

json rgb(const glm::dvec3& c) { return json::array({c.r, c.g, c.b}); }

}  // namespace

std::string radiometryReportJson(const Radiometry& r, const std::vector<MaterialGroup>& materials) {
  json report;
  report["format"] = "relume-estimate-report";
  report["version"] = 1;
  const PatchSet& patches = r.observed.patches;
  json counts;
  counts["patches"] = patches.size();
  counts["refined"] = patches.refined;
  int seen = 0, hidden = 0;
  double hidden_area = 0.0;
  for (int i = 0; i < patches.size(); ++i) {
    const PatchRadiometry& p = r.reflectance.patches[static_cast<size_t>(i)];
    if (p.role == PatchRole::kHidden) {
      ++hidden;
      hidden_area += patches.patches[static_cast<size_t>(i)].area_m2;
    } else {
      ++seen;
    }
  }
  counts["seen_patches"] = seen;
  counts["hidden_patches"] = hidden;
  counts["total_area_m2"] = patches.total_area_m2;
  counts["hidden_area_m2"] = hidden_area;
  counts["form_factor_entries"] = r.form_factors.matrix.nonZeros();
  counts["rays_per_patch"] = r.form_factors.rays_per_patch;
  counts["rays_cast"] = r.form_factors.rays_cast;
  report["counts"] = counts;

  json mats = json::array();
  for (size_t m = 0; m < r.reflectance.materials.size(); ++m) {
    const MaterialReflectance& mr = r.reflectance.materials[m];
    json j;
    j["index"] = m;
    j["name"] = m < materials.size() ? materials[m].name : "material " + std::to_string(m);
    j["reflectance"] = rgb(mr.reflectance);
    j["spread"] = rgb(mr.spread);
    j["standard_error"] = rgb(mr.standard_error);
    j["estimated"] = mr.estimated;
    j["voters"] = mr.voters;
    j["voting_area_m2"] = mr.voting_area_m2;
    j["visible_area_m2"] = mr.visible_area_m2;
    j["total_area_m2"] = mr.total_area_m2;
    j["emitter_patches"] = mr.emitter_patches;
    if (!mr.note.empty()) j["note"] = mr.note;
    mats.push_back(j);
  }
  report["materials"] = mats;

  json iterations = json::array();
  for (const HoleFillIteration& it : r.reflectance.iterations) {
    json j;
    json table = json::array();
    for (const glm::dvec3& c : it.reflectance) table.push_back(rgb(c));
    j["reflectance"] = table;
    j["max_change"] = it.max_change;
    iterations.push_back(j);
  }
  json hole;
  hole["iterations"] = iterations;
  hole["converged"] = r.reflectance.converged;
  hole["final_change"] = r.reflectance.final_change;
  report["hole_filling"] = hole;

  json emitters = json::array();
  for (int e : r.reflectance.emitters) {
    const Patch& p = patches.patches[static_cast<size_t>(e)];
    json j;
    j["patch"] = e;
    j["material"] = p.material;
    j["centre"] = rgb(p.centre);
    j["area_m2"] = p.area_m2;
    j["emitted_radiance"] = rgb(r.reflectance.patches[static_cast<size_t>(e)].emitted_radiance);
    emitters.push_back(j);
  }
  report["emitters"] = emitters;

  json lights = json::array();
  for (const ImportantLight& l : r.lights.lights) {
    json j;
    j["patches"] = l.patches.size();
    j["material"] = l.material;
    j["emitter"] = l.emitter;
    j["flux"] = rgb(l.flux);
    j["centroid"] = rgb(l.centroid);
    j["normal"] = rgb(l.normal);
    j["area_m2"] = l.area_m2;
    j["share"] = l.share;
    j["cumulative_share"] = l.cumulative_share;
    lights.push_back(j);
  }
  json important;
  important["lights"] = lights;
  important["carried_share"] = r.lights.carried_share;
  important["candidates"] = r.lights.candidates;
  report["important_lights"] = important;

  if (r.volume) {
    json v;
    v["resolution"] = json::array({r.volume->nx, r.volume->ny, r.volume->nz});
    v["origin"] = rgb(r.volume->origin);
    v["spacing"] = rgb(r.volume->spacing);
    v["invalid_points"] = std::count(r.volume->invalid.begin(), r.volume->invalid.end(), 1);
    v["rays_cast"] = r.volume->rays_cast;
    report["irradiance_volume"] = v;
  }

  json t;
  t["patches_ms"] = r.timings.patches_ms;
  t["form_factors_ms"] = r.timings.form_factors_ms;
  t["reflectance_ms"] = r.timings.reflectance_ms;
  t["lights_ms"] = r.timings.lights_ms;
  t["volume_ms"] = r.timings.volume_ms;
  t["total_ms"] = r.timings.total_ms;
  report["timings"] = t;
  report["notes"] = r.notes;
  return report.dump(2) + "\n";
}

}  // namespace relume
