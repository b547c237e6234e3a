#include "ui/help_window.h"

#include <imgui.h>

#include <algorithm>

namespace relume {

namespace {

struct Row {
  const char* what;
  const char* how;
};

void DrawRows(const char* id, const Row* rows, int count) {
  if (!ImGui::BeginTable(id, 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) return;
  ImGui::TableSetupColumn("what", ImGuiTableColumnFlags_WidthFixed, 190.0f);
  ImGui::TableSetupColumn("how", ImGuiTableColumnFlags_WidthStretch);
  for (int i = 0; i < count; ++i) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(rows[i].what);
    ImGui::TableSetColumnIndex(1);
    ImGui::TextWrapped("%s", rows[i].how);
  }
  ImGui::EndTable();
}

void DrawGettingStarted() {
  ImGui::TextWrapped(
      "Relume turns one HDR photograph of a room's light probe into a model of the room and its "
      "light.");
  ImGui::Spacing();
  const Row steps[] = {
      {"1. Open a probe",
       "File > Open probe (Ctrl+O) or drop an .exr, .hdr, .pfm, .jpg or .png onto the window. "
       "A 2:1 panorama opens as it is; a mirror ball's circle is found for you (Open probe "
       "panel: mapping options)."},
      {"2. Look around",
       "Drag with the left button, zoom with the wheel. The View panel sets the exposure "
       "(Auto: the probe's own key) and the tone curve."},
      {"3. Calibrate",
       "Line tool (L): drag along straight room edges, X, Y and Z for their directions; two "
       "lines on each of two axes calibrate the probe's tilt."},
      {"4. Model the room",
       "Wall (W), Ceiling (C), Rectangle (T) for doors and windows, Box (B) for furniture, "
       "Scale (M) for a known distance. The room re-solves after every edit; hover a tool for "
       "what it does."},
      {"5. Estimate",
       "The Estimate button: the materials' reflectances and the important lights, drawn over "
       "the photograph (O steps the overlay). Or import a room mesh (File > Import room mesh)."},
      {"6. Render",
       "The Render button: pick a sphere, a box or furniture, click the floor to drop it, drag "
       "it to move it, its ring to turn it; lit by the room and shadowing it (B: before/after)."},
      {"7. Save the project",
       "File > Save project (Ctrl+S). Unsaved work is autosaved beside it and offered when you "
       "reopen it."},
  };
  DrawRows("##steps", steps, static_cast<int>(sizeof steps / sizeof steps[0]));
  ImGui::Spacing();
  ImGui::TextDisabled(
      "The user guide: docs/user-guide.md (and modelling-mode.md, estimate-mode.md, "
      "render-mode.md).");
}

void DrawKeys() {
  const Row keys[] = {
      {"turn the view", "left-drag (Navigate), right or middle drag (every tool), arrow keys"},
      {"zoom", "mouse wheel, + and -"},
      {"reset the view", "R"},
      {"tools", "N Navigate, L Line, W Wall, C Ceiling, T Rectangle, B Box, M Scale, S Select"},
      {"line axis", "X, Y, Z; Shift+X/Y/Z moves the selected line to that axis"},
      {"vanishing lines, loupe", "V, G"},
      {"cancel, delete", "Escape cancels a placement, Delete removes the selection"},
      {"estimate overlay", "O steps reflectance, radiance, visibility, hidden patches, off"},
      {"render objects",
       "Q/E turn the selected object 15 degrees, [ and ] scale it, Delete removes it, "
       "B before/after "
       "(while the Render panel is shown), Escape cancels a drop"},
      {"undo, redo", "Ctrl+Z, Ctrl+Shift+Z (or Ctrl+Y)"},
      {"open a probe", "Ctrl+O"},
      {"save", "Ctrl+S saves the project (before there is one: the view), Ctrl+Shift+S save as"},
      {"screenshot", "F12 (a PNG in the current folder)"},
      {"help", "F1"},
      {"quit", "Ctrl+Q (asks first with unsaved work; Ctrl+Q again quits, the autosave keeps it)"},
  };
  DrawRows("##keys", keys, static_cast<int>(sizeof keys / sizeof keys[0]));
}

void DrawAbout() {
  ImGui::TextUnformatted("Relume " RELUME_VERSION_TEXT);
  ImGui::TextWrapped(
      "Light probes to rooms: probe conversion, interactive room modelling, reflectance and "
      "light estimation, after Grosch 2005 (PanoAR). Dear ImGui " IMGUI_VERSION ".");
  ImGui::TextWrapped("The command line: relume help. The documentation: docs/ in the source tree.");
}

}  // namespace

const char* helpPageTitle(HelpPage page) {
  constexpr const char* kTitles[] = {"Getting started", "Keyboard and mouse", "About Relume"};
  return kTitles[static_cast<int>(page)];
}

void DrawHelpWindow(HelpState& state) {
  if (!state.open) return;
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(640.0f, viewport->Size.x - 40.0f),
                                  std::min(520.0f, viewport->Size.y - 80.0f)),
                           ImGuiCond_Appearing);
  if (!ImGui::Begin("Help", &state.open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return;
  }
  if (ImGui::BeginTabBar("##help")) {
    for (int p = 0; p < kHelpPageCount; ++p) {
      const HelpPage page = static_cast<HelpPage>(p);
      const ImGuiTabItemFlags flags =
          state.select && page == state.page ? ImGuiTabItemFlags_SetSelected : 0;
      if (ImGui::BeginTabItem(helpPageTitle(page), nullptr, flags)) {
        state.page = page;
        if (page == HelpPage::kGettingStarted) DrawGettingStarted();
        if (page == HelpPage::kKeys) DrawKeys();
        if (page == HelpPage::kAbout) DrawAbout();
        ImGui::EndTabItem();
      }
    }
    ImGui::EndTabBar();
  }
  state.select = false;
  ImGui::End();
}

}  // namespace relume
