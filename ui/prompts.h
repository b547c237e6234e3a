#pragma once
// The window's questions before an edit that cannot be taken back by undo alone: quitting with
// unsaved work (window close or Ctrl+Q: save, quit without saving (the work stays in the
// autosave, which reopening the project offers), or go back), and opening another image inside a
// project (it replaces the project's probe).
#include <string>

namespace relume {

enum class QuitChoice { kNone, kSave, kQuitWithoutSaving, kCancel };

/// Draws the modal while `*open`; returns the choice made this frame (kNone while undecided).
/// `enter` saves, `escape` goes back (this frame's key presses, from the window's events);
/// Ctrl+Q again (handled by the caller) quits without saving. `project_name` is the file's name,
/// or "untitled" (then Save asks where).
QuitChoice DrawQuitPrompt(bool* open, const std::string& project_name, bool enter, bool escape);

enum class ReplaceProbeChoice { kNone, kReplace, kCancel };

/// Asks whether to replace the probe of `project_name` (`current`) by `next`: the model stays,
/// the estimate is made again. `enter` replaces, `escape` goes back.
ReplaceProbeChoice DrawReplaceProbePrompt(bool* open, const std::string& project_name,
                                          const std::string& current, const std::string& next,
                                          bool enter, bool escape);

}  // namespace relume
