#pragma once
// The window's project actions: File > New, Open, Save and Save as (Ctrl+S, Ctrl+Shift+S), the
// project dialog, the autosave, the prompts before replacing a project's probe and before
// quitting with unsaved work, and what a finished probe load makes of the document. Owns the
// project session; edits the document and the undo history the loop keeps.
#include <filesystem>
#include <functional>
#include <string>

#include "ui/mode.h"
#include "ui/project_panel.h"
#include "ui/undo_stack.h"

namespace relume {

class ProjectActions final : public ModeController {
 public:
  /// `replaced` is called when the document was replaced (a new or an opened project).
  ProjectActions(DocumentState& doc, UndoStack<DocumentState>& undo, ProbeDisplay& display,
                 EventLog& log, PanelVisibility& visible, std::filesystem::path folder,
                 std::function<void()> replaced);
  const char* name() const override { return "project"; }

  const ProjectSession& session() const { return session_; }
  bool unsaved() const { return hasUnsavedChanges(session_, doc_); }
  /// The status bar's project field: its name, "*" with unsaved work.
  std::string statusField() const override;

  /// Opens the project at `path` (its probe loads in the background); false with the error
  /// shown when it does not open.
  bool open(const std::string& path);
  bool save(const std::string& path);
  /// Opens `source`, asking first when it would replace a saved project's probe.
  void openProbe(const ProbeSource& source);
  /// A finished probe load becomes the document's probe (opening one is an undo step).
  void probeLoaded(const ProbeDisplay::Finished& done) override;

  /// The frame's project actions, after the modes' input and the main menu: the menu's and the
  /// keyboard's project commands, the prompts and the project dialog. An opened project
  /// replaces `frame.edited` too; Ctrl+S that saves the project is not "Save view as".
  void actions(Frame& frame);
  /// Frame time passed; an autosave when one is due.
  void tick(double seconds);
  /// The window's close button: with unsaved work it asks first (and says so by returning
  /// false), else true.
  bool closeRequested();
  /// Ctrl+Q or File > Quit: quits when there is nothing to lose or the prompt is already up
  /// (the second Ctrl+Q quits without saving; the autosave keeps the work), else asks.
  void quitRequested();
  bool quitting() const { return quit_; }
  /// On the way out: unsaved work goes to the autosave (reopening the project offers it).
  void autosaveOnQuit();

  /// A message of the window's own (a screenshot, an upload error).
  void say(std::string text, bool is_error) { message_.set(std::move(text), is_error); }

 private:
  void autosave(const char* why);
  void showDialog(ProjectDialogState::Mode mode);
  void askBeforeQuitting();

  DocumentState& doc_;
  UndoStack<DocumentState>& undo_;
  ProbeDisplay& display_;
  EventLog& log_;
  PanelVisibility& visible_;
  std::filesystem::path folder_;  // where the autosave of an untitled project goes
  std::function<void()> replaced_;
  ProjectSession session_;
  ProjectDialogState dialog_;
  bool quit_prompt_ = false;  // asking before quitting with unsaved work
  bool quit_ = false;
  bool replace_prompt_ = false;  // asking before replacing the project's probe
  ProbeSource pending_probe_;
};

}  // namespace relume
