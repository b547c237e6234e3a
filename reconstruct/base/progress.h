#pragma once
// Progress and cancellation for long radiometry steps (DESIGN.md section 3: long work runs off
// the UI thread with progress and cancel). A step calls the function now and then with the
// fraction of the step done and the step's name; a false return asks it to stop, and the step
// then returns an Error whose message is kCancelledMessage.
#include <functional>
#include <string_view>

namespace relume {

/// fraction in [0,1] of the named stage; return false to cancel. May be empty (never cancels).
/// Called from one thread at a time (steps serialise their calls).
using ProgressFn = std::function<bool(double fraction, std::string_view stage)>;

inline constexpr const char* kCancelledMessage = "cancelled";

/// Calls `progress` when set; true when the work should go on.
inline bool reportProgress(const ProgressFn& progress, double fraction, std::string_view stage) {
  return !progress || progress(fraction, stage);
}

}  // namespace relume
