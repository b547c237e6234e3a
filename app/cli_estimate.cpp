#include "app/cli_estimate.h"

#include <iostream>
#include <string>

#include "reconstruct/base/file_io.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/radiometry/radiometry_cache.h"
#include "reconstruct/scene/project.h"
#include "reconstruct/scene/project_room.h"

namespace relume::cli {

namespace {

std::string rgbText(const glm::dvec3& c, int digits = 3) {
  return fixed(c.r, digits) + " " + fixed(c.g, digits) + " " + fixed(c.b, digits);
}

int fail(const std::string& message) { return commandFailure("estimate", message); }

std::string padded(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

void printSummary(const Radiometry& r, const std::vector<MaterialGroup>& materials) {
  const PatchSet& patches = r.observed.patches;
  int hidden = 0;
  for (const PatchRadiometry& p : r.reflectance.patches) hidden += p.role == PatchRole::kHidden;
  std::cout << "patches: " << patches.size() << " (" << patches.refined << " refined), " << hidden
            << " never seen; " << r.form_factors.rays_per_patch << " rays per patch, "
            << r.form_factors.matrix.nonZeros() << " form factors\n";

  std::cout << "reflectance (r g b, +- standard error; every iteration):\n";
  for (size_t m = 0; m < r.reflectance.materials.size(); ++m) {
    const MaterialReflectance& mr = r.reflectance.materials[m];
    const std::string name = m < materials.size() ? materials[m].name : std::to_string(m);
    std::cout << "  " << padded(name, 14) << rgbText(mr.reflectance) << "  +- "
              << rgbText(mr.standard_error) << "  (" << mr.voters << " patches, "
              << fixed(mr.voting_area_m2, 2) << " of " << fixed(mr.total_area_m2, 2) << " m^2"
              << (mr.estimated ? "" : ", not estimated") << ")\n";
    std::cout << "  " << padded("", 14) << "iterations:";
    for (const HoleFillIteration& it : r.reflectance.iterations) {
      if (m < it.reflectance.size()) std::cout << "  " << rgbText(it.reflectance[m], 2);
    }
    std::cout << "\n";
  }
  std::cout << "hole filling: " << r.reflectance.iterations.size() << " iterations, "
            << (r.reflectance.converged ? "converged" : "not converged") << ", final change "
            << fixed(r.reflectance.final_change, 5) << "\n";
  std::cout << "emitters: " << r.reflectance.emitters.size() << " patches\n";
  std::cout << "important lights: " << r.lights.lights.size() << " of " << r.lights.candidates
            << " candidates carry " << fixed(100.0 * r.lights.carried_share, 1)
            << "% of the direct light\n";
  for (size_t i = 0; i < r.lights.lights.size(); ++i) {
    const ImportantLight& l = r.lights.lights[i];
    std::cout << "  " << i + 1 << ": " << l.patches.size() << " patches, " << fixed(l.area_m2, 3)
              << " m^2 at (" << rgbText(l.centroid, 2) << "), flux " << rgbText(l.flux, 2)
              << ", share " << fixed(100.0 * l.share, 1) << "%\n";
  }
  if (r.volume) {
    std::cout << "irradiance volume: " << r.volume->nx << " x " << r.volume->ny << " x "
              << r.volume->nz << " points\n";
  }
  const RadiometryTimings& t = r.timings;
  std::cout << "timings: patches " << fixed(t.patches_ms, 0) << " ms, form factors "
            << fixed(t.form_factors_ms, 0) << " ms, reflectance " << fixed(t.reflectance_ms, 0)
            << " ms, lights " << fixed(t.lights_ms, 0) << " ms, volume " << fixed(t.volume_ms, 0)
            << " ms, total " << fixed(t.total_ms, 0) << " ms\n";
}

}  // namespace

Expected<Radiometry> estimateForCommand(const char* command, const ProjectRoom& room,
                                        const EnvironmentMap& map, const RadiometryOptions& options,
                                        const std::filesystem::path& project, bool use_cache,
                                        bool quiet, bool* from_cache) {
  std::string last_stage;
  const ProgressFn progress = [&](double fraction, std::string_view stage) {
    if (!quiet && stage != last_stage) {
      last_stage = std::string(stage);
      std::cerr << "  " << fixed(100.0 * fraction, 0) << "% " << last_stage << "\n";
    }
    return true;
  };
  std::string cache_note;
  *from_cache = false;
  Expected<Radiometry> result =
      use_cache
          ? estimateRadiometryCached(room.mesh, map, room.pose, room.bounds_min, room.bounds_max,
                                     options, project, progress, from_cache, &cache_note)
          : estimateRadiometry(room.mesh, map, room.pose, room.bounds_min, room.bounds_max, options,
                               progress);
  if (!cache_note.empty()) {
    std::cerr << "relume " << command << ": note: cache: " << cache_note << "\n";
  }
  return result;
}

const CommandSpec<EstimateArgs>& EstimateArgs::spec() {
  using A = EstimateArgs;
  const RadiometrySettings defaults;  // a new project's: what the help shows
  static const CommandSpec<A> spec{
      {positional("PROJECT", true, &A::project, "room.relume.json")},
      R"(Estimates the radiometry of a scene project (docs/project-format.md) headless: splits the room
into patches, measures what the probe saw of each, gathers form factors with visibility, and
from them the diffuse reflectance of every material group (paper sections 3.2, 3.3, 4.1). Fills
the parts the probe never saw, finds the emitters and the important lights, and computes the
irradiance volume. The room is the project's imported mesh ("room_mesh") or else its modelled
primitives, solved. Prints the material table with every hole-filling iteration, the lights,
the timings and any notes. The options override the project's settings.
)",
      {{"",
        {
            path("--report", "FILE",
                 "write the estimate report as JSON (docs/project-format.md, \"Estimate report\")",
                 &A::report, "estimate.json"),
            number("--patch-area", "M2",
                   "the patches' area threshold, m^2 (project default {default})",
                   &A::patch_area_m2, defaults.patch_area_m2, positive(), "0.2"),
            number("--rays", "N",
                   "hemisphere rays per patch for the form factors (default {default})",
                   &A::rays_per_patch, defaults.rays_per_patch, positive(), "64"),
            number("--iterations", "N",
                   "at most N hole-filling iterations (default {default}; 1: no filling)",
                   &A::iterations, defaults.max_iterations, positive(), "5"),
            number("--lights", "N", "the number of important lights (default {default}: automatic)",
                   &A::lights, defaults.light_count, nonNegative(), "3"),
            number("--light-fraction", "F",
                   "automatic lights carry this fraction of the direct light (default {default})",
                   &A::light_fraction, defaults.light_flux_fraction, positive(1.0), "0.75"),
            number("--volume", "N", "irradiance volume points per axis (default {default})",
                   &A::volume_resolution, defaults.volume_resolution, positiveInRange(2), "8"),
            flag("--no-volume", "skip the irradiance volume", &A::no_volume),
            flag("--no-cache",
                 "neither read nor write the cache beside the project "
                 "(<name>.cache/radiometry-<key>.bin, keyed by every input)",
                 &A::no_cache),
            flag("--quiet", "no progress on stderr", &A::quiet),
        },
        {}}},
      {{}, {{"--volume", "--no-volume"}}, {}},
      R"(Exit status: 0 estimated, 1 the project, its probe or its room fails, 2 a usage error.
)"};
  return spec;
}

int runEstimate(const EstimateArgs& a) {
  std::vector<std::string> warnings;
  Expected<Project> project = loadProject(a.project, &warnings);
  if (!project) return fail(project.error().message);
  for (const std::string& w : warnings) std::cerr << "relume estimate: warning: " << w << "\n";

  RadiometrySettings settings = project->radiometry;
  if (a.patch_area_m2) settings.patch_area_m2 = *a.patch_area_m2;
  if (a.rays_per_patch) settings.rays_per_patch = *a.rays_per_patch;
  if (a.iterations) settings.max_iterations = *a.iterations;
  if (a.lights) settings.light_count = *a.lights;
  if (a.light_fraction) settings.light_flux_fraction = *a.light_fraction;
  if (a.volume_resolution) settings.volume_resolution = *a.volume_resolution;
  RadiometryOptions options = radiometryOptions(settings);
  options.compute_volume = !a.no_volume;
  if (!options.check()) return fail("the radiometry settings are out of range");

  Expected<ProjectRoom> room = buildProjectRoom(*project);
  if (!room) return fail(a.project.string() + ": " + room.error().message);
  for (const std::string& n : room->notes) std::cerr << "relume estimate: note: " << n << "\n";
  Expected<EnvironmentMap> map = loadProjectMap(*project);
  if (!map) return fail(map.error().message);

  bool from_cache = false;
  Expected<Radiometry> result = estimateForCommand("estimate", *room, *map, options, a.project,
                                                   !a.no_cache, a.quiet, &from_cache);
  if (!result) return fail(a.project.string() + ": " + result.error().message);
  std::cout << a.project.string() << ": " << room->mesh.mesh.n_faces() << " faces, "
            << room->mesh.materials.size() << " material groups"
            << (project->room_mesh ? " (imported mesh)" : " (modelled)")
            << (from_cache ? "; read from the cache (the timings are the original run's)" : "")
            << "\n";
  printSummary(*result, room->mesh.materials);
  if (a.report) {
    if (Status s =
            writeFileAtomically(*a.report, radiometryReportJson(*result, room->mesh.materials));
        !s) {
      return fail(s.message());
    }
    std::cout << "report: " << a.report->string() << "\n";
  }
  for (const std::string& n : result->notes) std::cerr << "relume estimate: note: " << n << "\n";
  return 0;
}

}  // namespace relume::cli
