#include "reconstruct/probe/view_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "reconstruct/base/result.h"

namespace relume {

glm::mat3 ViewCamera::probeFromView() const {
  const float yaw = glm::radians(yaw_deg);
  const float pitch = glm::radians(std::clamp(pitch_deg, -89.9f, 89.9f));
  // Forward in the probe frame: yaw about +Z from +Y towards +X, then pitch up.
  const glm::vec3 forward(std::sin(yaw) * std::cos(pitch), std::cos(yaw) * std::cos(pitch),
                          std::sin(pitch));
  const glm::vec3 right(std::cos(yaw), -std::sin(yaw), 0.0f);
  const glm::vec3 up = glm::cross(right, forward);
  // Columns are the view axes expressed in the probe frame: X = right, Y = up, Z = -forward.
  return glm::mat3(right, up, -forward);
}

float ViewCamera::focalPixels(int height) const {
  const float fov = glm::radians(std::clamp(fov_y_deg, 1.0f, 170.0f));
  return 0.5f * static_cast<float>(height) / std::tan(0.5f * fov);
}

glm::vec3 ViewCamera::rayDirection(glm::vec2 pixel, int width, int height) const {
  const float f = focalPixels(height);
  const glm::vec3 dir_in_view(pixel.x - 0.5f * width, 0.5f * height - pixel.y, -f);
  return glm::normalize(probeFromView() * dir_in_view);
}

bool ViewCamera::project(glm::vec3 dir_in_probe, int width, int height, glm::vec2* pixel) const {
  const glm::vec3 d = glm::transpose(probeFromView()) * dir_in_probe;
  if (d.z >= -1e-6f * glm::length(d)) return false;
  const float f = focalPixels(height);
  *pixel = glm::vec2(0.5f * width + f * d.x / -d.z, 0.5f * height - f * d.y / -d.z);
  return true;
}

}  // namespace relume

#include "reconstruct/probe/latlong.h"

namespace relume {

Image renderViewCpu(const Image& latlong, const ViewCamera& camera, int width, int height,
                    int samples_per_axis) {
  RELUME_REQUIRE(!latlong.empty(), "empty lat-long map");
  RELUME_REQUIRE(width > 0 && height > 0 && samples_per_axis > 0, "bad view size");
  Image out(width, height);
  const float step = 1.0f / static_cast<float>(samples_per_axis);
  const float weight = step * step;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      glm::vec3 sum(0.0f);
      for (int sy = 0; sy < samples_per_axis; ++sy) {
        for (int sx = 0; sx < samples_per_axis; ++sx) {
          const glm::vec2 pixel(x + (sx + 0.5f) * step, y + (sy + 0.5f) * step);
          const glm::vec3 dir = camera.rayDirection(pixel, width, height);
          const glm::vec2 p = latlong::pixelFromDirection(dir, latlong.width, latlong.height);
          sum += sampleBilinear(latlong, p.x, p.y, /*wrap_x=*/true);
        }
      }
      out.at(x, y) = sum * weight;
    }
  }
  return out;
}

}  // namespace relume
