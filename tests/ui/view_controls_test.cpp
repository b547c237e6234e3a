#include "ui/view/view_controls.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "ui/viewer_settings.h"

namespace relume {
namespace {

constexpr int kW = 1280, kH = 720;

// The grab property: the direction under the cursor at the start of the drag is under the
// cursor at its end. Tolerance 1e-4 in the unit direction (about 0.07 px at this size).
TEST(DragCamera, KeepsTheGrabbedPointUnderTheCursor) {
  const ViewCamera starts[] = {
      {0.0f, 0.0f, 70.0f}, {35.0f, 20.0f, 50.0f}, {-120.0f, -40.0f, 100.0f}};
  const glm::vec2 from[] = {{640, 360}, {200, 500}, {1000, 100}};
  const glm::vec2 to[] = {{840, 360}, {260, 420}, {900, 180}};
  for (const ViewCamera& start : starts) {
    for (int i = 0; i < 3; ++i) {
      const glm::vec3 grabbed = start.rayDirection(from[i], kW, kH);
      const ViewCamera moved = dragCamera(start, from[i], to[i], kW, kH);
      const glm::vec3 seen = moved.rayDirection(to[i], kW, kH);
      EXPECT_LT(glm::length(seen - grabbed), 1e-4f)
          << "start yaw " << start.yaw_deg << " pitch " << start.pitch_deg << " drag " << i;
      EXPECT_EQ(moved.fov_y_deg, start.fov_y_deg);
    }
  }
}

TEST(DragCamera, DraggingRightTurnsTheViewLeft) {
  const ViewCamera start;
  const ViewCamera moved = dragCamera(start, {540, 360}, {740, 360}, kW, kH);
  EXPECT_LT(moved.yaw_deg, -10.0f);
  EXPECT_NEAR(moved.pitch_deg, 0.0f, 1e-4f);
  // Dragging down tilts the view up.
  const ViewCamera tilted = dragCamera(start, {640, 300}, {640, 420}, kW, kH);
  EXPECT_GT(tilted.pitch_deg, 5.0f);
  EXPECT_NEAR(tilted.yaw_deg, 0.0f, 1e-4f);
}

TEST(DragCamera, NoMovementIsNoChange) {
  const ViewCamera start{12.0f, -8.0f, 60.0f};
  const ViewCamera same = dragCamera(start, {300, 200}, {300, 200}, kW, kH);
  EXPECT_NEAR(same.yaw_deg, start.yaw_deg, 1e-3f);
  EXPECT_NEAR(same.pitch_deg, start.pitch_deg, 1e-3f);
}

TEST(DragCamera, PitchStaysClamped) {
  const ViewCamera moved =
      dragCamera(ViewCamera{0.0f, 80.0f, 70.0f}, {640, 100}, {640, 719}, kW, kH);
  EXPECT_LE(moved.pitch_deg, 89.9f);
}

TEST(ZoomCamera, StepsAndClamps) {
  const ViewCamera start;
  EXPECT_NEAR(zoomCamera(start, 1.0f).fov_y_deg, 63.0f, 1e-4f);
  EXPECT_NEAR(zoomCamera(start, -1.0f).fov_y_deg, 70.0f / 0.9f, 1e-3f);
  EXPECT_EQ(zoomCamera(start, 100.0f).fov_y_deg, kMinFovDeg);
  EXPECT_EQ(zoomCamera(start, -100.0f).fov_y_deg, kMaxFovDeg);
}

TEST(TurnCamera, FiveDegreeStepsAndWrap) {
  const ViewCamera start;
  EXPECT_NEAR(turnCamera(start, 1.0f, 0.0f).yaw_deg, 5.0f, 1e-5f);
  EXPECT_NEAR(turnCamera(start, 0.0f, -2.0f).pitch_deg, -10.0f, 1e-5f);
  const ViewCamera wrapped = turnCamera(ViewCamera{178.0f, 0.0f, 70.0f}, 1.0f, 0.0f);
  EXPECT_NEAR(wrapped.yaw_deg, -177.0f, 1e-4f);
  EXPECT_NEAR(normalizedCamera(ViewCamera{-180.0f, 0.0f, 70.0f}).yaw_deg, 180.0f, 1e-4f);
}

}  // namespace
}  // namespace relume
