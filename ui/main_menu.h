#pragma once
// The main menu bar: File (Open, Save view, Quit), Edit (Undo, Redo), View (panel toggles).
namespace relume {

/// Which panels are shown; owned by the app (STYLE.md: visibility owned by the app).
struct PanelVisibility {
  bool open_panel = true;
  bool view_panel = true;
  bool save_view = false;  // the "Save view as" dialog
};

struct MenuActions {
  bool open = false;  // focus the open panel
  bool save_view = false;
  bool quit = false;
  bool undo = false;
  bool redo = false;
  bool reset_view = false;
};

MenuActions DrawMainMenu(PanelVisibility& panels, bool can_undo, bool can_redo);

}  // namespace relume
