#include "ui/view/view_input.h"

#include <gtest/gtest.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "support/input_events.h"
#include "ui/view/view_controls.h"

namespace relume {
namespace {

constexpr int kW = 1280, kH = 720;

using test::button;
using test::cursor;
using test::key;
using test::wheel;

// A press and release of the same key (or button) never share a frame, so ImGui 1.86, which
// only sees key state, sees every press.
TEST(FrameEvents, SplitBeforeAReleaseOfAKeyPressedInTheSameFrame) {
  EXPECT_EQ(frameEventCount({}), 0u);
  const std::vector<InputEvent> typed = {
      key(GLFW_KEY_LEFT_CONTROL), key(GLFW_KEY_A, GLFW_MOD_CONTROL),
      key(GLFW_KEY_A, GLFW_MOD_CONTROL, GLFW_RELEASE), key(GLFW_KEY_LEFT_CONTROL, 0, GLFW_RELEASE)};
  EXPECT_EQ(frameEventCount(typed), 2u);
  const std::vector<InputEvent> rest(typed.begin() + 2, typed.end());
  EXPECT_EQ(frameEventCount(rest), 2u);  // releases of keys pressed in an earlier frame
  const std::vector<InputEvent> click = {cursor({5, 5}), button(GLFW_PRESS, {5, 5}), cursor({6, 5}),
                                         button(GLFW_RELEASE, {6, 5})};
  EXPECT_EQ(frameEventCount(click), 3u);
  const std::vector<InputEvent> other = {key(GLFW_KEY_A), key(GLFW_KEY_B, 0, GLFW_RELEASE),
                                         wheel(1)};
  EXPECT_EQ(frameEventCount(other), 3u);
}

TEST(ViewInput, DragInOneFrameEqualsTheGrabDrag) {
  ViewCamera camera;
  ViewDrag drag;
  const auto c = handleViewInput({button(GLFW_PRESS, {540, 360}), cursor({600, 360}),
                                  cursor({740, 360}), button(GLFW_RELEASE, {740, 360})},
                                 {}, kW, kH, drag, camera);
  EXPECT_FALSE(drag.active);
  EXPECT_TRUE(c.drag_ended);
  const ViewCamera expected = dragCamera(ViewCamera{}, {540, 360}, {740, 360}, kW, kH);
  EXPECT_FLOAT_EQ(camera.yaw_deg, expected.yaw_deg);
  EXPECT_LT(camera.yaw_deg, 0.0f);
}

TEST(ViewInput, DragSpansFrames) {
  ViewCamera camera;
  ViewDrag drag;
  handleViewInput({button(GLFW_PRESS, {540, 360}), cursor({600, 360})}, {}, kW, kH, drag, camera);
  EXPECT_TRUE(drag.active);
  handleViewInput({cursor({740, 400})}, {}, kW, kH, drag, camera);
  const ViewCamera expected = dragCamera(ViewCamera{}, {540, 360}, {740, 400}, kW, kH);
  EXPECT_FLOAT_EQ(camera.yaw_deg, expected.yaw_deg);
  EXPECT_FLOAT_EQ(camera.pitch_deg, expected.pitch_deg);
}

TEST(ViewInput, ClickWithoutMovementKeepsTheCameraExactly) {
  ViewCamera camera{33.3f, -12.1f, 55.5f};
  const ViewCamera start = camera;
  ViewDrag drag;
  const auto c = handleViewInput(
      {button(GLFW_PRESS, {321, 123}), cursor({321, 123}), button(GLFW_RELEASE, {321, 123})}, {},
      kW, kH, drag, camera);
  EXPECT_TRUE(c.drag_ended);
  EXPECT_EQ(camera, start);
}

TEST(ViewInput, NoDragOrZoomOverTheUi) {
  ViewCamera camera;
  ViewDrag drag;
  InputCapture ui;
  ui.mouse_over_ui = true;
  handleViewInput({button(GLFW_PRESS, {100, 100}), cursor({300, 100}), wheel(2.0f)}, ui, kW, kH,
                  drag, camera);
  EXPECT_FALSE(drag.active);
  EXPECT_EQ(camera, ViewCamera{});
}

TEST(ViewInput, ScrollZooms) {
  ViewCamera camera;
  ViewDrag drag;
  const auto c = handleViewInput({wheel(1.0f), wheel(1.0f)}, {}, kW, kH, drag, camera);
  EXPECT_TRUE(c.scrolled);
  EXPECT_NEAR(camera.fov_y_deg, 70.0f * 0.81f, 1e-3f);
}

TEST(ViewInput, Shortcuts) {
  ViewCamera camera;
  ViewDrag drag;
  auto c = handleViewInput({key(GLFW_KEY_Z, GLFW_MOD_CONTROL)}, {}, kW, kH, drag, camera);
  EXPECT_TRUE(c.undo);
  EXPECT_FALSE(c.redo);
  c = handleViewInput({key(GLFW_KEY_Z, GLFW_MOD_CONTROL | GLFW_MOD_SHIFT)}, {}, kW, kH, drag,
                      camera);
  EXPECT_TRUE(c.redo);
  EXPECT_FALSE(c.undo);
  c = handleViewInput({key(GLFW_KEY_Y, GLFW_MOD_CONTROL)}, {}, kW, kH, drag, camera);
  EXPECT_TRUE(c.redo);
  c = handleViewInput(
      {key(GLFW_KEY_F12), key(GLFW_KEY_O, GLFW_MOD_CONTROL), key(GLFW_KEY_Q, GLFW_MOD_CONTROL)}, {},
      kW, kH, drag, camera);
  EXPECT_TRUE(c.screenshot && c.focus_open && c.quit);
  EXPECT_EQ(camera, ViewCamera{});
}

TEST(ViewInput, TextFieldsKeepTheirKeys) {
  ViewCamera camera;
  ViewDrag drag;
  InputCapture typing;
  typing.keyboard_to_ui = typing.text_input = true;
  const auto c =
      handleViewInput({key(GLFW_KEY_Z, GLFW_MOD_CONTROL), key(GLFW_KEY_LEFT), key(GLFW_KEY_R)},
                      typing, kW, kH, drag, camera);
  EXPECT_FALSE(c.undo);
  EXPECT_FALSE(c.reset_view);
  EXPECT_EQ(camera, ViewCamera{});
}

// A plain key toggles on an odd number of presses, never with Ctrl/Alt/Super or while typing.
TEST(ViewInput, PlainKeyToggles) {
  const InputCapture view;
  EXPECT_TRUE(plainKeyToggled({key(GLFW_KEY_G)}, view, GLFW_KEY_G));
  EXPECT_FALSE(plainKeyToggled({key(GLFW_KEY_G), key(GLFW_KEY_G)}, view, GLFW_KEY_G));
  EXPECT_FALSE(plainKeyToggled({key(GLFW_KEY_G, 0, GLFW_RELEASE)}, view, GLFW_KEY_G));
  EXPECT_FALSE(plainKeyToggled({key(GLFW_KEY_O)}, view, GLFW_KEY_G));
  EXPECT_FALSE(plainKeyToggled({key(GLFW_KEY_G, GLFW_MOD_CONTROL)}, view, GLFW_KEY_G));
  EXPECT_TRUE(plainKeyToggled({key(GLFW_KEY_G, GLFW_MOD_SHIFT)}, view, GLFW_KEY_G));
  InputCapture typing;
  typing.text_input = true;
  EXPECT_FALSE(plainKeyToggled({key(GLFW_KEY_G)}, typing, GLFW_KEY_G));
}

TEST(ViewInput, KeysTurnZoomAndReset) {
  ViewCamera camera;
  ViewDrag drag;
  auto c = handleViewInput({key(GLFW_KEY_RIGHT), key(GLFW_KEY_RIGHT, 0, GLFW_REPEAT),
                            key(GLFW_KEY_UP), key(GLFW_KEY_EQUAL, GLFW_MOD_SHIFT)},
                           {}, kW, kH, drag, camera);
  EXPECT_TRUE(c.key_edit);
  EXPECT_NEAR(camera.yaw_deg, 10.0f, 1e-4f);
  EXPECT_NEAR(camera.pitch_deg, 5.0f, 1e-4f);
  EXPECT_NEAR(camera.fov_y_deg, 63.0f, 1e-4f);
  handleViewInput({key(GLFW_KEY_MINUS)}, {}, kW, kH, drag, camera);
  EXPECT_NEAR(camera.fov_y_deg, 70.0f, 1e-3f);
  c = handleViewInput({key(GLFW_KEY_R)}, {}, kW, kH, drag, camera);
  EXPECT_TRUE(c.reset_view);
  EXPECT_EQ(camera, ViewCamera{});
}

}  // namespace
}  // namespace relume
