#include "ui/view/view_controls.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "ui/viewer_settings.h"

namespace relume {

ViewCamera normalizedCamera(ViewCamera camera) {
  camera.yaw_deg = std::remainder(camera.yaw_deg, 360.0f);
  if (camera.yaw_deg <= -180.0f) camera.yaw_deg += 360.0f;
  camera.pitch_deg = std::clamp(camera.pitch_deg, -89.9f, 89.9f);
  camera.fov_y_deg = std::clamp(camera.fov_y_deg, kMinFovDeg, kMaxFovDeg);
  return camera;
}

ViewCamera dragCamera(const ViewCamera& start, glm::vec2 start_pixel, glm::vec2 current_pixel,
                      int width, int height) {
  // The probe-frame direction grabbed at the start must come out of the ray through the current
  // pixel. With view ray v = (x, y, z) (z < 0 forward) and camera pitch t, the ray's probe z is
  // v.y cos t - v.z sin t (view_camera.cpp's axes): solve that for t, then the yaw is the
  // difference of the two azimuths.
  const glm::vec3 grabbed = start.rayDirection(start_pixel, width, height);
  const float f = start.focalPixels(height);
  const glm::vec3 v = glm::normalize(
      glm::vec3(current_pixel.x - 0.5f * width, 0.5f * height - current_pixel.y, -f));
  const float a = v.y, b = -v.z;
  const float r = std::sqrt(a * a + b * b);
  const float s = std::clamp(grabbed.z / r, -1.0f, 1.0f);
  const float pitch =
      std::clamp(std::asin(s) - std::atan2(a, b), glm::radians(-89.9f), glm::radians(89.9f));
  const float h = b * std::cos(pitch) - v.y * std::sin(pitch);
  const float yaw = std::atan2(grabbed.x, grabbed.y) - std::atan2(v.x, h);
  ViewCamera out = start;
  out.yaw_deg = glm::degrees(yaw);
  out.pitch_deg = glm::degrees(pitch);
  return normalizedCamera(out);
}

ViewCamera zoomCamera(const ViewCamera& camera, float steps) {
  ViewCamera out = camera;
  out.fov_y_deg = camera.fov_y_deg * std::pow(0.9f, steps);
  return normalizedCamera(out);
}

ViewCamera turnCamera(const ViewCamera& camera, float right_steps, float up_steps) {
  const float step_deg = 5.0f * camera.fov_y_deg / 70.0f;
  ViewCamera out = camera;
  out.yaw_deg += right_steps * step_deg;
  out.pitch_deg += up_steps * step_deg;
  return normalizedCamera(out);
}

}  // namespace relume
