#include "ui/save_view_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

namespace relume {

bool DrawSaveViewPanel(const char* title, bool* open, SaveViewState& state) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(viewport->Size.x * 0.5f, viewport->Size.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(420, 0), ImGuiCond_Appearing);
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return false;
  }
  if (state.focus_path) {
    ImGui::SetKeyboardFocusHere();
    state.focus_path = false;
  }
  bool save = ImGui::InputText("path", &state.path, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::TextDisabled(".png: tone-mapped 8-bit; .exr/.hdr/.pfm: linear radiance");
  if (ImGui::Button("Save")) save = true;
  ImGui::SameLine();
  if (ImGui::Button("Close") && open) *open = false;
  if (!state.message.empty()) {
    const ImVec4 colour =
        state.message_is_error ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.7f, 0.8f, 0.7f, 1);
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextColored(colour, "%s", state.message.c_str());
    ImGui::PopTextWrapPos();
  }
  ImGui::End();
  return save;
}

}  // namespace relume
