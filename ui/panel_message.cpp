#include "ui/panel_message.h"

#include <imgui.h>

namespace relume {

void DrawPanelMessage(const std::string& message, bool is_error) {
  if (message.empty()) return;
  const ImVec4 colour = is_error ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.7f, 0.8f, 0.7f, 1);
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextColored(colour, "%s", message.c_str());
  ImGui::PopTextWrapPos();
}

void SameLineIfFits(float width) {
  const ImGuiStyle& style = ImGui::GetStyle();
  const float last_right = ImGui::GetItemRectMax().x;
  const float limit = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (last_right + style.ItemSpacing.x + width <= limit) ImGui::SameLine();
}

NoTextWrap::NoTextWrap() { ImGui::PushTextWrapPos(-1.0f); }
NoTextWrap::~NoTextWrap() { ImGui::PopTextWrapPos(); }

void ItemTooltip(const char* text) {
  if (!ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) return;
  ImGui::BeginTooltip();
  ImGui::PushTextWrapPos(ImGui::GetFontSize() * 28.0f);
  ImGui::TextUnformatted(text);
  ImGui::PopTextWrapPos();
  ImGui::EndTooltip();
}

}  // namespace relume
