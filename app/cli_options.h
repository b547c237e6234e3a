#pragma once
// Per-command option tables (docs/architecture.md, "The command line"). Each subcommand lists its
// positional arguments and its options once: the name, the value's placeholder, the help, how
// the value is parsed into the command's settings struct and how it is shown. One parse loop
// (parseCommandLine), the usage text (with every default shown from a default-constructed
// settings struct, never typed into the text) and the tests all read that table. Option groups
// shared by several commands (the probe options) are written once over their own struct and
// lifted into a command's settings through a member (lift).
#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "app/cli_args.h"

namespace relume::cli {

/// How an option takes its value: what the usage text and the table-driven tests rely on.
enum class ValueKind {
  kFlag,    // no value
  kNumber,  // an integer or a number, with its bounds
  kChoice,  // one of a list of names
  kForm,    // a value of its own form: CX,CY,R; WxH; STOPS|auto
  kText,    // a file name, taken as it is (not empty)
};

/// An option of the settings struct S.
template <class S>
struct Option {
  std::string name;         // "--rays"
  std::string placeholder;  // "N"; empty for a flag
  std::string help;         // "{default}" stands for show() of a default-constructed S
  std::string example;      // a value it accepts, which show() gives back after parsing it
  ValueKind kind = ValueKind::kText;
  /// Stores `value` (empty for a flag) in S; throws UsageError naming the option.
  std::function<void(S&, const std::string& value)> set;
  /// The value as text ("256", "960x540", "auto", "yes"): the default in the help, and what the
  /// tests read back.
  std::function<std::string(const S&)> show;
};

/// Options written once, with the rules between them; a command includes the group (lift).
template <class S>
struct OptionGroup {
  std::string title;  // the usage text's heading; empty: the command's "Options"
  std::vector<Option<S>> options;
  /// Empty when the values agree with each other, else the usage problem. May be empty.
  std::function<std::string(const S&)> check;
};

/// A positional argument ("IN"), in order.
template <class S>
struct Positional {
  std::string name;
  bool required = true;
  std::string example;  // for the tests
  std::function<void(S&, const std::string&)> set;
};

/// Options that go together or not at all, and options that are mistakes with their message.
struct OptionRules {
  std::vector<std::pair<std::string, std::string>> needs;     // the first only with the second
  std::vector<std::pair<std::string, std::string>> excludes;  // never both
  std::vector<std::pair<std::string, std::string>> mistakes;  // {"--fov", what to say instead}
};

/// Everything about one command's arguments: what parseCommandLine and the usage text read.
template <class S>
struct CommandSpec {
  std::vector<Positional<S>> positionals;
  std::string description;  // the paragraph after the usage line (hand-wrapped)
  std::vector<OptionGroup<S>> groups;
  OptionRules rules;
  std::string epilogue;  // after the options ("Exit status: ...")
};

// ---------------------------------------------------------------------------------------------
// What the usage text and the tests see of a command, whatever its settings struct.

struct OptionDoc {
  std::string name, placeholder;
  std::string help;           // with the default filled in
  std::string default_value;  // what "{default}" became; empty when the help shows none
  std::string example;
  ValueKind kind = ValueKind::kText;
};

struct CommandDoc {
  std::vector<std::pair<std::string, bool>> positionals;  // name, required
  std::vector<std::string> positional_examples;
  std::string description;
  std::vector<std::pair<std::string, std::vector<OptionDoc>>> sections;  // title, options
  OptionRules rules;
  std::string epilogue;

  /// Every option, in the order of the usage text.
  std::vector<OptionDoc> options() const;
  /// "IN OUT", "OUTDIR [IN]".
  std::string positionalSynopsis() const;
};

/// The usage text of command `name`: "usage: relume NAME ARGS [options]", the description, the
/// options by section with their defaults, the epilogue.
std::string usageText(const std::string& name, const CommandDoc& doc);

/// The name in `candidates` nearest `name` by edit distance (a swap of neighbours is one edit),
/// when at most `max_edits` away, else "".
std::string nearestName(const std::string& name, const std::vector<std::string>& candidates,
                        int max_edits = 2);

// ---------------------------------------------------------------------------------------------
// Binders: one option row each.

/// What a number must be: an integer or not, its sign, and an optional closed range.
struct NumberRule {
  enum class Sign { kAny, kPositive, kNonNegative };
  Sign sign = Sign::kAny;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};
inline NumberRule anyNumber() { return {}; }
inline NumberRule positive(double max = std::numeric_limits<double>::infinity()) {
  return {NumberRule::Sign::kPositive, -std::numeric_limits<double>::infinity(), max};
}
inline NumberRule nonNegative() { return {NumberRule::Sign::kNonNegative}; }
inline NumberRule inRange(double min, double max) { return {NumberRule::Sign::kAny, min, max}; }
inline NumberRule positiveInRange(double min,
                                  double max = std::numeric_limits<double>::infinity()) {
  return {NumberRule::Sign::kPositive, min, max};
}

/// Throws UsageError unless `value` keeps `rule`: "--fov: expected a positive number, got '0'",
/// "--fov: must be in [1, 170], got '175'". `text` is what the user typed.
void checkNumber(const std::string& option, const std::string& text, double value, bool integer,
                 const NumberRule& rule);
/// A number as the usage text shows it: "20", "0.05", "960".
std::string showNumber(double value);

/// `text` as a T (int, float or double); the whole text must be the number, finite.
template <class T>
T parseNumber(const std::string& option, const std::string& text, const NumberRule& rule) {
  T value{};
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (std::is_floating_point_v<T> && begin != end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  const bool ok = begin != end && ec == std::errc() && ptr == end && std::isfinite(double(value));
  if (!ok) {
    checkNumber(option, text, std::numeric_limits<double>::quiet_NaN(), std::is_integral_v<T>,
                rule);
  }
  checkNumber(option, text, double(value), std::is_integral_v<T>, rule);
  return value;
}

namespace detail {
template <class T>
struct Unoptional {
  using type = T;
};
template <class T>
struct Unoptional<std::optional<T>> {
  using type = T;
};

template <class S, class F, class Show>
Option<S> numberOption(std::string name, std::string placeholder, std::string help, F S::*field,
                       NumberRule rule, std::string example, Show show) {
  using T = typename Unoptional<F>::type;
  return {
      name,
      std::move(placeholder),
      std::move(help),
      std::move(example),
      ValueKind::kNumber,
      [name, field, rule](S& s, const std::string& v) { s.*field = parseNumber<T>(name, v, rule); },
      [field, show](const S& s) { return show(s.*field); }};
}
}  // namespace detail

/// A number stored in `field`.
template <class S, class T>
Option<S> number(std::string name, std::string placeholder, std::string help, T S::*field,
                 NumberRule rule, std::string example) {
  return detail::numberOption(std::move(name), std::move(placeholder), std::move(help), field, rule,
                              std::move(example),
                              [](const T& value) { return showNumber(double(value)); });
}

/// A number that overrides a setting when given; unset shows as `fallback` (where the default
/// comes from, e.g. a default-constructed RadiometrySettings).
template <class S, class T>
Option<S> number(std::string name, std::string placeholder, std::string help,
                 std::optional<T> S::*field, T fallback, NumberRule rule, std::string example) {
  return detail::numberOption(std::move(name), std::move(placeholder), std::move(help), field, rule,
                              std::move(example), [fallback](const std::optional<T>& value) {
                                return showNumber(double(value.value_or(fallback)));
                              });
}

/// A flag: sets `field` to true.
template <class S>
Option<S> flag(std::string name, std::string help, bool S::*field) {
  return {std::move(name),
          "",
          std::move(help),
          "",
          ValueKind::kFlag,
          [field](S& s, const std::string&) { s.*field = true; },
          [field](const S& s) { return std::string(s.*field ? "yes" : "no"); }};
}

/// Refuses an empty file name: "--report: empty file name".
void requireText(const std::string& option, const std::string& value);

/// A file name (or a list of them: the option may be given more than once).
template <class S, class P>
Option<S> path(std::string name, std::string placeholder, std::string help, P S::*field,
               std::string example) {
  return {name,
          std::move(placeholder),
          std::move(help),
          std::move(example),
          ValueKind::kText,
          [name, field](S& s, const std::string& v) {
            requireText(name, v);
            if constexpr (std::is_same_v<P, std::vector<std::filesystem::path>>) {
              (s.*field).emplace_back(v);
            } else {
              s.*field = v;
            }
          },
          [field](const S& s) {
            if constexpr (std::is_same_v<P, std::vector<std::filesystem::path>>) {
              std::string out;
              for (const auto& p : s.*field) out += (out.empty() ? "" : ",") + p.string();
              return out;
            } else if constexpr (std::is_same_v<P, std::filesystem::path>) {
              return (s.*field).string();
            } else {
              return (s.*field) ? (s.*field)->string() : std::string();
            }
          }};
}

/// Names of a choice for the message: "equirect, cubecross, mirrorball or angular".
std::string choiceList(const std::vector<std::string>& names);

/// One of the named values of E, stored in an optional field (unset shows as `unset`).
template <class S, class E>
Option<S> choice(std::string name, std::string placeholder, std::string help,
                 std::optional<E> S::*field, std::vector<std::pair<std::string, E>> choices,
                 std::string unset, std::string example) {
  return {name,
          std::move(placeholder),
          std::move(help),
          std::move(example),
          ValueKind::kChoice,
          [name, field, choices](S& s, const std::string& v) {
            std::vector<std::string> names;
            for (const auto& [n, e] : choices) {
              if (n == v) {
                s.*field = e;
                return;
              }
              names.push_back(n);
            }
            throw UsageError(name + ": expected " + choiceList(names) + ", got '" + v + "'");
          },
          [field, choices, unset](const S& s) {
            for (const auto& [n, e] : choices) {
              if (s.*field == e) return n;
            }
            return unset;
          }};
}

/// `--exposure STOPS|auto`, written once for every command that writes 8-bit images: unset is
/// automatic, the key of `of_what` brought to middle grey.
template <class S>
Option<S> exposureOption(std::string help, std::optional<float> S::*field) {
  return {"--exposure",
          "STOPS",
          std::move(help),
          "1.5",
          ValueKind::kForm,
          [field](S& s, const std::string& v) {
            if (v == "auto") {
              s.*field = std::nullopt;
            } else {
              s.*field = parseNumber<float>("--exposure", v, anyNumber());
            }
          },
          [field](const S& s) { return (s.*field) ? showNumber(*(s.*field)) : "auto"; }};
}

/// An option of Inner, included in Outer through `member`.
template <class Outer, class Inner>
Option<Outer> lift(const Option<Inner>& o, Inner Outer::*member) {
  Option<Outer> out{o.name, o.placeholder, o.help, o.example, o.kind, {}, {}};
  out.set = [set = o.set, member](Outer& s, const std::string& v) { set(s.*member, v); };
  out.show = [show = o.show, member](const Outer& s) { return show(s.*member); };
  return out;
}

/// A group of Inner, included in Outer through `member`, with its check.
template <class Outer, class Inner>
OptionGroup<Outer> lift(const OptionGroup<Inner>& g, Inner Outer::*member) {
  OptionGroup<Outer> out{g.title, {}, {}};
  for (const Option<Inner>& o : g.options) out.options.push_back(lift(o, member));
  if (g.check) {
    out.check = [check = g.check, member](const Outer& s) { return check(s.*member); };
  }
  return out;
}

/// `more` appended to `options` (a command's own options after a lifted group's).
template <class S>
void append(std::vector<Option<S>>& options, std::vector<Option<S>> more) {
  options.insert(options.end(), std::make_move_iterator(more.begin()),
                 std::make_move_iterator(more.end()));
}

/// A positional argument stored in `field`.
template <class S>
Positional<S> positional(std::string name, bool required, std::filesystem::path S::*field,
                         std::string example) {
  return {std::move(name), required, std::move(example),
          [field](S& s, const std::string& v) { s.*field = v; }};
}

// ---------------------------------------------------------------------------------------------
// The parse loop, for every command.

bool isHelpFlag(const std::string& arg);

/// "unknown option '--raus' (did you mean '--rays'?)".
std::string unknownOption(const std::string& option, const std::vector<std::string>& known);
/// Throws UsageError when a rule between the given options is broken.
void checkRules(const OptionRules& rules, const std::set<std::string>& given,
                const std::map<std::string, std::string>& placeholders);
/// Throws UsageError unless the positional count is within the spec's.
void checkPositionalCount(const CommandDoc& doc, const std::vector<std::string>& got);

template <class S>
const Option<S>* findOption(const CommandSpec<S>& spec, const std::string& name) {
  for (const OptionGroup<S>& g : spec.groups) {
    for (const Option<S>& o : g.options) {
      if (o.name == name) return &o;
    }
  }
  return nullptr;
}

template <class S>
CommandDoc describe(const CommandSpec<S>& spec);

/// A command line parsed: the settings, and whether help was asked.
template <class S>
struct Parsed {
  S settings;
  bool help = false;
};

/// Parses `args` (without the command's name) by `spec`: options and positionals in any order,
/// `--name value` or `--name=value`; then the rules between options and every group's check.
/// Throws UsageError: an unknown option (with the nearest known one), a missing value, a
/// malformed value (naming the option), a missing or extra positional, a broken rule.
template <class S>
Parsed<S> parseCommandLine(const CommandSpec<S>& spec, const std::vector<std::string>& args) {
  Parsed<S> parsed;
  ArgCursor cursor(args);
  std::vector<std::string> positionals;
  std::set<std::string> given;
  while (!cursor.done()) {
    const std::string arg = cursor.next();
    if (isHelpFlag(arg)) {
      cursor.noValue(arg);
      parsed.help = true;
      continue;
    }
    if (!looksLikeOption(arg)) {
      positionals.push_back(arg);
      continue;
    }
    for (const auto& [mistake, message] : spec.rules.mistakes) {
      if (arg == mistake) throw UsageError(message);
    }
    const Option<S>* option = findOption(spec, arg);
    if (!option) {
      std::vector<std::string> known;
      for (const OptionGroup<S>& g : spec.groups) {
        for (const Option<S>& o : g.options) known.push_back(o.name);
      }
      throw UsageError(unknownOption(arg, known));
    }
    if (option->kind == ValueKind::kFlag) {
      cursor.noValue(arg);
      option->set(parsed.settings, "");
    } else {
      option->set(parsed.settings, cursor.value(arg));
    }
    given.insert(option->name);
  }
  if (parsed.help) return parsed;

  const CommandDoc doc = describe(spec);
  checkPositionalCount(doc, positionals);
  for (size_t i = 0; i < positionals.size(); ++i) {
    spec.positionals[i].set(parsed.settings, positionals[i]);
  }
  std::map<std::string, std::string> placeholders;
  for (const OptionDoc& o : doc.options()) placeholders[o.name] = o.placeholder;
  checkRules(spec.rules, given, placeholders);
  for (const OptionGroup<S>& g : spec.groups) {
    if (!g.check) continue;
    if (const std::string problem = g.check(parsed.settings); !problem.empty()) {
      throw UsageError(problem);
    }
  }
  return parsed;
}

/// Every option's value as show() gives it (for the tests: what a command line parsed into).
template <class S>
std::map<std::string, std::string> shownValues(const CommandSpec<S>& spec, const S& settings) {
  std::map<std::string, std::string> out;
  for (const OptionGroup<S>& g : spec.groups) {
    for (const Option<S>& o : g.options) out[o.name] = o.show(settings);
  }
  return out;
}

/// "{default}" in `help` replaced by `value`; `*used` says whether it was there.
std::string fillDefault(const std::string& help, const std::string& value, bool* used);

template <class S>
CommandDoc describe(const CommandSpec<S>& spec) {
  CommandDoc doc;
  for (const Positional<S>& p : spec.positionals) {
    doc.positionals.emplace_back(p.name, p.required);
    doc.positional_examples.push_back(p.example);
  }
  doc.description = spec.description;
  doc.rules = spec.rules;
  doc.epilogue = spec.epilogue;
  const S defaults{};
  for (const OptionGroup<S>& g : spec.groups) {
    if (doc.sections.empty() || doc.sections.back().first != g.title) {
      doc.sections.emplace_back(g.title, std::vector<OptionDoc>{});
    }
    for (const Option<S>& o : g.options) {
      OptionDoc d{o.name, o.placeholder, "", "", o.example, o.kind};
      bool used = false;
      const std::string value = o.show(defaults);
      d.help = fillDefault(o.help, value, &used);
      if (used) d.default_value = value;
      doc.sections.back().second.push_back(std::move(d));
    }
  }
  return doc;
}

}  // namespace relume::cli
