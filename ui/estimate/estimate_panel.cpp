#include "ui/estimate/estimate_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "reconstruct/base/tonemap.h"
#include "ui/panel_message.h"

namespace relume {

namespace {

void noteActive(const char* key, EstimatePanelResult& result) {
  if (ImGui::IsItemActive()) result.merge_key = key;
}

// Where the last item is (its centre, or the left end of a slider), for tests that click it.
void noteAnchor(const char* name, EstimatePanelResult& result, bool left = false) {
  const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
  const float x = left ? lo.x + 3.0f : 0.5f * (lo.x + hi.x);
  char anchor[96];
  std::snprintf(anchor, sizeof anchor, "%s at %d,%d", name, static_cast<int>(x),
                static_cast<int>(0.5f * (lo.y + hi.y)));
  if (!result.anchor.empty()) result.anchor += "; ";
  result.anchor += anchor;
}

// Widgets on doubles directly: a float round trip would change the document every frame.
bool sliderDouble(const char* label, double& v, double lo, double hi, const char* format,
                  bool logarithmic = false) {
  return ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &lo, &hi, format,
                             logarithmic ? ImGuiSliderFlags_Logarithmic : 0);
}
bool dragDouble(const char* label, double& v, float speed, double lo, double hi,
                const char* format) {
  return ImGui::DragScalar(label, ImGuiDataType_Double, &v, speed, &lo, &hi, format,
                           ImGuiSliderFlags_AlwaysClamp);
}

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

ImVec4 albedoColour(const glm::dvec3& rho) {
  const ToneMap srgb;
  auto c = [&](double v) {
    return toneMapChannel(static_cast<float>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0)),
                          srgb);
  };
  return ImVec4(c(rho.r), c(rho.g), c(rho.b), 1.0f);
}

const ImVec4 kWarn(1.0f, 0.75f, 0.3f, 1.0f);

void DrawSettings(RadiometrySettings& s, EstimatePanelResult& result) {
  ImGui::PushItemWidth(170.0f);
  if (sliderDouble("patch area", s.patch_area_m2, 0.005, 1.0, "%.3f m^2", true)) {
    s.min_patch_area_m2 = std::min(s.min_patch_area_m2, s.patch_area_m2);
  }
  noteActive("radiometry-patch-area", result);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("faces are split into patches under this area (paper 3.3)");
  }
  const double min_hi = std::max(s.patch_area_m2, 1e-4);
  sliderDouble("smallest patch", s.min_patch_area_m2, 1e-4, min_hi, "%.4f m^2", true);
  noteActive("radiometry-min-patch-area", result);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("refinement where the photograph varies (shadow edges, lamps) stops here");
  }
  ImGui::SliderInt("rays per patch", &s.rays_per_patch, 16, 4096, "%d",
                   ImGuiSliderFlags_Logarithmic);
  noteActive("radiometry-rays", result);
  ImGui::SliderInt("iterations", &s.max_iterations, 1, 50);
  noteActive("radiometry-iterations", result);
  noteAnchor("iterations slider", result, /*left=*/true);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip(
        "hole filling stops after this many iterations or when converged (1: no "
        "filling, the paper's first column)");
  }
  bool automatic = s.light_count == 0;
  if (ImGui::RadioButton("lights: automatic", automatic) && !automatic) s.light_count = 0;
  ImGui::SameLine();
  if (ImGui::RadioButton("fixed number", !automatic) && automatic) s.light_count = 4;
  if (s.light_count == 0) {
    sliderDouble("flux fraction", s.light_flux_fraction, 0.5, 1.0, "%.2f");
    noteActive("radiometry-flux-fraction", result);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("the fewest lights that carry this fraction of the direct irradiance");
    }
  } else {
    ImGui::SliderInt("important lights", &s.light_count, 1, 32);
    noteActive("radiometry-light-count", result);
  }
  ImGui::SliderInt("volume resolution", &s.volume_resolution, 2, 32, "%d^3");
  noteActive("radiometry-volume-resolution", result);
  ImGui::SliderInt("volume rays", &s.volume_rays, 16, 4096, "%d", ImGuiSliderFlags_Logarithmic);
  noteActive("radiometry-volume-rays", result);
  ImGui::PopItemWidth();
  // Keep the settings valid whatever was typed (Ctrl+click on a slider).
  s.patch_area_m2 = std::clamp(s.patch_area_m2, 1e-4, 100.0);
  s.min_patch_area_m2 = std::clamp(s.min_patch_area_m2, 1e-5, s.patch_area_m2);
  s.rays_per_patch = std::max(s.rays_per_patch, 1);
  s.max_iterations = std::max(s.max_iterations, 1);
  s.light_count = std::max(s.light_count, 0);
  s.light_flux_fraction = std::clamp(s.light_flux_fraction, 0.01, 1.0);
  s.volume_resolution = std::max(s.volume_resolution, 2);
  s.volume_rays = std::max(s.volume_rays, 16);
}

void DrawRoomSource(ModelState& model, const EstimatePanelInput& in, EstimatePanelResult& result,
                    bool fold) {
  if (!model.room_mesh) {
    ImGui::Text("room: the modelled primitives (%zu)", model.primitives.size());
    ImGui::SameLine();
    if (ImGui::SmallButton("Import room mesh...")) result.import_mesh = true;
    noteAnchor("Import mesh button", result);
    return;
  }
  ProjectRoomMesh& m = *model.room_mesh;
  ImGui::Text("room: imported %s", m.path.filename().string().c_str());
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", m.path.string().c_str());
  ImGui::SameLine();
  if (ImGui::SmallButton("Import...")) result.import_mesh = true;
  ImGui::SameLine();
  if (ImGui::SmallButton("Use the modelled room")) {
    model.room_mesh.reset();
    result.message = "the estimate uses the modelled room";
    return;
  }
  if (!in.mesh_error.empty()) DrawPanelMessage(in.mesh_error, true);
  if (fold) ImGui::SetNextItemOpen(false);
  if (!ImGui::TreeNodeEx("the probe's place in the mesh", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushItemWidth(170.0f);
  if (ImGui::InputDouble("metres per unit", &m.metres_per_unit, 0.01, 0.1, "%.4g")) {
    m.metres_per_unit = std::clamp(m.metres_per_unit, 1e-6, 1e6);
  }
  noteActive("room-mesh-scale", result);
  ImGui::Checkbox("flip faces", &m.flip_faces);
  ImGui::PushItemWidth(240.0f);
  double centre[3] = {m.probe_centre_m.x, m.probe_centre_m.y, m.probe_centre_m.z};
  if (ImGui::DragScalarN("probe centre (m)", ImGuiDataType_Double, centre, 3, 0.005f, nullptr,
                         nullptr, "%.3f")) {
    m.probe_centre_m = glm::dvec3(centre[0], centre[1], centre[2]);
  }
  noteActive("room-mesh-centre", result);
  ImGui::PopItemWidth();
  dragDouble("probe yaw", m.probe_yaw_deg, 0.2f, -180.0, 180.0, "%.1f deg");
  noteActive("room-mesh-yaw", result);
  dragDouble("probe pitch", m.probe_pitch_deg, 0.1f, -90.0, 90.0, "%.1f deg");
  noteActive("room-mesh-pitch", result);
  dragDouble("probe roll", m.probe_roll_deg, 0.1f, -180.0, 180.0, "%.1f deg");
  noteActive("room-mesh-roll", result);
  ImGui::PopItemWidth();
  ImGui::TextDisabled("the mesh's edges are drawn over the photograph while you align it");
  ImGui::TreePop();
}

void DrawRun(const EstimatePanelInput& in, EstimatePanelResult& result) {
  ImGui::BeginDisabled(in.running || !in.blocker.empty());
  if (ImGui::Button(in.result && in.stale ? "Re-estimate" : "Estimate")) result.estimate = true;
  ImGui::EndDisabled();
  noteAnchor("Estimate button", result);
  if (in.running) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) result.cancel = true;
    noteAnchor("Cancel button", result);
    char label[96];
    std::snprintf(label, sizeof label, "%s %.0f%%",
                  in.stage.empty() ? "starting" : in.stage.c_str(), 100.0f * in.progress);
    ImGui::ProgressBar(in.progress, ImVec2(-1, 0), label);
  } else if (in.result) {
    ImGui::SameLine();
    if (in.stale) {
      ImGui::TextColored(kWarn, "stale: re-estimate");
      if (ImGui::IsItemHovered()) {
        ImGui::SetTooltip("the model, its settings or the probe changed since this estimate");
      }
    } else {
      ImGui::TextDisabled("current (%.2f s%s)", in.result->seconds,
                          in.result->from_cache ? ", from the cache" : "");
    }
  }
  if (!in.blocker.empty() && !in.running) DrawPanelMessage(in.blocker, false);
}

void DrawMaterials(const EstimateResult& r) {
  const ReflectanceResult& refl = r.radiometry.reflectance;
  const std::vector<MaterialGroup>& groups = r.materials();
  constexpr ImGuiTableFlags kFlags =
      ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingFixedFit;
  const NoTextWrap no_wrap;  // numbers are clipped at their cells, not broken
  if (!ImGui::BeginTable("##materials", 6, kFlags)) return;
  ImGui::TableSetupColumn("");
  ImGui::TableSetupColumn("material");
  ImGui::TableSetupColumn("reflectance r g b");
  ImGui::TableSetupColumn("+- s.e.");
  ImGui::TableSetupColumn("voters / area");
  ImGui::TableSetupColumn("", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  for (size_t i = 0; i < refl.materials.size(); ++i) {
    const MaterialReflectance& m = refl.materials[i];
    ImGui::PushID(static_cast<int>(i));
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::ColorButton("##rho", albedoColour(m.reflectance),
                       ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoAlpha, ImVec2(14, 14));
    ImGui::TableSetColumnIndex(1);
    ImGui::TextUnformatted(i < groups.size() ? groups[i].name.c_str() : "?");
    ImGui::TableSetColumnIndex(2);
    if (m.estimated) {
      ImGui::Text("%.3f %.3f %.3f", m.reflectance.r, m.reflectance.g, m.reflectance.b);
    } else {
      ImGui::TextDisabled("%.3f %.3f %.3f", m.reflectance.r, m.reflectance.g, m.reflectance.b);
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("not estimated: no patch voted");
    }
    ImGui::TableSetColumnIndex(3);
    ImGui::Text("%.3f", std::max({m.standard_error.r, m.standard_error.g, m.standard_error.b}));
    ImGui::TableSetColumnIndex(4);
    ImGui::Text("%d / %.2f m^2", m.voters, m.voting_area_m2);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip(
          "%d voting patches over %.2f m^2; %.2f of %.2f m^2 visible; %d emitter "
          "patches",
          m.voters, m.voting_area_m2, m.visible_area_m2, m.total_area_m2, m.emitter_patches);
    }
    ImGui::TableSetColumnIndex(5);
    if (!m.note.empty()) {
      ImGui::TextColored(kWarn, "(!)");
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", m.note.c_str());
    }
    ImGui::PopID();
  }
  ImGui::EndTable();
}

// The paper's Table 1: a column per hole-filling iteration.
void DrawIterations(const EstimateResult& r) {
  const ReflectanceResult& refl = r.radiometry.reflectance;
  const std::vector<MaterialGroup>& groups = r.materials();
  const int iterations = static_cast<int>(refl.iterations.size());
  if (iterations == 0) {
    ImGui::TextDisabled("no iterations");
    return;
  }
  ImGui::Text("%d iterations, %s, final change %.2g", iterations,
              refl.converged ? "converged" : "not converged", refl.final_change);
  const int columns = std::min(iterations, 60) + 1;
  constexpr ImGuiTableFlags kFlags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV |
                                     ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollX;
  const float height =
      (static_cast<float>(refl.materials.size()) + 2.6f) * ImGui::GetTextLineHeightWithSpacing();
  const NoTextWrap no_wrap;  // numbers are clipped at their cells, not broken
  if (!ImGui::BeginTable("##iterations", columns, kFlags, ImVec2(0.0f, height))) return;
  ImGui::TableSetupScrollFreeze(1, 1);
  ImGui::TableSetupColumn("material");
  for (int k = 0; k + 1 < columns; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%d", k + 1);
    ImGui::TableSetupColumn(name);
  }
  ImGui::TableHeadersRow();
  for (size_t i = 0; i < refl.materials.size(); ++i) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(i < groups.size() ? groups[i].name.c_str() : "?");
    for (int k = 0; k + 1 < columns; ++k) {
      ImGui::TableSetColumnIndex(k + 1);
      const std::vector<glm::dvec3>& row = refl.iterations[k].reflectance;
      if (i < row.size()) {
        ImGui::Text("%.2f %.2f %.2f", row[i].r, row[i].g, row[i].b);
      } else {
        ImGui::TextDisabled("-");
      }
    }
  }
  ImGui::TableNextRow();
  ImGui::TableSetColumnIndex(0);
  ImGui::TextDisabled("max change");
  for (int k = 0; k + 1 < columns; ++k) {
    ImGui::TableSetColumnIndex(k + 1);
    ImGui::TextDisabled("%.2g", refl.iterations[k].max_change);
  }
  ImGui::EndTable();
}

void DrawLights(const EstimateResult& r, EstimatePanelState& state, EstimatePanelResult& result) {
  const ImportantLights& lights = r.radiometry.lights;
  ImGui::Text(
      "%zu important lights carry %.0f%% of the direct irradiance (%d candidates, %zu "
      "emitter patches)",
      lights.lights.size(), 100.0 * lights.carried_share, lights.candidates,
      r.radiometry.reflectance.emitters.size());
  if (lights.lights.empty()) return;
  constexpr ImGuiTableFlags kFlags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV |
                                     ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollY;
  const float height = std::min(8.0f, static_cast<float>(lights.lights.size()) + 1.5f) *
                       ImGui::GetTextLineHeightWithSpacing();
  const NoTextWrap no_wrap;  // numbers are clipped at their cells, not broken
  if (!ImGui::BeginTable("##lights", 6, kFlags, ImVec2(0.0f, height))) return;
  ImGui::TableSetupColumn("#");
  ImGui::TableSetupColumn("share");
  ImGui::TableSetupColumn("flux");
  ImGui::TableSetupColumn("area");
  ImGui::TableSetupColumn("patches");
  ImGui::TableSetupColumn("where", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  const std::vector<MaterialGroup>& groups = r.materials();
  for (size_t k = 0; k < lights.lights.size(); ++k) {
    const ImportantLight& light = lights.lights[k];
    ImGui::PushID(static_cast<int>(k));
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    const std::string label = std::to_string(k + 1);
    if (ImGui::Selectable(label.c_str(), state.selected_light == static_cast<int>(k),
                          ImGuiSelectableFlags_SpanAllColumns)) {
      state.selected_light = state.selected_light == static_cast<int>(k) ? -1 : static_cast<int>(k);
    }
    if (ImGui::IsItemHovered()) result.hovered_light = static_cast<int>(k);
    if (k == 0) noteAnchor("first light row", result);
    ImGui::TableSetColumnIndex(1);
    ImGui::Text("%.1f%% (%.0f%%)", 100.0 * light.share, 100.0 * light.cumulative_share);
    ImGui::TableSetColumnIndex(2);
    ImGui::Text("%.3g", luminance(light.flux));
    ImGui::TableSetColumnIndex(3);
    ImGui::Text("%.3f m^2", light.area_m2);
    ImGui::TableSetColumnIndex(4);
    ImGui::Text("%zu", light.patches.size());
    ImGui::TableSetColumnIndex(5);
    const bool valid = light.material >= 0 && light.material < static_cast<int>(groups.size());
    const std::string place = lightPlace(light, r.room.pose);
    ImGui::TextUnformatted(place.c_str());
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("%s: %s%s\ncentre (%.2f, %.2f, %.2f) m", place.c_str(),
                        valid ? groups[light.material].name.c_str() : "?",
                        light.emitter ? ", an emitter" : ", a bright reflector", light.centroid.x,
                        light.centroid.y, light.centroid.z);
    }
    ImGui::PopID();
  }
  ImGui::EndTable();
}

void DrawOverlayOptions(EstimatePanelState& state, const EstimatePanelInput& in) {
  EstimateOverlayOptions& o = state.overlay;
  int mode = static_cast<int>(o.mode);
  const char* items[kEstimateOverlayModeCount];
  for (int i = 0; i < kEstimateOverlayModeCount; ++i) {
    items[i] = estimateOverlayModeName(static_cast<EstimateOverlayMode>(i));
  }
  ImGui::SetNextItemWidth(150.0f);
  if (ImGui::Combo("overlay", &mode, items, kEstimateOverlayModeCount)) {
    o.mode = static_cast<EstimateOverlayMode>(mode);
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100.0f);
  ImGui::SliderFloat("opacity", &o.opacity, 0.0f, 1.0f, "%.2f");
  if (o.mode == EstimateOverlayMode::kReflectance) {
    ImGui::Checkbox("material averages", &o.per_material);
    ImGui::SameLine();
  }
  ImGui::Checkbox("show important lights", &o.show_lights);
  if (o.mode == EstimateOverlayMode::kVisibility) {
    ImGui::TextDisabled("colour: fraction the probe saw, 0 (purple) to 1 (yellow)");
  } else if (o.mode == EstimateOverlayMode::kHidden) {
    ImGui::TextDisabled("magenta: hidden from the probe (filled); yellow: emitters");
  } else if (o.mode == EstimateOverlayMode::kRadiance) {
    ImGui::TextDisabled("radiance estimate B/pi, with the view's exposure");
  }
  if (in.result) {
    ImGui::TextDisabled("overlay: %d polygons, %.2f ms", in.overlay_polygons, in.overlay_ms);
  }
}

}  // namespace

EstimatePanelResult DrawEstimatePanel(const char* title, bool* open, ModelState& model,
                                      EstimatePanelState& state, const EstimatePanelInput& in) {
  EstimatePanelResult result;
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoFocusOnAppearing)) {
    ImGui::End();
    return result;
  }
  ImGui::PushTextWrapPos(0.0f);  // long texts wrap at the panel's edge
  const bool fold = state.fold_settings;
  state.fold_settings = false;
  DrawRoomSource(model, in, result, fold);
  if (fold) ImGui::SetNextItemOpen(false);
  const bool settings_open = ImGui::CollapsingHeader("Settings", ImGuiTreeNodeFlags_DefaultOpen);
  noteAnchor("Settings header", result);
  if (settings_open) {
    DrawSettings(model.radiometry, result);
  }
  ImGui::Separator();
  DrawRun(in, result);
  DrawPanelMessage(state.message, state.message_is_error);
  if (in.result) {
    const EstimateResult& r = *in.result;
    const Radiometry& rad = r.radiometry;
    ImGui::Text("%d patches (%d refined), %.1f m^2", rad.observed.patches.size(),
                rad.observed.patches.refined, rad.observed.patches.total_area_m2);
    ImGui::TextDisabled(
        "patches %.0f ms, form factors %.0f ms, reflectance %.0f ms, lights "
        "%.0f ms, volume %.0f ms; total %.2f s",
        rad.timings.patches_ms, rad.timings.form_factors_ms, rad.timings.reflectance_ms,
        rad.timings.lights_ms, rad.timings.volume_ms, rad.timings.total_ms / 1000.0);
    if (ImGui::CollapsingHeader("Overlay", ImGuiTreeNodeFlags_DefaultOpen)) {
      DrawOverlayOptions(state, in);
    }
    if (ImGui::CollapsingHeader("Material groups", ImGuiTreeNodeFlags_DefaultOpen)) {
      DrawMaterials(r);
    }
    if (ImGui::CollapsingHeader("Iterations (the paper's Table 1)",
                                ImGuiTreeNodeFlags_DefaultOpen)) {
      DrawIterations(r);
    }
    if (ImGui::CollapsingHeader("Important lights", ImGuiTreeNodeFlags_DefaultOpen)) {
      DrawLights(r, state, result);
    }
    if (!r.notes.empty() &&
        ImGui::CollapsingHeader(("Notes (" + std::to_string(r.notes.size()) + ")").c_str())) {
      ImGui::PushTextWrapPos(0.0f);
      for (const std::string& note : r.notes) ImGui::BulletText("%s", note.c_str());
      ImGui::PopTextWrapPos();
    }
  }
  ImGui::PopTextWrapPos();
  ImGui::End();
  return result;
}

}  // namespace relume
