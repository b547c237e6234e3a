#include "ui/main_menu.h"

#include <imgui.h>

namespace relume {

MenuActions DrawMainMenu(PanelVisibility& panels, bool can_undo, bool can_redo) {
  MenuActions actions;
  if (!ImGui::BeginMainMenuBar()) return actions;
  if (ImGui::BeginMenu("File")) {
    actions.open = ImGui::MenuItem("Open...", "Ctrl+O");
    actions.save_view = ImGui::MenuItem("Save as (view, lat-long map, cube cross)...", "Ctrl+S");
    ImGui::Separator();
    actions.quit = ImGui::MenuItem("Quit", "Ctrl+Q");
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    actions.undo = ImGui::MenuItem("Undo", "Ctrl+Z", false, can_undo);
    actions.redo = ImGui::MenuItem("Redo", "Ctrl+Shift+Z", false, can_redo);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Open panel", nullptr, &panels.open_panel);
    ImGui::MenuItem("View panel", nullptr, &panels.view_panel);
    ImGui::Separator();
    actions.reset_view = ImGui::MenuItem("Reset view", "R");
    ImGui::EndMenu();
  }
  // A small toolbar in the bar itself: undo/redo at hand.
  ImGui::Separator();
  ImGui::BeginDisabled(!can_undo);
  if (ImGui::SmallButton("Undo")) actions.undo = true;
  ImGui::EndDisabled();
  ImGui::BeginDisabled(!can_redo);
  if (ImGui::SmallButton("Redo")) actions.redo = true;
  ImGui::EndDisabled();
  ImGui::EndMainMenuBar();
  return actions;
}

}  // namespace relume
