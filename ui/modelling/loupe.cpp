#include "ui/modelling/loupe.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include "reconstruct/base/result.h"

namespace relume {
namespace {

constexpr int kMinSidePx = 64, kMaxSidePx = 512;
constexpr float kGapPx = 28.0f;  // between the cursor and the loupe: the pick stays visible
constexpr float kBorderPx = 3.0f;

ImVec2 im(glm::vec2 p) { return ImVec2(p.x, p.y); }

LoupeSettings clamped(LoupeSettings s) {
  s.zoom = std::isfinite(s.zoom) ? std::clamp(s.zoom, kMinLoupeZoom, kMaxLoupeZoom) : 4.0f;
  s.size_px = std::clamp(s.size_px, kMinSidePx, kMaxSidePx);
  return s;
}

glm::mat2 imageFromScreen(const ZoomFrame& frame, const LoupeSettings& settings) {
  // Following the view: one window pixel of the picture is 1/zoom of a view pixel, which the
  // Jacobian takes into the magnified image. Upright: the magnified image as it is, scaled.
  if (settings.follow_view) {
    return glm::mat2(frame.jacobian_x, frame.jacobian_y) / settings.zoom;
  }
  return glm::mat2(frame.zoom / settings.zoom);
}

// The magnified-image extent (pixels from pick_px, either axis) that the picture's corners need.
float coverage(const glm::mat2& image_from_screen, float side) {
  const float h = 0.5f * side;
  float extent = 0.0f;
  for (const glm::vec2 corner : {glm::vec2(h, h), glm::vec2(-h, h)}) {
    const glm::vec2 p = image_from_screen * corner;
    extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
  }
  return extent;
}

}  // namespace

bool LoupeSettings::check() const {
  return std::isfinite(zoom) && zoom >= kMinLoupeZoom && zoom <= kMaxLoupeZoom &&
         size_px >= kMinSidePx && size_px <= kMaxSidePx;
}

void toggleLoupe(LoupeSettings& settings) { settings.enabled = !settings.enabled; }

float stepLoupeZoom(float zoom, int steps) {
  const float z = std::isfinite(zoom) && zoom > 0.0f ? zoom : 4.0f;
  // Steps land on powers of two even from an in-between zoom (a slider value).
  const float level = std::round(std::log2(z)) + static_cast<float>(steps);
  return std::clamp(std::exp2(level), kMinLoupeZoom, kMaxLoupeZoom);
}

glm::vec2 loupeBoxPosition(glm::vec2 cursor_px, glm::vec2 size, glm::ivec2 viewport_px, float gap) {
  glm::vec2 p;
  for (int axis = 0; axis < 2; ++axis) {
    const float limit = static_cast<float>(viewport_px[axis]);
    float v = cursor_px[axis] + gap;
    if (v + size[axis] > limit) v = cursor_px[axis] - gap - size[axis];
    p[axis] = std::clamp(v, 0.0f, std::max(0.0f, limit - size[axis]));
  }
  return p;
}

LoupeLayout layoutLoupe(const ViewCamera& main, glm::vec2 cursor_px, glm::ivec2 viewport_px,
                        const LoupeSettings& settings, float label_height) {
  RELUME_REQUIRE(settings.check(), "loupe settings out of range (zoom " +
                                       std::to_string(settings.zoom) + ", size " +
                                       std::to_string(settings.size_px) + ")");
  LoupeLayout layout;
  layout.side = static_cast<float>(settings.size_px);
  layout.label_height = label_height;
  layout.picture_min = loupeBoxPosition(
      cursor_px, glm::vec2(layout.side, layout.side + label_height), viewport_px, kGapPx);
  layout.crosshair = layout.picture_min + glm::vec2(0.5f * layout.side);

  // The magnified image must cover the picture however the picture is turned, around pick_px,
  // which is off the image centre near the poles (ZoomFrame::centre_error_deg).
  layout.frame = zoomFrameAt(main, cursor_px, viewport_px, settings.zoom, settings.size_px);
  for (int pass = 0; pass < 2; ++pass) {
    layout.image_from_screen = imageFromScreen(layout.frame, settings);
    const glm::vec2 off = glm::abs(layout.frame.pick_px - glm::vec2(0.5f * layout.frame.size_px));
    const int needed = static_cast<int>(std::ceil(
        2.0f * (coverage(layout.image_from_screen, layout.side) + std::max(off.x, off.y)) + 4.0f));
    if (needed <= layout.frame.size_px) break;
    layout.frame = zoomFrameAt(main, cursor_px, viewport_px, settings.zoom, needed);
  }
  layout.image_from_screen = imageFromScreen(layout.frame, settings);
  return layout;
}

glm::vec2 loupeImageFromScreen(const LoupeLayout& layout, glm::vec2 screen) {
  return layout.frame.pick_px + layout.image_from_screen * (screen - layout.crosshair);
}

glm::vec2 loupeScreenFromImage(const LoupeLayout& layout, glm::vec2 image) {
  return layout.crosshair + glm::inverse(layout.image_from_screen) * (image - layout.frame.pick_px);
}

bool loupeScreenFromDirection(const LoupeLayout& layout, glm::vec3 dir_in_probe,
                              glm::vec2* screen) {
  glm::vec2 image(0.0f);
  const int size = layout.frame.size_px;
  if (!layout.frame.camera.project(dir_in_probe, size, size, &image)) return false;
  *screen = loupeScreenFromImage(layout, image);
  return true;
}

void DrawLoupe(const PanoramaRenderer& renderer, const PanoramaView& view, glm::vec2 cursor_px,
               glm::ivec2 viewport_px, const LoupeSettings& settings, LoupeState& state,
               const LoupeOverlay& overlay) {
  state.shown = false;
  if (!settings.enabled || !renderer.hasEnvironment()) return;
  if (viewport_px.x <= 0 || viewport_px.y <= 0) return;
  if (!std::isfinite(cursor_px.x) || !std::isfinite(cursor_px.y)) return;
  const LoupeSettings s = clamped(settings);
  const float label_height = ImGui::GetTextLineHeight() + 2.0f * kBorderPx;
  state.layout = layoutLoupe(view.camera, cursor_px, viewport_px, s, label_height);
  const LoupeLayout& layout = state.layout;
  const ZoomFrame& frame = layout.frame;

  PanoramaView zoomed = view;
  zoomed.camera = frame.camera;
  const uint32_t texture = state.view.render(renderer, zoomed, frame.size_px, frame.size_px);

  ImDrawList* list = ImGui::GetForegroundDrawList();
  const glm::vec2 p0 = layout.picture_min, p1 = p0 + glm::vec2(layout.side);
  list->AddRectFilled(im(p0 - kBorderPx), im(p1 + glm::vec2(kBorderPx, kBorderPx + label_height)),
                      IM_COL32(20, 20, 24, 235), 4.0f);

  // The picture: its corners show these magnified-image pixels; the texture's row 0 is the
  // bottom (GL), so t = 1 - y / size.
  const float inv = 1.0f / static_cast<float>(frame.size_px);
  auto uv = [&](glm::vec2 screen) {
    const glm::vec2 image = loupeImageFromScreen(layout, screen);
    return ImVec2(image.x * inv, 1.0f - image.y * inv);
  };
  const glm::vec2 tl = p0, tr(p1.x, p0.y), br = p1, bl(p0.x, p1.y);
  list->AddImageQuad(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture)), im(tl), im(tr),
                     im(br), im(bl), uv(tl), uv(tr), uv(br), uv(bl));

  // Overlays drawn in the magnified image's pixels, then moved onto the picture.
  list->PushClipRect(im(p0), im(p1), true);
  if (overlay) {
    const int first = list->VtxBuffer.Size;
    overlay(list, frame.camera, glm::ivec2(frame.size_px));
    for (int i = first; i < list->VtxBuffer.Size; ++i) {
      ImDrawVert& v = list->VtxBuffer[i];
      const glm::vec2 p = loupeScreenFromImage(layout, glm::vec2(v.pos.x, v.pos.y));
      v.pos = im(p);
    }
  }
  // The crosshair, open in the middle so the picked texel stays visible: dark under light.
  const glm::vec2 c = layout.crosshair;
  constexpr float kGap = 4.0f, kArm = 16.0f;
  for (int layer = 0; layer < 2; ++layer) {
    const ImU32 colour = layer == 0 ? IM_COL32(0, 0, 0, 200) : IM_COL32(255, 255, 255, 255);
    const float thickness = layer == 0 ? 3.0f : 1.0f;
    list->AddLine(im(c + glm::vec2(-kArm, 0)), im(c + glm::vec2(-kGap, 0)), colour, thickness);
    list->AddLine(im(c + glm::vec2(kGap, 0)), im(c + glm::vec2(kArm, 0)), colour, thickness);
    list->AddLine(im(c + glm::vec2(0, -kArm)), im(c + glm::vec2(0, -kGap)), colour, thickness);
    list->AddLine(im(c + glm::vec2(0, kGap)), im(c + glm::vec2(0, kArm)), colour, thickness);
  }
  list->PopClipRect();
  list->AddRect(im(p0), im(p1), IM_COL32(200, 200, 210, 255));

  // The pick's direction in the lat-long convention (reconstruct/probe/latlong.h): azimuth from +Y
  // towards +X, elevation above the horizon.
  const glm::vec3 d = frame.pick_dir;
  char label[96];
  const bool limited = frame.zoom < 0.99f * s.zoom;
  std::snprintf(label, sizeof label, "%gx%s  az %.2f  el %.2f", s.zoom, limited ? " (soft)" : "",
                glm::degrees(std::atan2(d.x, d.y)),
                glm::degrees(std::asin(std::clamp(d.z, -1.0f, 1.0f))));
  list->AddText(ImVec2(p0.x + 2.0f, p1.y + kBorderPx), IM_COL32(230, 230, 235, 255), label);
  state.shown = true;
}

bool DrawLoupeSettings(LoupeSettings& settings) {
  bool changed = ImGui::Checkbox("loupe", &settings.enabled);
  changed |= ImGui::SliderFloat("loupe zoom", &settings.zoom, kMinLoupeZoom, kMaxLoupeZoom, "%.1fx",
                                ImGuiSliderFlags_Logarithmic);
  changed |= ImGui::SliderInt("loupe size", &settings.size_px, kMinSidePx, kMaxSidePx, "%d px");
  changed |= ImGui::Checkbox("loupe turns with the view", &settings.follow_view);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip(
        "On: the picture is oriented like the view around the cursor.\n"
        "Off: upright, the room's verticals vertical.");
  }
  if (changed) settings = clamped(settings);
  return changed;
}

}  // namespace relume
