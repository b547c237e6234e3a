#pragma once
// How mouse and keyboard input turn and zoom the panorama view: pure functions on ViewCamera, so
// the feel is tested without a window.
#include <glm/vec2.hpp>

#include "reconstruct/probe/view_camera.h"

namespace relume {

/// Grab-the-picture drag: the camera that keeps the scene point seen at `start_pixel` by
/// `start` under `current_pixel` (dragging right turns the view left). Exact in both yaw and
/// pitch; pitch is clamped to [-89.9, 89.9] degrees. Pixels are window pixels (y down) of a
/// width x height view.
ViewCamera dragCamera(const ViewCamera& start, glm::vec2 start_pixel, glm::vec2 current_pixel,
                      int width, int height);

/// Zooms by `steps` scroll steps (positive: zoom in), 10% of the field of view per step, clamped
/// to [kMinFovDeg, kMaxFovDeg].
ViewCamera zoomCamera(const ViewCamera& camera, float steps);

/// Turns by whole key presses: `right` and `up` in steps of 5 degrees at the default 70 degree
/// field of view, scaled with the field of view so a step moves the picture the same fraction.
ViewCamera turnCamera(const ViewCamera& camera, float right_steps, float up_steps);

/// Yaw in (-180, 180], pitch clamped to [-89.9, 89.9], fov clamped to the viewer's range.
ViewCamera normalizedCamera(ViewCamera camera);

}  // namespace relume
