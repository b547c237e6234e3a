#include "app/cli_options.h"

#include <algorithm>
#include <sstream>

namespace relume::cli {

namespace {

constexpr size_t kUsageWidth = 96;  // the usage text's lines wrap before this column
constexpr size_t kMinOptionColumn = 17;

// "a positive integer", "a number >= 0": what a value of `rule` looks like.
std::string expected(bool integer, const NumberRule& rule) {
  const char* what = integer ? "integer" : "number";
  switch (rule.sign) {
    case NumberRule::Sign::kPositive:
      return std::string("a positive ") + what;
    case NumberRule::Sign::kNonNegative:
      return std::string(integer ? "an integer" : "a number") + " >= 0";
    case NumberRule::Sign::kAny:
      break;
  }
  return integer ? "an integer" : "a number";
}

// `text` wrapped into lines of at most `width` characters, continuation lines indented by
// `indent`; the first line starts at `indent` too (the caller pads up to it).
std::string wrapped(const std::string& text, size_t indent, size_t width) {
  std::istringstream words(text);
  std::string out, word;
  size_t column = indent;
  bool first = true;
  while (words >> word) {
    if (!first && column + 1 + word.size() > width) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
      first = true;
    }
    if (!first) {
      out += ' ';
      ++column;
    }
    out += word;
    column += word.size();
    first = false;
  }
  return out;
}

}  // namespace

bool isHelpFlag(const std::string& arg) { return arg == "--help" || arg == "-h"; }

void checkNumber(const std::string& option, const std::string& text, double value, bool integer,
                 const NumberRule& rule) {
  const bool sign_ok = rule.sign == NumberRule::Sign::kPositive      ? value > 0.0
                       : rule.sign == NumberRule::Sign::kNonNegative ? value >= 0.0
                                                                     : !std::isnan(value);
  if (!sign_ok) {
    throw UsageError(option + ": expected " + expected(integer, rule) + ", got '" + text + "'");
  }
  if (value >= rule.min && value <= rule.max) return;
  std::string range;
  if (std::isfinite(rule.min) && std::isfinite(rule.max)) {
    range = "in [" + showNumber(rule.min) + ", " + showNumber(rule.max) + "]";
  } else if (std::isfinite(rule.min)) {
    range = "at least " + showNumber(rule.min);
  } else {
    range = "at most " + showNumber(rule.max);
  }
  throw UsageError(option + ": must be " + range + ", got '" + text + "'");
}

std::string showNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void requireText(const std::string& option, const std::string& value) {
  if (value.empty()) throw UsageError(option + ": empty file name");
}

std::string choiceList(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

std::string fillDefault(const std::string& help, const std::string& value, bool* used) {
  static const std::string kMarker = "{default}";
  std::string out = help;
  *used = false;
  for (size_t at = out.find(kMarker); at != std::string::npos; at = out.find(kMarker, at)) {
    out.replace(at, kMarker.size(), value);
    at += value.size();
    *used = true;
  }
  return out;
}

std::vector<OptionDoc> CommandDoc::options() const {
  std::vector<OptionDoc> out;
  for (const auto& [title, section] : sections)
    out.insert(out.end(), section.begin(), section.end());
  return out;
}

std::string CommandDoc::positionalSynopsis() const {
  std::string out;
  for (const auto& [name, required] : positionals) {
    out += (out.empty() ? "" : " ") + (required ? name : "[" + name + "]");
  }
  return out;
}

std::string usageText(const std::string& name, const CommandDoc& doc) {
  const std::vector<OptionDoc> all = doc.options();
  std::string out = "usage: relume " + name;
  if (!doc.positionals.empty()) out += " " + doc.positionalSynopsis();
  if (!all.empty()) out += " [options]";
  out += "\n\n" + doc.description;
  size_t column = kMinOptionColumn;
  for (const OptionDoc& o : all) {
    column =
        std::max(column, o.name.size() + (o.placeholder.empty() ? 0 : 1 + o.placeholder.size()));
  }
  column += 4;  // two spaces before, two after
  for (const auto& [title, section] : doc.sections) {
    out += "\n" + (title.empty() ? std::string("Options") : title) + ":\n";
    for (const OptionDoc& o : section) {
      std::string head = "  " + o.name + (o.placeholder.empty() ? "" : " " + o.placeholder);
      head.resize(column, ' ');
      out += head + wrapped(o.help, column, kUsageWidth) + "\n";
    }
  }
  if (!doc.epilogue.empty()) out += "\n" + doc.epilogue;
  return out;
}

std::string nearestName(const std::string& name, const std::vector<std::string>& candidates,
                        int max_edits) {
  // Levenshtein distance, with a swap of two neighbours counting as one edit ("veiw").
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<int>> d(a.size() + 1, std::vector<int>(b.size() + 1));
    for (size_t i = 0; i <= a.size(); ++i) d[i][0] = static_cast<int>(i);
    for (size_t j = 0; j <= b.size(); ++j) d[0][j] = static_cast<int>(j);
    for (size_t i = 1; i <= a.size(); ++i) {
      for (size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min(
            {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
      }
    }
    return d[a.size()][b.size()];
  };
  std::string best;
  int best_distance = max_edits + 1;
  for (const std::string& candidate : candidates) {
    const int dist = distance(name, candidate);
    if (dist < best_distance) {
      best = candidate;
      best_distance = dist;
    }
  }
  return best;
}

std::string unknownOption(const std::string& option, const std::vector<std::string>& known) {
  std::string message = "unknown option '" + option + "'";
  if (const std::string near = nearestName(option, known); !near.empty()) {
    message += " (did you mean '" + near + "'?)";
  }
  return message;
}

void checkRules(const OptionRules& rules, const std::set<std::string>& given,
                const std::map<std::string, std::string>& placeholders) {
  for (const auto& [option, needed] : rules.needs) {
    if (given.count(option) && !given.count(needed)) {
      const auto placeholder = placeholders.find(needed);
      throw UsageError(option + " needs " + needed +
                       (placeholder == placeholders.end() || placeholder->second.empty()
                            ? ""
                            : " " + placeholder->second));
    }
  }
  for (const auto& [a, b] : rules.excludes) {
    if (given.count(a) && given.count(b)) throw UsageError(a + " and " + b + " exclude each other");
  }
}

void checkPositionalCount(const CommandDoc& doc, const std::vector<std::string>& got) {
  size_t required = 0;
  for (const auto& [name, is_required] : doc.positionals) required += is_required;
  if (got.size() < required) {
    throw UsageError("missing arguments: expected " + doc.positionalSynopsis());
  }
  if (got.size() > doc.positionals.size()) {
    throw UsageError("unexpected argument '" + got[doc.positionals.size()] + "'");
  }
}

}  // namespace relume::cli
