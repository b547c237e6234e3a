#pragma once
// `relume solve PROJECT [--mesh OUT.obj|.ply]... [--report OUT.json]`: re-solves a saved scene
// project headless (reconstruct/model/room_solve.h), writes the room mesh
// (reconstruct/model/room_mesh.h) and the solve report, and prints a short summary.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/cli_args.h"
#include "app/cli_options.h"

namespace relume::cli {

struct SolveArgs {
  std::filesystem::path project;
  std::vector<std::filesystem::path> meshes;  // each .obj or .ply
  std::optional<std::filesystem::path> report;

  /// The positionals and options (app/cli_options.h).
  static const CommandSpec<SolveArgs>& spec();
  /// Empty when the arguments are usable, else the usage problem (a mesh extension that is not
  /// .obj or .ply).
  std::string check() const;
};

/// Runs the solve; exit code 0, or 1 for a project that does not load or solve, or an output
/// that cannot be written (the message names the file and the field, primitive or pick).
int runSolve(const SolveArgs& args);

}  // namespace relume::cli
