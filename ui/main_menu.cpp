#include "ui/main_menu.h"

#include <imgui.h>

#include "ui/help_window.h"
#include "ui/modelling/modelling_tools.h"
#include "ui/panel_message.h"

namespace relume {

namespace {

constexpr const char* kEstimateHelp =
    "Estimate the room's materials (their reflectances) and its important lights from the "
    "probe and the modelled room (or an imported room mesh), in the background.";
constexpr const char* kRenderHelp =
    "Place virtual objects (furniture, a sphere, a box) in the photograph, lit by the room "
    "and casting shadows onto it (after the estimate).";

}  // namespace

MenuActions DrawMainMenu(PanelVisibility& panels, bool can_undo, bool can_redo, int current_tool) {
  MenuActions actions;
  if (!ImGui::BeginMainMenuBar()) return actions;
  if (ImGui::BeginMenu("File")) {
    actions.new_project = ImGui::MenuItem("New project (from the probe shown)");
    actions.open_project = ImGui::MenuItem("Open project...");
    actions.save_project = ImGui::MenuItem("Save project", "Ctrl+S");
    actions.save_project_as = ImGui::MenuItem("Save project as...", "Ctrl+Shift+S");
    actions.import_room_mesh = ImGui::MenuItem("Import room mesh (OBJ, PLY)...");
    ImGui::Separator();
    actions.open = ImGui::MenuItem("Open probe...", "Ctrl+O");
    actions.save_view = ImGui::MenuItem("Save view as (view, lat-long map, cube cross)...");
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
    ImGui::MenuItem("Modelling panel", nullptr, &panels.modelling_panel);
    ImGui::MenuItem("Estimate panel", nullptr, &panels.estimate_panel);
    ImGui::MenuItem("Render panel", nullptr, &panels.render_panel);
    ImGui::Separator();
    actions.reset_view = ImGui::MenuItem("Reset view", "R");
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Tools")) {
    for (int t = 0; t < kToolCount; ++t) {
      const Tool tool = static_cast<Tool>(t);
      if (ImGui::MenuItem(toolName(tool), toolKey(tool), current_tool == t)) actions.tool = t;
      ItemTooltip(toolHelp(tool));
    }
    ImGui::Separator();
    actions.estimate = ImGui::MenuItem("Estimate (reflectances, lights)");
    ItemTooltip(kEstimateHelp);
    actions.render = ImGui::MenuItem("Render (virtual objects)");
    ItemTooltip(kRenderHelp);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    for (int p = 0; p < kHelpPageCount; ++p) {
      const HelpPage page = static_cast<HelpPage>(p);
      if (ImGui::MenuItem(helpPageTitle(page), p == 0 ? "F1" : nullptr)) actions.help_page = p;
    }
    ImGui::EndMenu();
  }
  // A small toolbar in the bar itself: undo/redo at hand.
  ImGui::Separator();
  ImGui::BeginDisabled(!can_undo);
  if (ImGui::SmallButton("Undo")) actions.undo = true;
  ItemTooltip("Undo the last edit (Ctrl+Z): a view change, a tool's action, a panel edit.");
  ImGui::EndDisabled();
  ImGui::BeginDisabled(!can_redo);
  if (ImGui::SmallButton("Redo")) actions.redo = true;
  ItemTooltip("Redo (Ctrl+Shift+Z).");
  ImGui::EndDisabled();
  // The step after modelling.
  ImGui::Separator();
  if (ImGui::SmallButton("Estimate")) actions.estimate = true;
  ItemTooltip(kEstimateHelp);
  actions.estimate_button_x =
      static_cast<int>(0.5f * (ImGui::GetItemRectMin().x + ImGui::GetItemRectMax().x));
  actions.estimate_button_y =
      static_cast<int>(0.5f * (ImGui::GetItemRectMin().y + ImGui::GetItemRectMax().y));
  // And the step after the estimate.
  if (ImGui::SmallButton("Render")) actions.render = true;
  ItemTooltip(kRenderHelp);
  actions.render_button_x =
      static_cast<int>(0.5f * (ImGui::GetItemRectMin().x + ImGui::GetItemRectMax().x));
  actions.render_button_y =
      static_cast<int>(0.5f * (ImGui::GetItemRectMin().y + ImGui::GetItemRectMax().y));
  ImGui::EndMainMenuBar();
  return actions;
}

}  // namespace relume
