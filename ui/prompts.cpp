#include "ui/prompts.h"

#include <imgui.h>

namespace relume {

namespace {

// Opens the modal `title` in the middle of the window while `open`; true when its body is to be
// drawn this frame (EndPopup follows then).
bool beginCentredModal(const char* title, bool open) {
  if (!open) return false;
  if (!ImGui::IsPopupOpen(title)) ImGui::OpenPopup(title);
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  return ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize);
}

// Closes the modal once a choice is made.
void endModal(bool chosen, bool* open) {
  if (chosen) {
    ImGui::CloseCurrentPopup();
    *open = false;
  }
  ImGui::EndPopup();
}

}  // namespace

QuitChoice DrawQuitPrompt(bool* open, const std::string& project_name, bool enter, bool escape) {
  QuitChoice choice = QuitChoice::kNone;
  if (beginCentredModal("Unsaved changes", *open)) {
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
    endModal(choice != QuitChoice::kNone, open);
  }
  return choice;
}

ReplaceProbeChoice DrawReplaceProbePrompt(bool* open, const std::string& project_name,
                                          const std::string& current, const std::string& next,
                                          bool enter, bool escape) {
  ReplaceProbeChoice choice = ReplaceProbeChoice::kNone;
  if (beginCentredModal("Replace the project's probe?", *open)) {
    ImGui::Text("%s was modelled on %s.", project_name.c_str(), current.c_str());
    ImGui::Text("Open %s as its probe instead?", next.c_str());
    ImGui::TextDisabled("The lines and primitives stay; the project shows it as unsaved.");
    ImGui::Spacing();
    if (ImGui::Button("Replace") || enter) choice = ReplaceProbeChoice::kReplace;
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || escape) choice = ReplaceProbeChoice::kCancel;
    endModal(choice != ReplaceProbeChoice::kNone, open);
  }
  return choice;
}

}  // namespace relume
