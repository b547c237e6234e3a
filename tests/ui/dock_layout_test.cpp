#include "ui/dock_layout.h"

#include <gtest/gtest.h>

namespace relume {
namespace {

// The panorama keeps the larger middle part at every width a user runs the window at, and a
// column's panels stack between the menu bar and the status bar without overlapping.
TEST(DockLayout, ColumnsLeaveThePanoramaTheLargerPart) {
  for (const float width : {640.0f, 1024.0f, 1280.0f, 1920.0f, 3840.0f}) {
    const DockColumns c = dockColumns(width);
    EXPECT_GT(c.left, 0.0f);
    EXPECT_GT(c.right, 0.0f);
    EXPECT_GE(width - c.left - c.right, 0.5f * width) << width;
  }
  // Wide enough: the bounds hold (the tools' buttons need about 280 pixels).
  EXPECT_GE(dockColumns(1280.0f).right, 280.0f);
  EXPECT_LE(dockColumns(3840.0f).left, 440.0f);
  EXPECT_LE(dockColumns(3840.0f).right, 480.0f);
}

// A panel that wishes for a wider column gets it from the next frame, within kMostWithWishes.
TEST(DockLayout, AWideningWishTakesAtMostItsShare) {
  for (const float width : {1024.0f, 1280.0f, 1920.0f}) {
    const DockColumns plain = dockColumns(width);
    const DockColumns wide = dockColumns(width, 470.0f, 0.0f);
    EXPECT_GT(wide.left, plain.left) << width;
    EXPECT_LE(wide.left + wide.right, kMostWithWishes * width) << width;
  }
  EXPECT_FLOAT_EQ(dockColumns(1920.0f, 470.0f, 0.0f).left, 470.0f);  // room enough: as wished
  DockLayout dock;
  dock.begin({1280.0f, 720.0f}, 19.0f, 44.0f);
  const float before = dock.place(DockSide::kLeft, "Estimate", 0.0f, true, 470.0f).size.x;
  dock.begin({1280.0f, 720.0f}, 19.0f, 44.0f);
  const float after = dock.place(DockSide::kLeft, "Estimate", 0.0f, true, 470.0f).size.x;
  EXPECT_LT(before, after);
  EXPECT_GT(after, 440.0f);
}

// The window keeps drawing while the layout changes, and idles once it stays the same.
TEST(DockLayout, ChangedUntilTheLayoutSettles) {
  DockLayout dock;
  const auto frame = [&](float view_height) {
    dock.begin({1280.0f, 720.0f}, 19.0f, 44.0f);
    dock.place(DockSide::kRight, "View", view_height, false);
    dock.place(DockSide::kRight, "Modelling", 0.0f, true);
  };
  frame(240.0f);
  EXPECT_TRUE(dock.changed());  // the first frame: nothing was placed before
  frame(160.0f);                // the View panel's content shrank: Modelling moves up
  EXPECT_TRUE(dock.changed());
  frame(160.0f);
  EXPECT_FALSE(dock.changed());
  frame(160.0f);
  EXPECT_FALSE(dock.changed());
}

TEST(DockLayout, PanelsStackFitThenFill) {
  DockLayout dock;
  dock.begin({1024.0f, 700.0f}, 19.0f, 44.0f);
  const DockRect view = dock.place(DockSide::kRight, "View", 160.0f, false);
  const DockRect modelling = dock.place(DockSide::kRight, "Modelling", 0.0f, true);
  const DockRect open = dock.place(DockSide::kLeft, "Open probe", 5000.0f, false);
  const float floor = 700.0f - 44.0f - DockLayout::kGap;
  EXPECT_FLOAT_EQ(view.pos.y, 19.0f + DockLayout::kGap);
  EXPECT_FLOAT_EQ(view.size.y, 160.0f);
  EXPECT_FLOAT_EQ(view.right(), 1024.0f - DockLayout::kGap);
  EXPECT_FLOAT_EQ(modelling.pos.y, view.bottom() + DockLayout::kGap);
  EXPECT_FLOAT_EQ(modelling.bottom(), floor);  // fills down to the status bar
  EXPECT_FLOAT_EQ(open.pos.x, DockLayout::kGap);
  EXPECT_FLOAT_EQ(open.bottom(), floor);  // a too tall panel is cut at the status bar
  EXPECT_LT(open.right(), view.pos.x);    // the columns never meet
  ASSERT_EQ(dock.placed().size(), 3u);
  EXPECT_NE(dock.describe().find("Modelling"), std::string::npos);
}

// A window so short that a filling panel would vanish still gets it a usable height (inside
// the window, under the menu bar), and nothing has a negative size.
TEST(DockLayout, TinyWindowKeepsSizesUsable) {
  DockLayout dock;
  dock.begin({300.0f, 200.0f}, 19.0f, 60.0f);
  const DockRect view = dock.place(DockSide::kRight, "View", 400.0f, false);
  const DockRect modelling = dock.place(DockSide::kRight, "Modelling", 0.0f, true);
  EXPECT_GE(view.size.y, 0.0f);
  EXPECT_GE(modelling.size.y, 0.0f);
  EXPECT_GE(modelling.pos.y, 19.0f);
  EXPECT_LE(modelling.bottom(), 200.0f);
  DockLayout zero;
  zero.begin({0.0f, 0.0f}, 0.0f, 0.0f);
  const DockRect r = zero.place(DockSide::kLeft, "Open probe", 100.0f, true);
  EXPECT_GE(r.size.x, 0.0f);
  EXPECT_GE(r.size.y, 0.0f);
}

}  // namespace
}  // namespace relume
