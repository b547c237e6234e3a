#pragma once
// A small hand-written parser for the subcommands' arguments (no dependency): a cursor over the
// arguments and strict number parsers whose errors name the option and the text they got.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace relume::cli {

/// A mistake in the command line (unknown option, missing or malformed value): exit code 2.
/// Thrown only inside the parsers and caught by runCommand.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Walks a subcommand's arguments (without its name). Options and positionals may come in any
/// order; `--name=value` is accepted as well as `--name value`.
class ArgCursor {
 public:
  explicit ArgCursor(std::vector<std::string> args);

  bool done() const { return index_ >= args_.size(); }
  /// The next argument, consumed. For `--name=value` returns `--name` and keeps the value for
  /// value().
  std::string next();
  /// The value of `option` (just returned by next()); throws UsageError when it is missing.
  std::string value(const std::string& option);
  /// Throws UsageError when `option` was given as `--name=value` but takes no value.
  void noValue(const std::string& option);

 private:
  std::vector<std::string> args_;
  size_t index_ = 0;
  std::string pending_value_;  // from --name=value
  bool has_pending_value_ = false;
};

/// True for arguments that look like options (start with '-' and are not a negative number).
bool looksLikeOption(const std::string& arg);

/// Strict parsers: the whole text must be the number. Errors read
/// "--width: expected a positive integer, got 'abc'".
int parsePositiveInt(const std::string& option, const std::string& text);
float parseFloat(const std::string& option, const std::string& text);  // any finite number
float parsePositiveFloat(const std::string& option, const std::string& text);
/// Exactly `count` comma-separated finite numbers, e.g. "512,384,300".
std::vector<float> parseFloatList(const std::string& option, const std::string& text, size_t count);
/// "WxH" with two positive integers, e.g. "960x540".
glm::ivec2 parseSize(const std::string& option, const std::string& text);

/// Prints "relume <command>: <message>" on stderr and returns 1, the exit status of a subcommand
/// whose arguments were fine but whose work failed (a bad file, geometry that does not solve).
int commandFailure(const std::string& command, const std::string& message);

/// `x` with `digits` decimals ("%.*f"), for the summaries the subcommands print.
std::string fixed(double x, int digits = 3);

}  // namespace relume::cli
