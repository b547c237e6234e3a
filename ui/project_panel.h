#pragma once
// The project dialog: a path field and a browser of folders and project files for "Open
// project" and "Save project as", with the last message (an error names the file and field).
#include <string>

#include "ui/file_browser.h"

namespace relume {

struct ProjectDialogState {
  ProjectDialogState() { browser.accept = isProjectFile; }
  enum class Mode { kOpen, kSaveAs };
  Mode mode = Mode::kOpen;
  std::string path = "room.relume.json";
  FileBrowserState browser;  // its folder follows the path when the dialog opens
  bool focus_path = false;   // focus the path field on the next draw
  std::string message;
  bool message_is_error = false;
};

/// Returns true when the user confirmed (Enter or the button) with state.path.
bool DrawProjectDialog(bool* open, ProjectDialogState& state);

}  // namespace relume
