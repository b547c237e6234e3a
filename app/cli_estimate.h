#pragma once
// `relume estimate PROJECT [--report OUT.json] [options]`: the radiometry of a saved scene
// project headless (reconstruct/radiometry/radiometry.h): per-material reflectances, emitters,
// important lights, the hole-filling iterations and the irradiance volume, with their times.
#include <filesystem>
#include <optional>
#include <string>

#include "app/cli_args.h"
#include "app/cli_options.h"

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

}  // namespace relume::cli
