#include "reconstruct/probe/latlong.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace relume::latlong {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

glm::vec3 directionFromUv(glm::vec2 uv) {
  const double phi = 2.0 * kPi * (static_cast<double>(uv.x) - 0.5);
  const double theta = kPi * (0.5 - static_cast<double>(uv.y));
  const double c = std::cos(theta);
  return glm::vec3(static_cast<float>(c * std::sin(phi)), static_cast<float>(c * std::cos(phi)),
                   static_cast<float>(std::sin(theta)));
}

glm::vec2 uvFromDirection(glm::vec3 dir) {
  const double x = dir.x, y = dir.y, z = dir.z;
  const double horizontal = std::hypot(x, y);
  // atan2 rather than asin: exact at the poles and for non-unit input.
  const double theta = std::atan2(z, horizontal);
  double u = 0.5;
  if (horizontal > 0.0) {
    u = std::atan2(x, y) / (2.0 * kPi) + 0.5;
    if (u >= 1.0) u -= 1.0;
    if (u < 0.0) u += 1.0;
  }
  const double v = 0.5 - theta / kPi;
  // A u just below 1 in double can round up to 1.0f; 1 is the same column as 0, and callers
  // rely on u < 1.
  float u_float = static_cast<float>(u);
  if (u_float >= 1.0f) u_float = 0.0f;
  return glm::vec2(u_float, static_cast<float>(v));
}

glm::vec3 directionFromPixel(int x, int y, int width, int height) {
  return directionFromUv(
      glm::vec2((x + 0.5f) / static_cast<float>(width), (y + 0.5f) / static_cast<float>(height)));
}

glm::vec2 pixelFromDirection(glm::vec3 dir, int width, int height) {
  const glm::vec2 uv = uvFromDirection(dir);
  return glm::vec2(uv.x * static_cast<float>(width), uv.y * static_cast<float>(height));
}

double pixelSolidAngle(int y, int width, int height) {
  // Exact: integral of cos(theta) over the row's latitude band times the column's longitude.
  const double theta_top = kPi * (0.5 - static_cast<double>(y) / height);
  const double theta_bottom = kPi * (0.5 - static_cast<double>(y + 1) / height);
  return (2.0 * kPi / width) * (std::sin(theta_top) - std::sin(theta_bottom));
}

}  // namespace relume::latlong
