#pragma once
// The perspective view from the probe centre used by the panorama viewer, the modelling mode and
// the CPU reference renderer. The GL shader (render/panorama_renderer.cpp) implements exactly
// this math; tests compare the two.
//
// View frame: +X right, +Y up, -Z forward (OpenGL camera). yaw turns about the probe's +Z axis,
// 0 looks along the probe's +Y (the panorama centre), positive yaw turns right (towards +X);
// pitch tilts up (positive) or down, clamped to [-89.9, 89.9] degrees; fov is vertical.
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/image.h"

namespace relume {

struct ViewCamera {
  float yaw_deg = 0.0f;
  float pitch_deg = 0.0f;
  float fov_y_deg = 70.0f;  // vertical field of view, clamped to [1, 170]

  bool operator==(const ViewCamera&) const = default;

  /// Rotation taking view-frame vectors to probe-frame vectors.
  glm::mat3 probeFromView() const;
  /// Unit direction (probe frame) through continuous pixel coordinates (x right, y down, pixel
  /// centre at +0.5) of a width x height image.
  glm::vec3 rayDirection(glm::vec2 pixel, int width, int height) const;
  /// Pixel coordinates of a probe-frame direction; false when behind the camera.
  bool project(glm::vec3 dir_in_probe, int width, int height, glm::vec2* pixel) const;
  /// Focal length in pixels for an image `height` pixels tall.
  float focalPixels(int height) const;
};

/// CPU reference of the GL panorama view (render/panorama_renderer.h, tone mapping off): the
/// same rays through pixel centres, each `samples_per_axis`^2 stratified sub-pixel rays sampled
/// bilinearly from the finest level of the lat-long map.
Image renderViewCpu(const Image& latlong, const ViewCamera& camera, int width, int height,
                    int samples_per_axis = 1);

}  // namespace relume
