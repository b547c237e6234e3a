#include "app/cli_args.h"

#include "app/cli_options.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <system_error>
#include <utility>

namespace relume::cli {

ArgCursor::ArgCursor(std::vector<std::string> args) : args_(std::move(args)) {}

std::string ArgCursor::next() {
  if (has_pending_value_) throw UsageError("unexpected value '" + pending_value_ + "'");
  std::string arg = args_.at(index_++);
  const size_t equals = arg.find('=');
  if (arg.rfind("--", 0) == 0 && equals != std::string::npos) {
    pending_value_ = arg.substr(equals + 1);
    has_pending_value_ = true;
    arg.resize(equals);
  }
  return arg;
}

std::string ArgCursor::value(const std::string& option) {
  if (has_pending_value_) {
    has_pending_value_ = false;
    if (pending_value_.empty()) throw UsageError(option + ": missing value");
    return std::move(pending_value_);
  }
  // A following option is not a value: `--width --height 5` lacks the width.
  if (done() || (looksLikeOption(args_[index_]) && args_[index_] != "-")) {
    throw UsageError(option + ": missing value");
  }
  return args_[index_++];
}

void ArgCursor::noValue(const std::string& option) {
  if (has_pending_value_)
    throw UsageError(option + ": takes no value, got '" + pending_value_ + "'");
}

bool looksLikeOption(const std::string& arg) {
  if (arg.size() < 2 || arg[0] != '-') return false;
  const char c = arg[1];
  return !(c == '.' || (c >= '0' && c <= '9'));
}

namespace {

[[noreturn]] void badValue(const std::string& option, const char* expected,
                           const std::string& text) {
  throw UsageError(option + ": expected " + expected + ", got '" + text + "'");
}

bool parseFloatText(const std::string& text, float* out) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(begin, end, *out);
  return begin != end && ec == std::errc() && ptr == end && std::isfinite(*out);
}

}  // namespace

// The option tables' number parser (cli_options.h), for the callers that parse by hand.
int parsePositiveInt(const std::string& option, const std::string& text) {
  return parseNumber<int>(option, text, positive());
}

float parseFloat(const std::string& option, const std::string& text) {
  return parseNumber<float>(option, text, anyNumber());
}

float parsePositiveFloat(const std::string& option, const std::string& text) {
  return parseNumber<float>(option, text, positive());
}

std::vector<float> parseFloatList(const std::string& option, const std::string& text,
                                  size_t count) {
  std::vector<float> values;
  bool well_formed = true;
  for (size_t start = 0;;) {
    const size_t comma = text.find(',', start);
    float value = 0.0f;
    // substr's count may run past the end: the last item takes the rest.
    if (!parseFloatText(text.substr(start, comma - start), &value)) {
      well_formed = false;
      break;
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (!well_formed || values.size() != count) {
    const std::string expected = std::to_string(count) + " comma-separated numbers";
    badValue(option, expected.c_str(), text);
  }
  return values;
}

glm::ivec2 parseSize(const std::string& option, const std::string& text) {
  const size_t x = text.find_first_of("xX");
  const auto isPositiveInt = [](const std::string& part) {
    int value = 0;
    const char* end = part.data() + part.size();
    const auto [ptr, ec] = std::from_chars(part.data(), end, value);
    return !part.empty() && ec == std::errc() && ptr == end && value > 0;
  };
  if (x == std::string::npos || !isPositiveInt(text.substr(0, x)) ||
      !isPositiveInt(text.substr(x + 1))) {
    badValue(option, "WIDTHxHEIGHT with positive integers (e.g. 960x540)", text);
  }
  return {std::stoi(text.substr(0, x)), std::stoi(text.substr(x + 1))};
}

int commandFailure(const std::string& command, const std::string& message) {
  std::cerr << "relume " << command << ": " << message << "\n";
  return 1;
}

std::string fixed(double x, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, x);
  return text;
}

}  // namespace relume::cli
