// The per-command option tables (app/cli_options.h), table-driven: every command's help lists
// every option of its table with the default read from its settings struct; every option
// parses its example back to the same value; a missing value, a malformed value and an unknown
// option (with the nearest known one) are usage errors that name the option.
#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/cli.h"
#include "app/cli_args.h"
#include "app/cli_options.h"
#include "reconstruct/probe/probe_source.h"
#include "reconstruct/probe/view_camera.h"
#include "reconstruct/scene/project.h"
#include "support/run_cli.h"

namespace relume {
namespace {

using test::runCli;
using test::RunResult;

// The command name and an example of each positional argument: a line that parses.
std::vector<std::string> validLine(const std::string& command) {
  std::vector<std::string> args = {command};
  const cli::CommandDoc doc = cli::commandDoc(command);
  args.insert(args.end(), doc.positional_examples.begin(), doc.positional_examples.end());
  return args;
}

std::optional<cli::OptionDoc> findOption(const cli::CommandDoc& doc, const std::string& name) {
  for (const cli::OptionDoc& o : doc.options()) {
    if (o.name == name) return o;
  }
  return std::nullopt;
}

// `args` with the option and its example, and the options it needs (OptionRules::needs).
std::vector<std::string> withOption(std::vector<std::string> args, const cli::CommandDoc& doc,
                                    const cli::OptionDoc& option) {
  args.push_back(option.name);
  if (option.kind != cli::ValueKind::kFlag) args.push_back(option.example);
  for (const auto& [needs, needed] : doc.rules.needs) {
    if (needs != option.name) continue;
    const std::optional<cli::OptionDoc> other = findOption(doc, needed);
    EXPECT_TRUE(other.has_value()) << needed;
    if (!other) continue;
    args.push_back(other->name);
    if (other->kind != cli::ValueKind::kFlag) args.push_back(other->example);
  }
  return args;
}

// The UsageError parseOnly throws for `args`, or "" when it parses.
std::string usageError(const std::vector<std::string>& args) {
  try {
    cli::parseOnly(args);
  } catch (const cli::UsageError& e) {
    return e.what();
  }
  return "";
}

std::string joined(const std::vector<std::string>& args) {
  std::string out;
  for (const std::string& a : args) out += a + " ";
  return out;
}

// The option's entry in a usage text, its wrapped lines joined by single spaces.
std::string entry(const std::string& usage, const std::string& option) {
  const size_t at = usage.find("\n  " + option + " ");
  if (at == std::string::npos) return "";
  size_t end = usage.find("\n  --", at + 1);
  const size_t section = usage.find("\n\n", at + 1);
  end = std::min(end, section);
  std::string text;
  bool space = false;
  for (char c : usage.substr(at + 1, end == std::string::npos ? end : end - at - 1)) {
    const bool blank = c == ' ' || c == '\n';
    if (blank && !space && !text.empty()) text += ' ';
    if (!blank) text += c;
    space = blank;
  }
  return text;
}

TEST(CliOptions, EveryHelpListsEveryOptionOfItsTableWithItsDefault) {
  for (const std::string& command : cli::commandNames()) {
    const std::string usage = cli::commandUsage(command);
    ASSERT_FALSE(usage.empty()) << command;
    // `relume help CMD` and `relume CMD --help` print the same text, the table's.
    const RunResult help = runCli({"help", command});
    EXPECT_EQ(help.code, 0) << command;
    EXPECT_EQ(help.out, usage) << command;
    const RunResult flag = runCli({command, "--help"});
    EXPECT_EQ(flag.code, 0) << command;
    EXPECT_EQ(flag.out, usage) << command;
    for (const cli::OptionDoc& o : cli::commandDoc(command).options()) {
      const std::string text = entry(usage, o.name);
      EXPECT_FALSE(text.empty()) << command << " " << o.name << " not in\n" << usage;
      if (!o.placeholder.empty()) {
        EXPECT_EQ(text.rfind(o.name + " " + o.placeholder + " ", 0), 0u) << text;
      }
      if (!o.default_value.empty()) {
        EXPECT_NE(text.find("default " + o.default_value), std::string::npos)
            << command << " " << o.name << ": " << text;
      }
    }
  }
}

TEST(CliOptions, TheDefaultsShownAreTheSettingsStructs) {
  const RadiometrySettings project;
  const std::string estimate = cli::commandUsage("estimate");
  EXPECT_NE(
      entry(estimate, "--rays").find("(default " + std::to_string(project.rays_per_patch) + ")"),
      std::string::npos)
      << estimate;
  EXPECT_NE(entry(estimate, "--iterations")
                .find("(default " + std::to_string(project.max_iterations) + ";"),
            std::string::npos)
      << estimate;
  EXPECT_NE(entry(estimate, "--volume")
                .find("(default " + std::to_string(project.volume_resolution) + ")"),
            std::string::npos)
      << estimate;
  EXPECT_NE(entry(estimate, "--lights").find("(default " + std::to_string(project.light_count)),
            std::string::npos)
      << estimate;
  EXPECT_EQ(findOption(cli::commandDoc("estimate"), "--patch-area")->default_value,
            cli::showNumber(project.patch_area_m2));
  EXPECT_EQ(findOption(cli::commandDoc("estimate"), "--light-fraction")->default_value,
            cli::showNumber(project.light_flux_fraction));

  const std::string view = cli::commandUsage("view");
  const ViewCamera camera;
  EXPECT_NE(entry(view, "--fov").find("(default " + std::to_string(int(camera.fov_y_deg)) + ")"),
            std::string::npos)
      << view;
  EXPECT_NE(entry(view, "--size").find("(default 960x540)"), std::string::npos) << view;
  EXPECT_NE(entry(view, "--exposure").find("(default auto:"), std::string::npos) << view;

  const ProbeSource source;
  for (const char* command : {"convert", "view", "views"}) {
    const std::string usage = cli::commandUsage(command);
    EXPECT_NE(usage.find("Probe mapping options:"), std::string::npos) << command;
    EXPECT_NE(entry(usage, "--camera-fov")
                  .find("(default " + std::to_string(int(source.camera_fov_y_deg)) + ")"),
              std::string::npos)
        << usage;
    EXPECT_NE(entry(usage, "--blind-spot")
                  .find("(default " + std::to_string(int(source.blind_spot_deg)) + ")"),
              std::string::npos)
        << usage;
  }
}

// Every option of every table takes its example, and reads it back; without it, the default.
TEST(CliOptions, EveryOptionOfEveryTableParses) {
  int options = 0;
  for (const std::string& command : cli::commandNames()) {
    const cli::CommandDoc doc = cli::commandDoc(command);
    const std::vector<std::string> line = validLine(command);
    ASSERT_EQ(usageError(line), "") << joined(line);
    const std::map<std::string, std::string> defaults = cli::parseOnly(line);
    for (const cli::OptionDoc& o : doc.options()) {
      ++options;
      if (!o.default_value.empty()) {
        EXPECT_EQ(defaults.at(o.name), o.default_value) << o.name;
      }
      const std::vector<std::string> args = withOption(line, doc, o);
      const std::string error = usageError(args);
      ASSERT_EQ(error, "") << joined(args);
      const std::map<std::string, std::string> values = cli::parseOnly(args);
      EXPECT_EQ(values.at(o.name), o.kind == cli::ValueKind::kFlag ? "yes" : o.example)
          << joined(args);
      if (o.kind != cli::ValueKind::kFlag) {
        // --name=value is the same.
        std::vector<std::string> equals = line;
        equals.push_back(o.name + "=" + o.example);
        const std::vector<std::string> rest(args.begin() + line.size() + 2, args.end());
        equals.insert(equals.end(), rest.begin(), rest.end());
        EXPECT_EQ(cli::parseOnly(equals).at(o.name), o.example) << joined(equals);
      }
    }
  }
  EXPECT_GE(options, 40);  // every command's table was read
}

TEST(CliOptions, AMissingValueNamesTheOption) {
  for (const std::string& command : cli::commandNames()) {
    for (const cli::OptionDoc& o : cli::commandDoc(command).options()) {
      if (o.kind == cli::ValueKind::kFlag) {
        std::vector<std::string> args = validLine(command);
        args.push_back(o.name + "=1");
        EXPECT_EQ(usageError(args).rfind(o.name + ": takes no value", 0), 0u) << joined(args);
        continue;
      }
      std::vector<std::string> args = validLine(command);
      args.push_back(o.name);
      EXPECT_EQ(usageError(args), o.name + ": missing value") << joined(args);
      // A following option is not the value.
      args.push_back("--help");
      EXPECT_EQ(usageError(args), o.name + ": missing value") << joined(args);
    }
  }
}

TEST(CliOptions, ABadValueNamesTheOption) {
  int checked = 0;
  for (const std::string& command : cli::commandNames()) {
    for (const cli::OptionDoc& o : cli::commandDoc(command).options()) {
      if (o.kind == cli::ValueKind::kFlag || o.kind == cli::ValueKind::kText) continue;
      std::vector<std::string> args = validLine(command);
      args.insert(args.end(), {o.name, "abc"});
      const std::string error = usageError(args);
      EXPECT_EQ(error.rfind(o.name + ": expected ", 0), 0u) << joined(args) << ": " << error;
      EXPECT_NE(error.find("got 'abc'"), std::string::npos) << error;
      ++checked;
    }
  }
  EXPECT_GE(checked, 30);
  // Out of range, by the table or by ProbeSource::check() with the field named as its option.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"view", "in.exr", "v.png", "--fov", "175"}, "--fov: must be in [1, 170], got '175'"},
      {{"view", "in.exr", "v.png", "--pitch", "95"}, "--pitch: must be in [-90, 90], got '95'"},
      {{"views", "out", "--fov", "0"}, "--fov: expected a positive number, got '0'"},
      {{"estimate", "p.json", "--light-fraction", "1.5"},
       "--light-fraction: must be at most 1, got '1.5'"},
      {{"estimate", "p.json", "--volume", "1"}, "--volume: must be at least 2, got '1'"},
      {{"estimate", "p.json", "--lights", "-1"}, "--lights: expected an integer >= 0, got '-1'"},
      {{"convert", "in.exr", "o.exr", "--sharpened", "s.exr", "--sharpen", "-1"},
       "--sharpen: expected a number >= 0, got '-1'"},
      {{"convert", "in.exr", "o.exr", "--blind-spot", "200"},
       "--blind-spot: must be in [0, 180) degrees"},
      {{"convert", "in.exr", "o.exr", "--camera-fov", "180"},
       "--camera-fov: must be in (0, 180) degrees"},
      {{"convert", "in.exr", "o.exr", "--width", "100000"}, "--width: must be 0 (automatic) or in"},
      {{"convert", "in.exr", "o.exr", "--circle", "1,1,-2"},
       "--circle: the radius must be positive"},
      {{"convert", "in.exr", "o.exr", "--mapping", "equirect", "--circle", "8,8,4"},
       "--circle: applies to mirror balls and angular maps, not equirect"},
      {{"view", "in.exr", "v.png", "--size", "20000x10"}, "--size: at most 16384 x 16384"},
      {{"estimate", "p.json", "--volume", "4", "--no-volume"},
       "--volume and --no-volume exclude each other"},
      {{"convert", "in.exr", "o.exr", "--to", "equirect", "--face", "4"}, "--face needs --to "},
      {{"solve", "p.json", "--report="}, "--report: missing value"},
      {{"solve", "p.json", "--report", ""}, "--report: empty file name"},
  };
  for (const auto& [args, message] : cases) {
    EXPECT_EQ(usageError(args).rfind(message, 0), 0u) << joined(args) << ": " << usageError(args);
  }
}

TEST(CliOptions, AnUnknownOptionSuggestsTheNearest) {
  // Each option with one letter too many is unknown, and suggests the option.
  for (const std::string& command : cli::commandNames()) {
    for (const cli::OptionDoc& o : cli::commandDoc(command).options()) {
      std::vector<std::string> args = validLine(command);
      args.push_back(o.name + "x");
      EXPECT_EQ(usageError(args),
                "unknown option '" + o.name + "x' (did you mean '" + o.name + "'?)")
          << joined(args);
    }
  }
  // Through the command: exit code 2, the nearest option, where to read the usage.
  const RunResult r = runCli({"estimate", "p.relume.json", "--rasy", "64"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("relume estimate: unknown option '--rasy' (did you mean '--rays'?)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run 'relume help estimate' for usage"), std::string::npos) << r.err;
  // Nothing near: no suggestion.
  EXPECT_EQ(usageError({"info", "in.exr", "--frobnicate"}), "unknown option '--frobnicate'");
  EXPECT_EQ(cli::nearestName("--widht", {"--width", "--height"}), "--width");
}

TEST(CliOptions, PositionalsComeFromTheTable) {
  EXPECT_EQ(cli::commandDoc("convert").positionalSynopsis(), "IN OUT");
  EXPECT_EQ(cli::commandDoc("views").positionalSynopsis(), "OUTDIR [IN]");
  EXPECT_EQ(cli::commandDoc("help").positionalSynopsis(), "[COMMAND]");
  EXPECT_EQ(usageError({"solve"}), "missing arguments: expected PROJECT");
  EXPECT_EQ(usageError({"views", "a", "b", "c"}), "unexpected argument 'c'");
  EXPECT_EQ(cli::commandUsage("info").rfind("usage: relume info IN [options]\n", 0), 0u);
  EXPECT_EQ(cli::commandUsage("frobnicate"), "");
}

}  // namespace
}  // namespace relume
