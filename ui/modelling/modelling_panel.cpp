#include "ui/modelling/modelling_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cstdio>

#include "ui/modelling/modelling_geometry.h"
#include "ui/panel_message.h"

namespace relume {

namespace {

void noteActive(const std::string& key, ModellingPanelResult& result) {
  if (ImGui::IsItemActive()) result.merge_key = key;
}

std::string dimension(const Dimension& d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f +- %.3f m", d.metres, d.sigma_m);
  return buf;
}

const char* kAxisItems = "X\0Y\0Z\0";

void DrawTools(ToolOptions& options, std::string& anchor) {
  for (int t = 0; t < kToolCount; ++t) {
    const Tool tool = static_cast<Tool>(t);
    char label[32];
    std::snprintf(label, sizeof label, "%s (%s)", toolName(tool), toolKey(tool));
    // A radio button: the circle, the spacing and the label.
    const float width = ImGui::GetFrameHeight() + ImGui::GetStyle().ItemInnerSpacing.x +
                        ImGui::CalcTextSize(label).x;
    if (t > 0) SameLineIfFits(width);
    if (ImGui::RadioButton(label, options.tool == tool)) options.tool = tool;
    ItemTooltip(toolHelp(tool));
    if (tool == Tool::kLine) {
      const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
      anchor = "Line tool at " + std::to_string(static_cast<int>(0.5f * (lo.x + hi.x))) + "," +
               std::to_string(static_cast<int>(0.5f * (lo.y + hi.y)));
    }
  }
  int axis = static_cast<int>(options.line_axis);
  ImGui::SetNextItemWidth(60.0f);
  if (ImGui::Combo("line axis (X/Y/Z)", &axis, kAxisItems)) options.line_axis = Axis(axis);
  SameLineIfFits(ImGui::GetFrameHeight() + ImGui::CalcTextSize("vanishing (V)").x + 8.0f);
  ImGui::Checkbox("vanishing (V)", &options.show_vanishing);
  ItemTooltip("Extend each calibration line towards its vanishing point (V).");
  SameLineIfFits(ImGui::GetFrameHeight() + ImGui::CalcTextSize("wireframe").x + 8.0f);
  ImGui::Checkbox("wireframe", &options.show_wireframe);
  ItemTooltip("Draw the solved room (and an imported mesh) over the photograph.");
  if (options.tool == Tool::kBox) {
    ImGui::Checkbox("snap to walls", &options.snap_to_walls);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(80.0f);
    float cm = static_cast<float>(options.snap_distance_m * 100.0);
    if (ImGui::DragFloat("within (cm)", &cm, 0.5f, 0.0f, 100.0f, "%.0f")) {
      options.snap_distance_m = cm / 100.0;
    }
  }
}

void DrawSolve(const RoomSolution* solution, const std::string& error, double solve_ms) {
  if (!solution) {
    DrawPanelMessage(error.empty() ? "not solved" : error, true);
    return;
  }
  ImGui::TextUnformatted(solveSummary(*solution).c_str());
  ImGui::TextDisabled("solved in %.2f ms, %d iterations", solve_ms, solution->iterations);
  for (const std::string& w : solution->warnings) {
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "! %s", w.c_str());
  }
}

void DrawLines(ModelState& model, Selection& selection, const RoomSolution* solution,
               ModellingPanelResult& result) {
  constexpr ImGuiTableFlags kFlags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                                     ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingFixedFit;
  const float height = std::min(8.0f, static_cast<float>(model.lines.size()) + 1.5f) *
                       ImGui::GetTextLineHeightWithSpacing();
  const NoTextWrap no_wrap;  // numbers are clipped at their cells, not broken
  if (!ImGui::BeginTable("##lines", 4, kFlags, ImVec2(0.0f, height))) return;
  ImGui::TableSetupColumn("line");
  ImGui::TableSetupColumn("axis");
  ImGui::TableSetupColumn("residual");
  ImGui::TableSetupColumn("flag", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  int remove = -1;
  for (size_t i = 0; i < model.lines.size(); ++i) {
    ModelLine& line = model.lines[i];
    ImGui::PushID(line.id);
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    char label[32];
    std::snprintf(label, sizeof label, "%d", line.id);
    if (ImGui::Selectable(label, selection.line_id == line.id)) selection = {line.id, -1};
    ImGui::TableSetColumnIndex(1);
    int axis = static_cast<int>(line.axis);
    ImGui::SetNextItemWidth(48.0f);
    if (ImGui::Combo("##axis", &axis, kAxisItems)) {
      line.axis = Axis(axis);
      result.message = "line " + std::to_string(line.id) + " is now on axis " + axisName(line.axis);
    }
    ImGui::TableSetColumnIndex(2);
    if (solution && i < solution->line_residual_deg.size()) {
      ImGui::Text("%.3f deg", solution->line_residual_deg[i]);
    } else {
      ImGui::TextDisabled("-");
    }
    ImGui::TableSetColumnIndex(3);
    if (solution && i < solution->calibration.lines.size() &&
        solution->calibration.lines[i].likely_misassigned) {
      ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.3f, 1.0f), "misassigned?");
      ImGui::SameLine();
    }
    if (ImGui::SmallButton("delete")) remove = line.id;
    ImGui::PopID();
  }
  ImGui::EndTable();
  if (remove >= 0) {
    deleteLine(model, remove);
    result.message = "deleted line " + std::to_string(remove);
  }
}

std::string sizeText(const Primitive& p, const RoomSolution* solution) {
  if (!solution) return "-";
  const SolvedPrimitive* s = solvedPrimitive(*solution, p.id);
  if (!s) return "not placed";
  char buf[160];
  switch (p.kind) {
    case PrimitiveKind::kBox:
      std::snprintf(buf, sizeof buf, "%.2f x %.2f x %.2f m (+- %.1f cm)", s->size[0].metres,
                    s->size[1].metres, s->size[2].metres,
                    100.0 * std::max({s->size[0].sigma_m, s->size[1].sigma_m, s->size[2].sigma_m}));
      return buf;
    case PrimitiveKind::kRectangle:
      std::snprintf(buf, sizeof buf, "%.2f x %.2f m (+- %.1f cm)", s->size[0].metres,
                    s->size[1].metres, 100.0 * std::max(s->size[0].sigma_m, s->size[1].sigma_m));
      return buf;
    case PrimitiveKind::kWall:
      std::snprintf(buf, sizeof buf, "%s = %s", axisName(s->wall_axis),
                    dimension(s->offset).c_str());
      return buf;
    case PrimitiveKind::kCeiling:
      return "z = " + dimension(s->offset);
    case PrimitiveKind::kFloor:
      return "z = 0";
  }
  return "-";
}

void DrawPrimitives(ModelState& model, Selection& selection, const RoomSolution* solution) {
  constexpr ImGuiTableFlags kFlags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                                     ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingFixedFit;
  const float height = std::min(8.0f, static_cast<float>(model.primitives.size()) + 1.5f) *
                       ImGui::GetTextLineHeightWithSpacing();
  const NoTextWrap no_wrap;  // numbers are clipped at their cells, not broken
  if (!ImGui::BeginTable("##primitives", 3, kFlags, ImVec2(0.0f, height))) return;
  ImGui::TableSetupColumn("primitive");
  ImGui::TableSetupColumn("material");
  ImGui::TableSetupColumn("size", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  for (const Primitive& p : model.primitives) {
    ImGui::PushID(p.id);
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    if (ImGui::Selectable(primitiveLabel(p).c_str(), selection.primitive_id == p.id)) {
      selection = {-1, p.id};
    }
    ImGui::TableSetColumnIndex(1);
    const bool valid = p.material >= 0 && p.material < static_cast<int>(model.materials.size());
    ImGui::TextUnformatted(valid ? model.materials[p.material].name.c_str() : "?");
    ImGui::TableSetColumnIndex(2);
    ImGui::TextUnformatted(sizeText(p, solution).c_str());
    ImGui::PopID();
  }
  ImGui::EndTable();
}

void DrawSelected(ModelState& model, Selection& selection, ModellingPanelResult& result) {
  const int index = findPrimitive(model, selection.primitive_id);
  if (index < 0) {
    ImGui::TextDisabled("select a primitive (Select tool, or a row above) to edit it");
    return;
  }
  Primitive& p = model.primitives[index];
  ImGui::PushID("selected");
  ImGui::Text("%s %d, %zu picks", primitiveKindName(p.kind), p.id, p.picks.size());
  ImGui::SetNextItemWidth(180.0f);
  ImGui::InputText("name", &p.name);
  noteActive("name-" + std::to_string(p.id), result);
  std::string names;
  for (const MaterialGroup& m : model.materials) names += m.name + '\0';
  ImGui::SetNextItemWidth(180.0f);
  ImGui::Combo("material", &p.material, names.c_str());
  if (p.kind == PrimitiveKind::kBox) {
    for (const Primitive& w : model.primitives) {
      if (w.kind != PrimitiveKind::kWall) continue;
      const auto it = std::find(p.snaps.begin(), p.snaps.end(), WallSnap{w.id});
      bool on = it != p.snaps.end();
      const std::string label = "snap onto " + primitiveLabel(w);
      if (ImGui::Checkbox(label.c_str(), &on)) {
        if (on) {
          // At most one snap per wall axis.
          std::erase_if(p.snaps, [&](const WallSnap& s) {
            const int k = findPrimitive(model, s.wall_id);
            return k >= 0 && model.primitives[k].wall_axis == w.wall_axis;
          });
          p.snaps.push_back({w.id});
        } else {
          p.snaps.erase(it);
        }
      }
    }
  }
  if (ImGui::Button("Delete primitive")) {
    result.message = deletePrimitive(model, selection.primitive_id);
    selection.primitive_id = -1;
  }
  ImGui::PopID();
}

void DrawScale(ModelState& model, ToolOptions& options, ModellingPanelResult& result) {
  bool has = model.scale.has_value();
  if (ImGui::Checkbox("known distance", &has)) {
    if (has) {
      model.scale = KnownDistance{};
    } else {
      model.scale.reset();
    }
  }
  if (!model.scale) {
    ImGui::TextDisabled("without one the probe is taken to be 1 m above the floor");
    return;
  }
  KnownDistance& k = *model.scale;
  int kind = static_cast<int>(k.kind);
  ImGui::SetNextItemWidth(160.0f);
  if (ImGui::Combo("kind", &kind, "probe height\0floor to ceiling\0two floor points\0")) {
    k.kind = static_cast<ScaleKind>(kind);
  }
  ImGui::SetNextItemWidth(160.0f);
  ImGui::InputDouble("metres", &k.metres, 0.01, 0.1, "%.3f");
  noteActive("scale-metres", result);
  k.metres = std::max(k.metres, 1e-3);
  if (k.kind == ScaleKind::kTwoPoints) {
    options.scale_metres = k.metres;
    ImGui::TextDisabled("Scale tool (M): click the two floor points");
  }
}

void DrawMaterials(ModelState& model, ModellingPanelResult& result) {
  int remove = -1;
  for (size_t i = 0; i < model.materials.size(); ++i) {
    MaterialGroup& m = model.materials[i];
    ImGui::PushID(static_cast<int>(i));
    ImGui::ColorEdit3("##colour", &m.display_colour.x, ImGuiColorEditFlags_NoInputs);
    noteActive("material-colour-" + std::to_string(i), result);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(150.0f);
    ImGui::InputText("##name", &m.name);
    noteActive("material-name-" + std::to_string(i), result);
    ImGui::SameLine();
    int users = 0;
    for (const Primitive& p : model.primitives) users += p.material == static_cast<int>(i);
    ImGui::TextDisabled("%d", users);
    if (model.materials.size() > 1) {
      ImGui::SameLine();
      if (ImGui::SmallButton("delete")) remove = static_cast<int>(i);
    }
    ImGui::PopID();
  }
  if (remove >= 0) {
    result.message = "deleted material group " + model.materials[remove].name;
    deleteMaterial(model, remove);
  }
  if (ImGui::Button("Add group")) {
    model.materials.push_back(
        {"group " + std::to_string(model.materials.size()), {0.7f, 0.7f, 0.7f}});
  }
}

}  // namespace

std::string solveSummary(const RoomSolution& s) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "tilt %.2f deg, probe %.3f +- %.3f m above the floor\n",
                s.calibration.tilt_deg, s.probe_height.metres, s.probe_height.sigma_m);
  std::string text = buf;
  // A room dimension is 0 until its pair of walls (or the ceiling) exists.
  auto dim = [](const char* name, const Dimension& d) {
    char part[96];
    if (d.metres > 0.0) {
      std::snprintf(part, sizeof part, "%s %.2f +- %.2f m", name, d.metres, d.sigma_m);
    } else {
      std::snprintf(part, sizeof part, "%s -", name);
    }
    return std::string(part);
  };
  text += "room: " + dim("width", s.room.width) + ", " + dim("length", s.room.length) + ", " +
          dim("height", s.room.height) + "\n";
  std::snprintf(buf, sizeof buf, "RMS residual: lines %.3f deg, picks %.3f deg (sigma %.3f deg)",
                s.rms_line_residual_deg, s.rms_pick_residual_deg, s.sigma_deg);
  return text + buf;
}

ModellingPanelResult DrawModellingPanel(const char* title, bool* open, ModelState& model,
                                        ToolOptions& options, Selection& selection,
                                        const RoomSolution* solution,
                                        const std::string& solve_error, double solve_ms,
                                        LoupeSettings* loupe) {
  ModellingPanelResult result;
  // Right-hand side below the View panel; the Open panel has the left.
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoFocusOnAppearing)) {
    ImGui::End();
    return result;
  }
  ImGui::PushTextWrapPos(0.0f);  // long texts wrap at the panel's edge
  DrawTools(options, result.anchor);
  if (loupe && ImGui::TreeNode("Loupe (G)")) {
    DrawLoupeSettings(*loupe);
    ImGui::TreePop();
  }
  ImGui::Separator();
  DrawSolve(solution, solve_error, solve_ms);
  if (ImGui::CollapsingHeader("Lines", ImGuiTreeNodeFlags_DefaultOpen)) {
    DrawLines(model, selection, solution, result);
  }
  if (ImGui::CollapsingHeader("Primitives", ImGuiTreeNodeFlags_DefaultOpen)) {
    DrawPrimitives(model, selection, solution);
    DrawSelected(model, selection, result);
  }
  if (ImGui::CollapsingHeader("Scale")) DrawScale(model, options, result);
  if (ImGui::CollapsingHeader("Material groups")) DrawMaterials(model, result);
  ImGui::PopTextWrapPos();
  ImGui::End();
  return result;
}

}  // namespace relume
