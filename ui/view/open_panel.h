#pragma once
// The open panel: a path field, a small file browser, the mapping options, and the progress of
// the load running in the background.
#include <string>

#include "ui/file_browser.h"
#include "ui/viewer_settings.h"

namespace relume {

struct OpenPanelState {
  std::string path;     // the file to open
  ProbeSource mapping;  // how to read the next file opened (its path is `path`)
  FileBrowserState browser;
  bool focus_path = false;  // Ctrl+O: focus the path field on the next draw
  std::string message;      // last failure (or note), shown in the panel
  bool message_is_error = false;
};

/// What the background load is doing, for the progress bar.
struct LoadProgress {
  bool running = false;
  float fraction = 0.0f;
  std::string phase;
};

struct OpenPanelResult {
  bool open = false;    // open state.path with state.mapping
  bool cancel = false;  // cancel the running load
};

OpenPanelResult DrawOpenPanel(const char* title, bool* open, OpenPanelState& state,
                              const LoadProgress& progress);

}  // namespace relume
