#include "ui/estimate/room_mesh_dialog.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>

#include "ui/file_browser_widget.h"
#include "ui/panel_message.h"

namespace relume {

bool isSupportedMesh(const std::filesystem::path& path) {
  const std::string ext = lowercaseExtension(path);
  return ext == ".obj" || ext == ".ply";
}

bool DrawRoomMeshDialog(bool* open, RoomMeshDialogState& state) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(viewport->Size.x * 0.5f, viewport->Size.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(480, 0), ImGuiCond_Appearing);
  if (!ImGui::Begin("Import room mesh", open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return false;
  }
  ImGui::PushTextWrapPos(0.0f);  // long texts wrap at the panel's edge
  bool confirm = false;
  ImGui::PushItemWidth(-130.0f);
  if (state.focus_path) {
    ImGui::SetKeyboardFocusHere();
    state.focus_path = false;
  }
  confirm = ImGui::InputText("mesh file", &state.path, ImGuiInputTextFlags_EnterReturnsTrue);
  if (DrawFileBrowser("##meshes", state.browser, state.path, 130.0f)) confirm = true;
  ImGui::InputDouble("metres per unit", &state.metres_per_unit, 0.01, 0.1, "%.4g");
  state.metres_per_unit = std::clamp(state.metres_per_unit, 1e-6, 1e6);
  ImGui::Checkbox("flip faces (normals point out of the room)", &state.flip_faces);
  ImGui::TextDisabled(
      "OBJ (groups from usemtl, colours from the MTL) or PLY; the probe's place "
      "in it is set in the Estimate panel");
  ImGui::BeginDisabled(state.path.empty());
  if (ImGui::Button("Import")) confirm = true;
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Close") && open) *open = false;
  DrawPanelMessage(state.message, state.message_is_error);
  ImGui::PopItemWidth();
  ImGui::PopTextWrapPos();
  ImGui::End();
  return confirm && !state.path.empty();
}

}  // namespace relume
