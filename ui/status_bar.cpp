#include "ui/status_bar.h"

#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "reconstruct/probe/probe_source.h"

namespace relume {

std::string probeSummary(const LoadedProbe& p) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s | %s%s%s | %dx%d %s -> lat-long %dx%d | %.1f stops",
                p.source.path.filename().string().c_str(), formatName(p.format),
                p.details.empty() ? "" : ", ", p.details.c_str(), p.image_width, p.image_height,
                mappingName(p.geometry.mapping), p.map.radiance.width, p.map.radiance.height,
                p.stats.robust_range_stops);
  std::string line = buf;
  // The repairs, short: only the kinds that occurred (RepairReport::summary() has them all).
  const RepairReport& r = p.repairs;
  if (r.total() > 0) {
    line += " | repaired";
    if (r.nan_values > 0) line += " " + std::to_string(r.nan_values) + " NaN";
    if (r.inf_values > 0) line += " " + std::to_string(r.inf_values) + " Inf";
    if (r.negative_values > 0) {
      std::snprintf(buf, sizeof buf, " %zu negative (min %.2g)", r.negative_values,
                    r.most_negative);
      line += buf;
    }
  }
  return line;
}

namespace {

// The bar's window padding.
const ImVec2 kPadding(8.0f, 4.0f);

// The height of the message line wrapped at `wrap` pixels: at most kStatusMessageMaxLines.
float messageHeight(const std::string& message, float wrap) {
  return std::min(ImGui::CalcTextSize(message.c_str(), nullptr, false, std::max(1.0f, wrap)).y,
                  kStatusMessageMaxLines * ImGui::GetTextLineHeight());
}

}  // namespace

float StatusBarHeight(const StatusBarInfo& info, float width) {
  const ImGuiStyle& style = ImGui::GetStyle();
  const float message =
      info.message.empty()
          ? 0.0f
          : messageHeight(info.message, width - 2.0f * kPadding.x) + style.ItemSpacing.y;
  return std::max(style.WindowMinSize.y, message + ImGui::GetFrameHeight() + 2.0f * kPadding.y);
}

void DrawStatusBar(const StatusBarInfo& info) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  const float height = StatusBarHeight(info, viewport->Size.x);
  ImGui::SetNextWindowPos(ImVec2(viewport->Pos.x, viewport->Pos.y + viewport->Size.y - height));
  ImGui::SetNextWindowSize(ImVec2(viewport->Size.x, height));
  constexpr ImGuiWindowFlags kFlags =
      ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
      ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus;
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, kPadding);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowRounding, 0.0f);
  if (ImGui::Begin("##status", nullptr, kFlags)) {
    // Above the panels, so that a panel reaching the bottom never covers the message line (it
    // takes no focus: the flags keep it from being focused or brought forward on a click).
    ImGui::BringWindowToDisplayFront(ImGui::GetCurrentWindow());
    // The message line first, the whole width, wrapped (at most kStatusMessageMaxLines lines;
    // the full text in a tooltip): tool prompts, refusals, "saved", "restored the autosave".
    if (!info.message.empty()) {
      const ImVec4 colour =
          info.message_is_error ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.7f, 0.85f, 0.7f, 1);
      const float text_height = messageHeight(info.message, ImGui::GetContentRegionAvail().x);
      if (ImGui::BeginChild("##message", ImVec2(0, text_height), false,
                            ImGuiWindowFlags_NoScrollbar)) {
        ImGui::PushStyleColor(ImGuiCol_Text, colour);
        ImGui::TextWrapped("%s", info.message.c_str());
        ImGui::PopStyleColor();
      }
      ImGui::EndChild();
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", info.message.c_str());
    }
    char timing[64];
    const double fps = info.frame_ms > 0.0 ? 1000.0 / info.frame_ms : 0.0;
    std::snprintf(timing, sizeof timing, "%.1f ms (%.0f fps)", info.frame_ms, fps);
    // Below it two columns: the mode and the probe, clipped where the frame time starts.
    if (ImGui::BeginTable("##status_columns", 2, ImGuiTableFlags_SizingStretchProp)) {
      ImGui::TableSetupColumn("probe", ImGuiTableColumnFlags_WidthStretch);
      ImGui::TableSetupColumn("time", ImGuiTableColumnFlags_WidthFixed,
                              ImGui::CalcTextSize("0000.0 ms (0000 fps)").x);
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      if (!info.mode.empty()) {
        ImGui::TextColored(ImVec4(0.6f, 0.85f, 1.0f, 1.0f), "%s |", info.mode.c_str());
        ImGui::SameLine();
      }
      if (info.probe) {
        if (info.probe->low_dynamic_range) {
          ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.2f, 1.0f), "LDR source: highlights clipped |");
          ImGui::SameLine();
        }
        ImGui::TextUnformatted(probeSummary(*info.probe).c_str());
      } else {
        ImGui::TextDisabled("no probe loaded");
      }
      ImGui::TableSetColumnIndex(1);
      // Right-aligned, so that a clipped probe summary never runs into it.
      const float spare = ImGui::GetContentRegionAvail().x - ImGui::CalcTextSize(timing).x;
      if (spare > 0.0f) ImGui::SetCursorPosX(ImGui::GetCursorPosX() + spare);
      ImGui::TextUnformatted(timing);
      ImGui::EndTable();
    }
  }
  ImGui::End();
  ImGui::PopStyleVar(2);
}

}  // namespace relume
