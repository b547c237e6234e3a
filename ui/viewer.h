#pragma once
// The window: the loop that orders the modes (ui/mode.h: view, estimate, modelling), routes the
// frame's input to them, keeps the one undo document (view settings + model) and the project
// session, and shows the main menu, the prompts and the status bar. Each mode keeps its own
// state; the loop owns only their lifetimes.
#include <string>

#include "reconstruct/base/result.h"

namespace relume {

struct ViewerOptions {
  std::string probe_path;  // opened at start (empty: none)
  /// A scene project opened at start (its probe, view and model; a newer autosave is used);
  /// takes the place of probe_path when it opens.
  std::string project_path;
  int width = 1280;  // window size
  int height = 720;
  /// Test hooks: quit after this many frames (0: run until closed); GL errors then make the
  /// exit code non-zero.
  int max_frames = 0;
  /// Saves the last frame (with the UI) as PNG on exit (empty: no).
  std::string screenshot_path;
  /// Test hooks: log widgets' screen places for tests that click them (EventLog, ui/mode.h).
  bool test_hooks = false;
  /// Redraw continuously instead of waiting for input when idle (for measuring frame times).
  bool continuous = false;
};

/// Runs the window until it is closed. An Error when no window could be opened (no display, no
/// GL 4.5); otherwise the exit code: 0, 2 when GL errors occurred with max_frames set, 3 when
/// the exit screenshot could not be written.
Expected<int> runViewer(const ViewerOptions& options);

}  // namespace relume
