#pragma once
// "Save view as": a path field; the extension picks the format (.png tone-mapped, .exr linear).
#include <string>

namespace relume {

struct SaveViewState {
  std::string path = "relume-view.png";
  std::string message;
  bool message_is_error = false;
  bool focus_path = false;  // focus the path field on the next draw (set when opened)
};

/// Returns true when the user asked to save to state.path.
bool DrawSaveViewPanel(const char* title, bool* open, SaveViewState& state);

}  // namespace relume
