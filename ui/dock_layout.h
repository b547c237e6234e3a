#pragma once
// The window's docked layout: a column of panels on each side of the panorama, between the menu
// bar and the status bar, re-placed and resized with the window every frame, so that no panel
// runs off the window or under the status bar and the panorama keeps the larger middle part.
// Panels stack in a column in the order they are placed: one that fits takes its content's
// height (what is left at most), one that fills takes the rest. The arithmetic is pure (tested
// headless); PlaceDocked applies it to the next ImGui window.
#include <string>
#include <vector>

#include <glm/vec2.hpp>

namespace relume {

enum class DockSide { kLeft, kRight };

struct DockRect {
  glm::vec2 pos{0.0f}, size{0.0f};
  float right() const { return pos.x + size.x; }
  float bottom() const { return pos.y + size.y; }
};

/// The columns' widths for a window `width` wide: the left one (the Open probe and Estimate
/// panels) about a fifth, the right one (View, Modelling: the tools) about a quarter, each within
/// bounds a panel's controls need, and together never more than half the window. A column
/// holding a panel that wishes to be wider (the Estimate panel's tables: `left_wish`,
/// `right_wish`, 0 for none) gets that width, and then the two together take at most
/// kMostWithWishes of the window.
struct DockColumns {
  float left = 0.0f, right = 0.0f;
};
inline constexpr float kMostWithWishes = 0.62f;
DockColumns dockColumns(float width, float left_wish = 0.0f, float right_wish = 0.0f);

class DockLayout {
 public:
  /// A new frame in a window `size` big, with the menu bar `top` high and the status bar
  /// `bottom` high (its last height).
  void begin(glm::vec2 size, float top, float bottom);
  /// The rect of the next panel in `side`'s column: `wanted` high (its content, title bar
  /// included) when it fits, the rest of the column when it fills (at least kMinFill when there
  /// is that much). `name` is kept for the log.
  /// `width_wish` (0: none): the panel would like its column this wide (from the next frame).
  DockRect place(DockSide side, const std::string& name, float wanted, bool fill,
                 float width_wish = 0.0f);
  /// The panels placed this frame, in order.
  struct Placed {
    std::string name;
    DockSide side = DockSide::kLeft;
    DockRect rect;
  };
  const std::vector<Placed>& placed() const { return placed_; }
  /// "layout 1024x700: View 778,19 246x204; Modelling ..." (window pixels), for the test log.
  std::string describe() const;
  glm::vec2 window() const { return size_; }
  /// True when this frame placed the panels otherwise than the frame before (a panel's content
  /// grew, the window was resized): the window keeps drawing until the layout settles.
  bool changed() const;

  static constexpr float kGap = 4.0f;  // between panels and from the edges
  static constexpr float kMinFill = 120.0f;

 private:
  glm::vec2 size_{0.0f};
  float top_ = 0.0f, bottom_ = 0.0f;
  DockColumns columns_;
  float next_y_[2] = {0.0f, 0.0f};
  float wish_[2] = {0.0f, 0.0f};  // the widest wishes so far (the next frame's columns)
  std::vector<Placed> placed_;
  std::vector<Placed> previous_;  // the frame before's, for changed()
};

/// Places the ImGui window `name`, drawn next, in `side`'s column of `layout` (its height from
/// its content the frame before when it does not fill). Needs an ImGui frame.
void PlaceDocked(DockLayout& layout, DockSide side, const char* name, bool fill,
                 float width_wish = 0.0f);

}  // namespace relume
