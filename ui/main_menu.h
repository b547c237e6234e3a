#pragma once
// The main menu bar: File (projects: New, Open, Save, Save as; Import room mesh; probes: Open,
// Save view; Quit), Edit (Undo, Redo), View (panel toggles), Tools (the modelling tools, then
// Estimate; each with its tooltip), Help (Getting started, Keyboard and mouse, About), and a
// small toolbar: Undo, Redo, Estimate (the step after modelling).
namespace relume {

/// Which panels are shown; owned by the app (STYLE.md: visibility owned by the app).
struct PanelVisibility {
  bool open_panel = true;
  bool view_panel = true;
  bool save_view = false;  // the "Save view as" dialog
  bool modelling_panel = true;
  bool project_dialog = false;    // "Open project" / "Save project as"
  bool estimate_panel = false;    // the Estimate step (radiometry)
  bool room_mesh_dialog = false;  // "Import room mesh"
  bool render_panel = false;      // the Render step (virtual objects)
};

struct MenuActions {
  bool open = false;  // focus the open panel
  bool save_view = false;
  bool quit = false;
  bool undo = false;
  bool redo = false;
  bool reset_view = false;
  bool new_project = false;
  bool open_project = false;
  bool save_project = false;
  bool save_project_as = false;
  bool import_room_mesh = false;
  bool estimate = false;  // show the Estimate panel and start an estimate
  bool render = false;    // show the Render panel
  int tool = -1;          // a Tools menu choice (Tool as int), -1: none
  int help_page = -1;     // a Help menu choice (HelpPage as int), -1: none
  /// The centre of the toolbar's Estimate button, window pixels (for tests that click it).
  int estimate_button_x = 0, estimate_button_y = 0;
  int render_button_x = 0, render_button_y = 0;  // and of its Render button
};

MenuActions DrawMainMenu(PanelVisibility& panels, bool can_undo, bool can_redo,
                         int current_tool = -1);

}  // namespace relume
