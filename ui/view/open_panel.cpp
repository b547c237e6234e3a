#include "ui/view/open_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <filesystem>

#include "ui/file_browser_widget.h"
#include "ui/panel_message.h"

namespace relume {

namespace {

const char* const kMappingLabels[] = {
    "auto",        "equirect",  "mirror ball (ortho)", "mirror ball (perspective)",
    "angular map", "cube cross"};
constexpr ProbeMapping kMappings[] = {
    ProbeMapping::kEquirect, ProbeMapping::kMirrorBallOrthographic,
    ProbeMapping::kMirrorBallPerspective, ProbeMapping::kAngularMap, ProbeMapping::kCubeCross};

void drawMappingOptions(ProbeSource& m) {
  int kind = 0;
  for (int i = 0; i < 5; ++i) {
    if (m.mapping && kMappings[i] == *m.mapping) kind = i + 1;
  }
  if (ImGui::Combo("mapping", &kind, kMappingLabels, IM_ARRAYSIZE(kMappingLabels))) {
    m.mapping.reset();
    if (kind > 0) m.mapping = kMappings[kind - 1];
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "auto: 2:1 is an equirect panorama, exactly 4:3 a cube cross, anything else a "
        "mirror ball");
  const bool disc = !m.mapping || isDiscMapping(*m.mapping);
  if (disc) {
    bool given = m.circle.has_value();
    if (ImGui::Checkbox("give the circle", &given)) {
      if (given) {
        m.circle = BallCircle{};
      } else {
        m.circle.reset();
      }
    }
    if (m.circle) {
      ImGui::InputFloat("centre x", &m.circle->centre.x, 1.0f, 10.0f, "%.1f px");
      ImGui::InputFloat("centre y", &m.circle->centre.y, 1.0f, 10.0f, "%.1f px");
      ImGui::InputFloat("radius", &m.circle->radius, 1.0f, 10.0f, "%.1f px");
    } else if (m.mapping != ProbeMapping::kAngularMap) {
      ImGui::Checkbox("detect the ball", &m.detect_circle);
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "find the ball's circle in the photograph; off: the largest centred disc");
    }
  }
  if (m.mapping == ProbeMapping::kMirrorBallPerspective) {
    ImGui::SliderFloat("camera fov", &m.camera_fov_y_deg, 1.0f, 90.0f, "%.1f deg");
  }
  if (disc) {
    ImGui::SliderFloat("blind spot", &m.blind_spot_deg, 0.0f, 60.0f, "%.1f deg");
  }
  ImGui::SliderFloat("probe yaw", &m.yaw_deg, -180.0f, 180.0f, "%.1f deg");
  ImGui::SliderFloat("probe pitch", &m.pitch_deg, -90.0f, 90.0f, "%.1f deg");
  ImGui::SliderFloat("probe roll", &m.roll_deg, -180.0f, 180.0f, "%.1f deg");
  ImGui::InputInt("lat-long width", &m.latlong_width, 256, 1024);
  m.latlong_width = std::clamp(m.latlong_width, 0, 16384);
  ImGui::TextDisabled("(width 0: automatic)");
}

}  // namespace

OpenPanelResult DrawOpenPanel(const char* title, bool* open, OpenPanelState& state,
                              const LoadProgress& progress) {
  OpenPanelResult result;
  if (state.focus_path) ImGui::SetNextWindowFocus();
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoFocusOnAppearing)) {
    ImGui::End();
    return result;
  }
  ImGui::PushTextWrapPos(0.0f);   // long texts wrap at the panel's edge
  ImGui::PushItemWidth(-110.0f);  // room for the labels
  if (state.focus_path) {
    ImGui::SetKeyboardFocusHere();
    state.focus_path = false;
  }
  if (ImGui::InputText("file", &state.path, ImGuiInputTextFlags_EnterReturnsTrue)) {
    result.open = true;
  }
  ImGui::TextDisabled("(or drop a file onto the window)");
  if (DrawFileBrowser("##files", state.browser, state.path, 110.0f)) result.open = true;
  if (ImGui::CollapsingHeader("mapping options", ImGuiTreeNodeFlags_DefaultOpen)) {
    drawMappingOptions(state.mapping);
  }
  ImGui::BeginDisabled(progress.running || state.path.empty());
  if (ImGui::Button("Open")) result.open = true;
  ImGui::EndDisabled();
  if (progress.running) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) result.cancel = true;
    ImGui::ProgressBar(progress.fraction, ImVec2(-1, 0), progress.phase.c_str());
  }
  DrawPanelMessage(state.message, state.message_is_error);
  ImGui::PopItemWidth();
  ImGui::PopTextWrapPos();
  ImGui::End();
  return result;
}

}  // namespace relume
