#include "ui/estimate/room_mesh_dialog.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>

#include "ui/panel_message.h"

namespace relume {

bool isSupportedMesh(const std::filesystem::path& path) {
  const std::string ext = lowercaseExtension(path);
  return ext == ".obj" || ext == ".ply";
}

Expected<std::vector<FolderEntry>> listMeshFolder(const std::filesystem::path& folder) {
  return listFolder(folder, isSupportedMesh);
}

void RoomMeshDialogState::enter(const std::filesystem::path& new_folder) {
  folder = normalisedFolder(new_folder);
  stale = true;
}

bool DrawRoomMeshDialog(bool* open, RoomMeshDialogState& state) {
  if (state.stale) {
    state.stale = false;
    Expected<std::vector<FolderEntry>> listed = listMeshFolder(state.folder);
    state.entries = listed ? std::move(listed.value()) : std::vector<FolderEntry>{};
    state.listing_error = listed ? std::string() : listed.error().message;
  }
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(viewport->Size.x * 0.5f, viewport->Size.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(480, 0), ImGuiCond_Appearing);
  if (!ImGui::Begin("Import room mesh", open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return false;
  }
  bool confirm = false;
  ImGui::PushItemWidth(-130.0f);
  if (state.focus_path) {
    ImGui::SetKeyboardFocusHere();
    state.focus_path = false;
  }
  confirm = ImGui::InputText("mesh file", &state.path, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::TextUnformatted(state.folder.string().c_str());
  if (ImGui::BeginChild("##meshes", ImVec2(0, 130), true)) {
    if (ImGui::Selectable("[..] up", false, ImGuiSelectableFlags_AllowDoubleClick) &&
        ImGui::IsMouseDoubleClicked(0)) {
      state.enter(state.folder.parent_path());
    }
    if (!state.listing_error.empty()) {
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", state.listing_error.c_str());
    }
    std::filesystem::path enter;
    for (const FolderEntry& e : state.entries) {
      const std::string full = (state.folder / e.name).string();
      const std::string label = e.is_folder ? "[dir] " + e.name : e.name;
      if (ImGui::Selectable(label.c_str(), !e.is_folder && state.path == full,
                            ImGuiSelectableFlags_AllowDoubleClick)) {
        if (e.is_folder) {
          if (ImGui::IsMouseDoubleClicked(0)) enter = state.folder / e.name;
        } else {
          state.path = full;
          if (ImGui::IsMouseDoubleClicked(0)) confirm = true;
        }
      }
    }
    if (!enter.empty()) state.enter(enter);
  }
  ImGui::EndChild();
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
  ImGui::End();
  return confirm && !state.path.empty();
}

}  // namespace relume
