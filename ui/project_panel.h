#pragma once
// The project dialog: a path field for "Open project" and "Save project as", with the last
// message (an error names the file and field).
#include <string>

namespace relume {

struct ProjectDialogState {
  enum class Mode { kOpen, kSaveAs };
  Mode mode = Mode::kOpen;
  std::string path = "room.relume.json";
  bool focus_path = false;  // focus the path field on the next draw
  std::string message;
  bool message_is_error = false;
};

/// Returns true when the user confirmed (Enter or the button) with state.path.
bool DrawProjectDialog(bool* open, ProjectDialogState& state);

}  // namespace relume
