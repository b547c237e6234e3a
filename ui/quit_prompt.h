#pragma once
// The prompt before quitting with unsaved work (window close or Ctrl+Q): save, quit without
// saving (the work stays in the autosave, which reopening the project offers), or go back.
#include <string>

namespace relume {

enum class QuitChoice { kNone, kSave, kQuitWithoutSaving, kCancel };

/// Draws the modal while `*open`; returns the choice made this frame (kNone while undecided).
/// `enter` saves, `escape` goes back (this frame's key presses, from the window's events);
/// Ctrl+Q again (handled by the caller) quits without saving. `project_name` is the file's name,
/// or "untitled" (then Save asks where).
QuitChoice DrawQuitPrompt(bool* open, const std::string& project_name, bool enter, bool escape);

}  // namespace relume
