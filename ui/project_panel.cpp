#include "ui/project_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include "ui/file_browser_widget.h"
#include "ui/panel_message.h"

namespace relume {

bool DrawProjectDialog(bool* open, ProjectDialogState& state) {
  const bool opening = state.mode == ProjectDialogState::Mode::kOpen;
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(viewport->Size.x * 0.5f, viewport->Size.y * 0.35f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(520, 0), ImGuiCond_Appearing);
  // One window for both modes, so the title names the mode but the id stays.
  const char* title =
      opening ? "Open project###project_dialog" : "Save project as###project_dialog";
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return false;
  }
  ImGui::PushTextWrapPos(0.0f);  // long texts wrap at the panel's edge
  if (state.focus_path) {
    ImGui::SetKeyboardFocusHere();
    state.focus_path = false;
  }
  bool confirm =
      ImGui::InputText("project file", &state.path, ImGuiInputTextFlags_EnterReturnsTrue);
  if (DrawFileBrowser("##projects", state.browser, state.path, 150.0f)) confirm = true;
  ImGui::TextDisabled(opening ? "a .relume.json project; a newer autosave beside it is used"
                              : "written atomically; the probe path is stored relative to it");
  if (ImGui::Button(opening ? "Open" : "Save")) confirm = true;
  ImGui::SameLine();
  if (ImGui::Button("Close") && open) *open = false;
  DrawPanelMessage(state.message, state.message_is_error);
  ImGui::PopTextWrapPos();
  ImGui::End();
  return confirm;
}

}  // namespace relume
