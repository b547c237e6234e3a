#include "ui/view/view_panel.h"

#include <imgui.h>

#include "ui/view/view_controls.h"

namespace relume {

namespace {

// Records which continuous control is being held.
void noteActive(const char* key, ViewPanelResult& result) {
  if (ImGui::IsItemActive()) result.merge_key = key;
}

}  // namespace

ViewPanelResult DrawViewPanel(const char* title, bool* open, ViewerSettings& settings,
                              bool sharpen_busy, const AutoExposure* automatic) {
  ViewPanelResult result;
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoFocusOnAppearing)) {
    ImGui::End();
    return result;
  }
  ImGui::PushTextWrapPos(0.0f);   // long texts wrap at the panel's edge
  ImGui::PushItemWidth(-100.0f);  // room for the labels, the rest for the controls
  ToneMap& tone = settings.tone;
  ImGui::SliderFloat("exposure", &tone.exposure_stops, -10.0f, 10.0f, "%+.2f stops");
  noteActive("exposure", result);
  if (automatic) {
    if (ImGui::Button("Auto")) tone.exposure_stops = automatic->exposure_stops;
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip(
          "the exposure that brings the panorama's key (its log-average luminance)\n"
          "to middle grey, as the probe opened");
    }
    ImGui::SameLine();
    ImGui::TextDisabled("auto %+.2f stops, %.1f %% clipped", automatic->exposure_stops,
                        100.0 * automatic->clipped_fraction);
  }
  int curve = tone.srgb ? 0 : 1;
  if (ImGui::Combo("curve", &curve, "sRGB\0gamma\0")) tone.srgb = curve == 0;
  if (!tone.srgb) {
    ImGui::SliderFloat("gamma", &tone.gamma, 1.0f, 3.0f, "%.2f");
    noteActive("gamma", result);
  }
  ViewCamera& camera = settings.camera;
  ImGui::SliderFloat("field of view", &camera.fov_y_deg, kMinFovDeg, kMaxFovDeg, "%.1f deg");
  noteActive("fov", result);
  ImGui::Text("yaw %+.1f deg   pitch %+.1f deg", camera.yaw_deg, camera.pitch_deg);
  ImGui::Checkbox("sharpened display copy", &settings.sharpen);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip(
        "Laplacian-sharpened copy for display only (paper, section 3);\n"
        "light estimation keeps the original map.");
  }
  if (settings.sharpen) {
    ImGui::SliderFloat("amount", &settings.sharpen_amount, 0.0f, 2.0f, "%.2f");
    noteActive("sharpen", result);
    if (sharpen_busy) {
      ImGui::SameLine();
      ImGui::TextDisabled("(computing)");
    }
  }
  if (ImGui::Button("Reset view")) camera = ViewCamera{};
  ImGui::SameLine();
  if (ImGui::Button("Reset tone")) {
    tone = ToneMap{};
    if (automatic) tone.exposure_stops = automatic->exposure_stops;
  }
  camera = normalizedCamera(camera);
  ImGui::PopItemWidth();
  ImGui::PopTextWrapPos();
  ImGui::End();
  return result;
}

}  // namespace relume
