#include "ui/file_browser_widget.h"

#include <imgui.h>

namespace relume {

bool DrawFileBrowser(const char* id, FileBrowserState& browser, std::string& path, float height) {
  browser.refresh();
  ImGui::TextUnformatted(browser.folder.string().c_str());
  bool confirm = false;
  if (ImGui::BeginChild(id, ImVec2(0, height), true)) {
    if (ImGui::Selectable("[..] up", false, ImGuiSelectableFlags_AllowDoubleClick) &&
        ImGui::IsMouseDoubleClicked(0)) {
      browser.up();
    }
    if (!browser.error.empty()) {
      ImGui::PushTextWrapPos(0.0f);
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", browser.error.c_str());
      ImGui::PopTextWrapPos();
    }
    std::filesystem::path enter;
    for (const FolderEntry& e : browser.entries) {
      const std::string full = (browser.folder / e.name).string();
      const std::string label = e.is_folder ? "[dir] " + e.name : e.name;
      if (ImGui::Selectable(label.c_str(), !e.is_folder && path == full,
                            ImGuiSelectableFlags_AllowDoubleClick)) {
        if (e.is_folder) {
          if (ImGui::IsMouseDoubleClicked(0)) enter = browser.folder / e.name;
        } else {
          path = full;
          if (ImGui::IsMouseDoubleClicked(0)) confirm = true;
        }
      }
    }
    if (!enter.empty()) browser.enter(enter);
  }
  ImGui::EndChild();
  return confirm;
}

}  // namespace relume
