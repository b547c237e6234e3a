#pragma once
// `relume estimate PROJECT [--report OUT.json] [options]`: the radiometry of a saved scene
// project headless (reconstruct/radiometry/radiometry.h): per-material reflectances, emitters,
// important lights, the hole-filling iterations and the irradiance volume, with their times.
#include <filesystem>
#include <optional>
#include <string>

#include "app/cli_args.h"
#include "app/cli_options.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/scene/project_room.h"

namespace relume::cli {

struct EstimateArgs {
  std::filesystem::path project;
  std::optional<std::filesystem::path> report;
  /// Overrides of the project's radiometry settings (unset: the project's).
  std::optional<double> patch_area_m2;
  std::optional<int> rays_per_patch;
  std::optional<int> iterations;
  std::optional<int> lights;
  std::optional<double> light_fraction;
  std::optional<int> volume_resolution;
  bool no_volume = false;
  bool quiet = false;     // no progress on stderr
  bool no_cache = false;  // neither read nor write the project's radiometry cache

  /// The positionals and options (app/cli_options.h); the defaults shown are a new project's
  /// (RadiometrySettings).
  static const CommandSpec<EstimateArgs>& spec();
};

/// Runs the estimate; 0, or 1 when the project, its probe or its room fails (named).
int runEstimate(const EstimateArgs& args);

/// The radiometry of a project's room for a subcommand: from the cache beside `project` when
/// `use_cache` and it holds this estimate (else computed and cached), with progress on stderr
/// unless `quiet`; a cache that could not be used is noted on stderr as "relume COMMAND: note".
Expected<Radiometry> estimateForCommand(const char* command, const ProjectRoom& room,
                                        const EnvironmentMap& map, const RadiometryOptions& options,
                                        const std::filesystem::path& project, bool use_cache,
                                        bool quiet, bool* from_cache);

}  // namespace relume::cli
