#pragma once
// Error kinds (STYLE.md "Errors"):
//  - RELUME_REQUIRE: a precondition the caller broke -> throws relume::PreconditionError.
//  - RELUME_ASSERT: a debug-only invariant.
//  - Expected<T>: a failure that is expected (a file that does not parse, a solve that does not
//    converge) comes back as a value carrying a message that names the file/line/pick.
#include <cassert>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace relume {

struct PreconditionError : std::logic_error {
  using std::logic_error::logic_error;
};

#define RELUME_REQUIRE(cond, msg)                                                         \
  do {                                                                                    \
    if (!(cond)) throw ::relume::PreconditionError(std::string(__func__) + ": " + (msg)); \
  } while (0)
#define RELUME_ASSERT(cond) assert(cond)

/// An expected failure: what went wrong, naming the file (and line or pick) involved.
struct Error {
  std::string message;
};

/// A value or an Error. Minimal std::expected for C++20.
template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::move(value)) {}
  Expected(Error error) : state_(std::move(error)) {}

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  T& value() & {
    if (!ok()) throw std::runtime_error(error().message);
    return std::get<T>(state_);
  }
  const T& value() const& {
    if (!ok()) throw std::runtime_error(error().message);
    return std::get<T>(state_);
  }
  T&& value() && {
    if (!ok()) throw std::runtime_error(error().message);
    return std::get<T>(std::move(state_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

/// Success or an Error, for operations that produce nothing (writing a file).
struct Status {
  std::optional<Error> failure;
  static Status success() { return {}; }
  Status() = default;
  Status(Error e) : failure(std::move(e)) {}
  bool ok() const { return !failure.has_value(); }
  explicit operator bool() const { return ok(); }
  const std::string& message() const {
    static const std::string kEmpty;
    return failure ? failure->message : kEmpty;
  }
};

}  // namespace relume
