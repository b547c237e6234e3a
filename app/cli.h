#pragma once
// The command-line subcommands of `relume` (no ImGui): convert, view, info, views, solve,
// estimate, help. The window program and the tests call the same functions.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "app/cli_options.h"

namespace relume::cli {

/// True when `name` is a subcommand (convert, view, info, views, solve, estimate, help) or a
/// help flag.
bool isCommand(const std::string& name);
/// The subcommand nearest `name` by edit distance (a swap of neighbours is one edit), when at
/// most two edits away, else "".
std::string nearestCommand(const std::string& name);
/// The subcommands' names, in the order `relume help` lists them.
std::vector<std::string> commandNames();
/// A subcommand's positionals and options as its table lists them (throws PreconditionError for
/// a name that is not a command).
CommandDoc commandDoc(const std::string& name);
/// `relume help NAME`'s text; "" for a name that is not a command.
std::string commandUsage(const std::string& name);
/// Parses and checks a command line (args[0] the command) by its table without running it:
/// every option's value as the usage text shows it. Throws UsageError as runCommand reports it.
std::map<std::string, std::string> parseOnly(const std::vector<std::string>& args);
/// Runs a subcommand; args[0] is its name. Prints results to stdout and errors (naming the file
/// and what is wrong) to stderr. Returns the process exit code (0 on success).
int runCommand(const std::vector<std::string>& args);
/// The main job without a display: renders the bundled sample probe's standard views headless
/// into `folder` (PNG and EXR) and prints where. Returns the exit code.
int renderSampleViews(const std::filesystem::path& probe, const std::filesystem::path& folder);

}  // namespace relume::cli
