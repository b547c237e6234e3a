#include "ui/prompts.h"

#include <imgui.h>

namespace relume {

QuitChoice DrawQuitPrompt(bool* open, const std::string& project_name, bool enter, bool escape) {
  constexpr const char* kTitle = "Unsaved changes";
  if (!*open) return QuitChoice::kNone;
  if (!ImGui::IsPopupOpen(kTitle)) ImGui::OpenPopup(kTitle);
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  QuitChoice choice = QuitChoice::kNone;
  if (ImGui::BeginPopupModal(kTitle, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s has changes that are not saved.", project_name.c_str());
    ImGui::TextDisabled("Quitting without saving keeps them in the autosave,");
    ImGui::TextDisabled("which reopening the project offers.");
    ImGui::Spacing();
    if (ImGui::Button("Save and quit") || enter) {
      choice = QuitChoice::kSave;
    }
    ImGui::SameLine();
    if (ImGui::Button("Quit without saving")) choice = QuitChoice::kQuitWithoutSaving;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("or Ctrl+Q again");
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || escape) {
      choice = QuitChoice::kCancel;
    }
    if (choice != QuitChoice::kNone) {
      ImGui::CloseCurrentPopup();
      *open = false;
    }
    ImGui::EndPopup();
  }
  return choice;
}

ReplaceProbeChoice DrawReplaceProbePrompt(bool* open, const std::string& project_name,
                                          const std::string& current, const std::string& next,
                                          bool enter, bool escape) {
  constexpr const char* kTitle = "Replace the project's probe?";
  if (!*open) return ReplaceProbeChoice::kNone;
  if (!ImGui::IsPopupOpen(kTitle)) ImGui::OpenPopup(kTitle);
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ReplaceProbeChoice choice = ReplaceProbeChoice::kNone;
  if (ImGui::BeginPopupModal(kTitle, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s was modelled on %s.", project_name.c_str(), current.c_str());
    ImGui::Text("Open %s as its probe instead?", next.c_str());
    ImGui::TextDisabled("The lines and primitives stay; the project shows it as unsaved.");
    ImGui::Spacing();
    if (ImGui::Button("Replace") || enter) choice = ReplaceProbeChoice::kReplace;
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || escape) choice = ReplaceProbeChoice::kCancel;
    if (choice != ReplaceProbeChoice::kNone) {
      ImGui::CloseCurrentPopup();
      *open = false;
    }
    ImGui::EndPopup();
  }
  return choice;
}

}  // namespace relume
