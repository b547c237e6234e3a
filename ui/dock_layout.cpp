#include "ui/dock_layout.h"

#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cstdio>

namespace relume {

DockColumns dockColumns(float width, float left_wish, float right_wish) {
  DockColumns c;
  c.left = std::max(std::clamp(0.22f * width, 230.0f, 440.0f), left_wish);
  c.right = std::max(std::clamp(0.27f * width, 280.0f, 480.0f), right_wish);
  // The panorama keeps at least half of a narrow window (or kMostWithWishes, for a wide panel).
  const float share = left_wish > 0.0f || right_wish > 0.0f ? kMostWithWishes : 0.5f;
  const float most = std::max(0.0f, share * width - 2.0f * DockLayout::kGap);
  const float both = c.left + c.right;
  if (both > most && both > 0.0f) {
    c.left *= most / both;
    c.right *= most / both;
  }
  return c;
}

void DockLayout::begin(glm::vec2 size, float top, float bottom) {
  size_ = size;
  top_ = top;
  bottom_ = bottom;
  columns_ = dockColumns(size.x, wish_[0], wish_[1]);
  wish_[0] = wish_[1] = 0.0f;
  next_y_[0] = next_y_[1] = top + kGap;
  previous_ = std::move(placed_);
  placed_.clear();
}

DockRect DockLayout::place(DockSide side, const std::string& name, float wanted, bool fill,
                           float width_wish) {
  const int i = side == DockSide::kLeft ? 0 : 1;
  wish_[i] = std::max(wish_[i], width_wish);
  const float width = i == 0 ? columns_.left : columns_.right;
  const float floor = size_.y - bottom_ - kGap;  // the column's lower end
  const float y = next_y_[i];
  const float rest = std::max(0.0f, floor - y);
  float height = fill ? rest : std::min(std::max(wanted, 0.0f), rest);
  if (fill && height < kMinFill) height = std::min(kMinFill, std::max(0.0f, floor - top_ - kGap));
  DockRect rect;
  rect.pos = {i == 0 ? kGap : size_.x - kGap - width, std::min(y, std::max(top_, floor - height))};
  rect.size = {width, height};
  next_y_[i] = rect.bottom() + kGap;
  placed_.push_back({name, side, rect});
  return rect;
}

bool DockLayout::changed() const {
  if (placed_.size() != previous_.size()) return true;
  for (size_t i = 0; i < placed_.size(); ++i) {
    const Placed& a = placed_[i];
    const Placed& b = previous_[i];
    if (a.name != b.name || a.rect.pos != b.rect.pos || a.rect.size != b.rect.size) return true;
  }
  return false;
}

std::string DockLayout::describe() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "layout %dx%d (status bar at %d):", static_cast<int>(size_.x),
                static_cast<int>(size_.y), static_cast<int>(size_.y - bottom_));
  std::string out = buf;
  for (const Placed& p : placed_) {
    std::snprintf(buf, sizeof buf, " %s %d,%d %dx%d;", p.name.c_str(),
                  static_cast<int>(p.rect.pos.x), static_cast<int>(p.rect.pos.y),
                  static_cast<int>(p.rect.size.x), static_cast<int>(p.rect.size.y));
    out += buf;
  }
  return out;
}

void PlaceDocked(DockLayout& layout, DockSide side, const char* name, bool fill, float width_wish) {
  // The content's height the frame before (title bar and padding included); before its first
  // frame a panel takes a third of the window's height, which its content corrects next frame.
  float wanted = layout.window().y / 3.0f;
  if (const ImGuiWindow* window = ImGui::FindWindowByName(name)) {
    wanted = window->Collapsed ? window->TitleBarHeight()
                               : window->ContentSize.y + 2.0f * window->WindowPadding.y +
                                     window->TitleBarHeight();
    if (window->Collapsed) fill = false;
  }
  const DockRect rect = layout.place(side, name, wanted, fill, width_wish);
  ImGui::SetNextWindowPos(ImVec2(rect.pos.x, rect.pos.y), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(rect.size.x, rect.size.y), ImGuiCond_Always);
}

}  // namespace relume
