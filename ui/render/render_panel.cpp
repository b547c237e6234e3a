#include "ui/render/render_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cstdio>

#include "ui/estimate/room_mesh_dialog.h"
#include "ui/file_browser_widget.h"
#include "ui/panel_message.h"

namespace relume {

namespace {

void noteActive(const std::string& key, RenderPanelResult& result) {
  if (ImGui::IsItemActive()) result.merge_key = key;
}

// Where the last item is (its centre), for tests that click it.
void noteAnchor(const std::string& name, RenderPanelResult& result) {
  const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
  char anchor[128];
  std::snprintf(anchor, sizeof anchor, "%s at %d,%d", name.c_str(),
                static_cast<int>(0.5f * (lo.x + hi.x)), static_cast<int>(0.5f * (lo.y + hi.y)));
  if (!result.anchor.empty()) result.anchor += "; ";
  result.anchor += anchor;
}

bool armedIs(const RenderPanelInput& in, ObjectSource::Kind kind, const std::string& path = {}) {
  return in.armed && in.armed->kind == kind &&
         (kind != ObjectSource::Kind::kFile || in.armed->path.string() == path);
}

// A built-in shape's button: arms it with the panel's size and albedo.
void builtInButton(const char* label, ObjectSource::Kind kind, const RenderPanelState& state,
                   const RenderPanelInput& in, RenderPanelResult& result) {
  if (ImGui::Selectable(label, armedIs(in, kind), 0, ImVec2(ImGui::GetFontSize() * 5, 0))) {
    ObjectSource s;
    s.kind = kind;  // only its own size: the rest stays default, as the project writes it
    if (kind == ObjectSource::Kind::kSphere) s.radius_m = state.sphere_radius_m;
    if (kind == ObjectSource::Kind::kBox) s.size_m = state.box_size_m;
    s.albedo = state.albedo;
    result.arm = s;
  }
  noteAnchor(std::string(label) + " button", result);
}

void library(RenderPanelState& state, const RenderPanelInput& in, RenderPanelResult& result) {
  ImGui::TextUnformatted("Add an object, then click where it goes:");
  // The built-in shapes, of the size and albedo below.
  builtInButton("Sphere", ObjectSource::Kind::kSphere, state, in, result);
  ImGui::SameLine();
  builtInButton("Box", ObjectSource::Kind::kBox, state, in, result);
  ImGui::PushItemWidth(-ImGui::GetFontSize() * 7);
  ImGui::InputDouble("radius (m)", &state.sphere_radius_m, 0.05, 0.1, "%.3f");
  state.sphere_radius_m = std::clamp(state.sphere_radius_m, 0.01, 10.0);
  ImGui::InputScalarN("box size (m)", ImGuiDataType_Double, &state.box_size_m.x, 3, nullptr,
                      nullptr, "%.2f");
  state.box_size_m = glm::clamp(state.box_size_m, glm::dvec3(0.01), glm::dvec3(20.0));
  ImGui::ColorEdit3("albedo", &state.albedo.x, ImGuiColorEditFlags_Float);
  state.albedo = glm::clamp(state.albedo, glm::vec3(0.0f), glm::vec3(1.0f));
  ImGui::PopItemWidth();

  if (!state.furniture.empty()) {
    ImGui::TextDisabled("Furniture (samples/furniture):");
    for (const LibraryItem& item : state.furniture) {
      const bool armed = armedIs(in, ObjectSource::Kind::kFile, item.source.path.string());
      if (ImGui::Selectable(item.label.c_str(), armed)) result.arm = item.source;
      noteAnchor(item.label + " button", result);
    }
  }
  if (ImGui::Button(state.show_file ? "Close file" : "Open file...")) {
    state.show_file = !state.show_file;
    state.browser.stale = true;
  }
  noteAnchor("Open object file button", result);
  if (state.show_file) {
    ImGui::PushItemWidth(-ImGui::GetFontSize() * 7);
    bool confirm =
        ImGui::InputText("object file", &state.path, ImGuiInputTextFlags_EnterReturnsTrue);
    if (DrawFileBrowser("##objects", state.browser, state.path, 120.0f)) confirm = true;
    ImGui::InputDouble("metres per unit", &state.metres_per_unit, 0.01, 0.1, "%.4g");
    state.metres_per_unit = std::clamp(state.metres_per_unit, 1e-6, 1e6);
    ImGui::Combo("up axis", &state.up_axis, "Z up\0Y up\0");
    ImGui::PopItemWidth();
    ImGui::BeginDisabled(state.path.empty());
    if (ImGui::Button("Add this file")) confirm = true;
    ImGui::EndDisabled();
    if (confirm && !state.path.empty()) {
      std::error_code ec;
      ObjectSource s;
      s.kind = ObjectSource::Kind::kFile;
      const std::filesystem::path absolute = std::filesystem::absolute(state.path, ec);
      s.path = ec ? std::filesystem::path(state.path) : absolute;
      s.import.metres_per_unit = state.metres_per_unit;
      s.import.up = state.up_axis == 1 ? UpAxis::kY : UpAxis::kZ;
      result.arm = s;
    }
  }
  if (in.loading) {
    ImGui::ProgressBar(in.progress, ImVec2(-1, 0), ("reading " + in.loading_name).c_str());
  }
  if (in.armed) {
    ImGui::TextColored(ImVec4(0.5f, 0.9f, 1.0f, 1.0f), "Click the floor or a box top to drop %s",
                       sourceLabel(*in.armed).c_str());
    if (ImGui::SmallButton("Cancel drop")) result.disarm = true;
  }
}

void objects(Augmentation& edited, RenderPanelState& state, const RenderPanelInput& in,
             RenderPanelResult& result) {
  ImGui::Separator();
  ImGui::Text("Objects (%zu)", edited.objects.size());
  for (size_t i = 0; i < edited.objects.size(); ++i) {
    const PlacedObject& o = edited.objects[i];
    if (ImGui::Selectable(o.name.c_str(), o.name == state.selected)) {
      state.selected = o.name == state.selected ? std::string() : o.name;
    }
    if (i == 0) noteAnchor("first object row", result);
  }
  const int index = findObject(edited, state.selected);
  if (index < 0) {
    if (!edited.objects.empty()) {
      ImGui::TextDisabled("Select one here or click it in the view.");
    }
    return;
  }
  PlacedObject& o = edited.objects[static_cast<size_t>(index)];
  const std::string key = "render field " + o.name;
  ImGui::PushItemWidth(-ImGui::GetFontSize() * 6);
  ImGui::InputScalarN("position", ImGuiDataType_Double, &o.position_m.x, 3, nullptr, nullptr,
                      "%.3f");
  noteActive(key + " position", result);
  ImGui::DragScalar("yaw (deg)", ImGuiDataType_Double, &o.yaw_deg, 1.0f, nullptr, nullptr, "%.1f");
  noteActive(key + " yaw", result);
  const double lo = 0.01, hi = 100.0;
  ImGui::DragScalar("scale", ImGuiDataType_Double, &o.scale, 0.01f, &lo, &hi, "%.3f");
  o.scale = std::clamp(o.scale, lo, hi);
  noteActive(key + " scale", result);
  if (o.source.kind != ObjectSource::Kind::kFile) {
    ImGui::ColorEdit3("object albedo", &o.source.albedo.x, ImGuiColorEditFlags_Float);
    noteActive(key + " albedo", result);
    o.source.albedo = glm::clamp(o.source.albedo, glm::vec3(0.0f), glm::vec3(1.0f));
  } else {
    ImGui::TextDisabled("%s, %d triangles", o.source.path.filename().string().c_str(),
                        in.selected_triangles);
  }
  ImGui::PopItemWidth();
  ImGui::TextDisabled("Drag it to move; Q/E turn, [ ] scale; the ring turns, the square scales.");
  if (ImGui::Button("Delete")) {
    result.deleted = o.name;
    edited.objects.erase(edited.objects.begin() + index);
    state.selected.clear();
  }
  noteAnchor("Delete object button", result);
}

void settings(Augmentation& edited, RenderPanelState& state, const RenderPanelInput& in,
              RenderPanelResult& result) {
  RenderSettings& s = edited.settings;
  int lights = s.lights < 0 ? in.light_count : std::min(s.lights, in.light_count);
  ImGui::PushItemWidth(-ImGui::GetFontSize() * 8);
  if (ImGui::SliderInt("important lights", &lights, 0, std::max(in.light_count, 0))) {
    s.lights = lights;
  }
  noteActive("render lights", result);
  ItemTooltip(
      "How many of the important lights (largest share first) get shadow maps. The objects "
      "hide the others as they hide the room's indirect light: a broad darkening on their far "
      "side, no shaped shadow.");
  ImGui::PopItemWidth();
  int mode = s.mode == ShadingMode::kFast ? 0 : 1;
  ImGui::RadioButton("fast", &mode, 0);
  noteAnchor("fast button", result);
  ItemTooltip("Objects lit by the irradiance volume's total irradiance.");
  ImGui::SameLine();
  ImGui::RadioButton("accurate", &mode, 1);
  noteAnchor("accurate button", result);
  ItemTooltip(
      "The volume without the important lights, plus each important light per pixel with its "
      "visibility.");
  s.mode = mode == 0 ? ShadingMode::kFast : ShadingMode::kAccurate;
  // 0 automatic, 1 full, 2 a fraction (1/2, or the 1/3 or 1/4 a file or the command line set).
  int detail = s.shadow_scale == 0 ? 0 : s.shadow_scale == 1 ? 1 : 2;
  ImGui::TextUnformatted("shadows at");
  ImGui::SameLine();
  ImGui::RadioButton("auto", &detail, 0);
  noteAnchor("automatic shadows button", result);
  ItemTooltip(
      "A shadow pixel of about a third of a degree, whatever the window's size: every other "
      "pixel each way in a small view, every third or fourth in a large one.");
  ImGui::SameLine();
  ImGui::RadioButton("full", &detail, 1);
  noteAnchor("full shadows button", result);
  ItemTooltip("The light the objects take from the room, computed at every pixel of the view.");
  ImGui::SameLine();
  // (### keeps the button's id when its label says 1/3 or 1/4.)
  const std::string fraction = s.shadow_scale > 2 ? shadowScaleName(s.shadow_scale) : "half";
  ImGui::RadioButton((fraction + "###half shadows").c_str(), &detail, 2);
  noteAnchor("half shadows button", result);
  ItemTooltip(
      "At every other pixel each way, about twice as fast, and filled in along the room's "
      "surfaces (their edges stay exact).");
  s.shadow_scale = detail == 0 ? 0 : detail == 1 ? 1 : std::max(s.shadow_scale, 2);
  ImGui::Checkbox("before (the photograph alone, B)", &state.before);
  noteAnchor("before checkbox", result);
  if (in.timings && in.timings->total_ms > 0.0) {
    const AugmentTimings& t = *in.timings;
    ImGui::TextDisabled("GPU: %.1f ms (%d lights): shadow maps %.1f, objects %.1f,", t.total_ms,
                        t.lights, t.shadow_maps_ms, t.objects_ms);
    ImGui::TextDisabled("     shadows %.1f (at %s), composite %.1f ms", t.shadows_ms,
                        shadowScaleName(t.shadow_scale).c_str(), t.composite_ms);
  }
  ImGui::Separator();
}

}  // namespace

RenderPanelState::RenderPanelState() { browser.accept = isSupportedMesh; }

RenderPanelResult DrawRenderPanel(const char* title, bool* open, Augmentation& edited,
                                  RenderPanelState& state, const RenderPanelInput& in) {
  RenderPanelResult result;
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return result;
  }
  ImGui::PushTextWrapPos(0.0f);
  if (!in.has_estimate) {
    DrawPanelMessage(
        "Estimate the room first (the Estimate button): objects are lit by the room's light.",
        false);
  } else if (!in.scene_error.empty()) {
    DrawPanelMessage(in.scene_error, true);
  } else if (!in.scene_ready) {
    ImGui::TextDisabled("Preparing the render scene...");
  } else {
    // The shading first: it stays in view however long the object list grows.
    settings(edited, state, in, result);
    library(state, in, result);
    objects(edited, state, in, result);
  }
  DrawPanelMessage(state.message, state.message_is_error);
  ImGui::PopTextWrapPos();
  ImGui::End();
  return result;
}

}  // namespace relume
