#include "render/zoom_view.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "reconstruct/base/result.h"

namespace relume {
namespace {

// ViewCamera's limits (reconstruct/probe/view_camera.cpp).
constexpr float kMaxPitchDeg = 89.9f;
constexpr float kMinFovDeg = 1.0f, kMaxFovDeg = 170.0f;

// The angle between two directions; atan2 keeps precision for the tiny angles of one pixel of a
// magnified view, where acos of a dot product near 1 does not.
double angleBetween(glm::vec3 a, glm::vec3 b) {
  const glm::dvec3 da(a), db(b);
  return std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db));
}

}  // namespace

ViewCamera lookAtCamera(glm::vec3 dir_in_probe, float fov_y_deg, float pole_yaw_deg,
                        float* centre_error_deg) {
  const float length = glm::length(dir_in_probe);
  RELUME_REQUIRE(std::isfinite(length) && length > 0.0f, "the centre direction must be non-zero");
  const glm::dvec3 d = glm::dvec3(dir_in_probe) / static_cast<double>(length);
  const double horizontal = std::hypot(d.x, d.y);
  ViewCamera camera;
  // Forward is (sin yaw cos pitch, cos yaw cos pitch, sin pitch) (ViewCamera::probeFromView).
  camera.yaw_deg =
      horizontal > 0.0 ? static_cast<float>(glm::degrees(std::atan2(d.x, d.y))) : pole_yaw_deg;
  camera.pitch_deg = std::clamp(static_cast<float>(glm::degrees(std::atan2(d.z, horizontal))),
                                -kMaxPitchDeg, kMaxPitchDeg);
  camera.fov_y_deg = fov_y_deg;
  if (centre_error_deg) {
    const glm::vec3 forward = -camera.probeFromView()[2];
    *centre_error_deg = static_cast<float>(glm::degrees(angleBetween(forward, glm::vec3(d))));
  }
  return camera;
}

ZoomFrame zoomFrameAt(const ViewCamera& main, glm::vec2 cursor_px, glm::ivec2 viewport_px,
                      float zoom, int min_size_px) {
  RELUME_REQUIRE(viewport_px.x > 0 && viewport_px.y > 0,
                 "viewport " + std::to_string(viewport_px.x) + "x" + std::to_string(viewport_px.y));
  RELUME_REQUIRE(min_size_px > 0, "zoomed image size " + std::to_string(min_size_px));
  RELUME_REQUIRE(std::isfinite(zoom) && zoom >= 1.0f, "zoom " + std::to_string(zoom));
  const int w = viewport_px.x, h = viewport_px.y;
  auto ray = [&](glm::vec2 p) { return main.rayDirection(p, w, h); };

  ZoomFrame frame;
  frame.pick_dir = ray(cursor_px);

  // The main view's angle per pixel at the cursor (perspective makes it smaller away from the
  // view centre), the mean of the horizontal and vertical steps: the magnified image's pixel
  // at its centre subtends 1/zoom of it, so its focal length is zoom / angle.
  const glm::vec2 dx(1.0f, 0.0f), dy(0.0f, 1.0f);
  const double angle_per_pixel = 0.25 * (angleBetween(ray(cursor_px - dx), ray(cursor_px + dx)) +
                                         angleBetween(ray(cursor_px - dy), ray(cursor_px + dy)));
  const double focal = zoom / angle_per_pixel;
  // A field of view below ViewCamera's 1 degree needs a larger image for the same focal length.
  const double min_fov_size = 2.0 * focal * std::tan(0.5 * glm::radians(double{kMinFovDeg}));
  const int size_px =
      std::max(min_size_px, std::min(kMaxZoomImagePx, static_cast<int>(std::ceil(min_fov_size))));
  frame.size_px = size_px;
  const float fov =
      std::clamp(static_cast<float>(glm::degrees(2.0 * std::atan(0.5 * size_px / focal))),
                 kMinFovDeg, kMaxFovDeg);
  frame.camera = lookAtCamera(frame.pick_dir, fov, main.yaw_deg, &frame.centre_error_deg);

  // Where the pick and its neighbours land in the magnified image. Within 0.1 degree of a pole
  // the pick is off the centre by at most 0.1 degree, far in front of the camera, so these
  // projections always succeed.
  auto project = [&](glm::vec3 d) {
    glm::vec2 p(0.5f * size_px);
    const bool in_front = frame.camera.project(d, size_px, size_px, &p);
    RELUME_ASSERT(in_front);
    (void)in_front;
    return p;
  };
  frame.pick_px = project(frame.pick_dir);
  // Central differences over +-1 main-view pixel: the mapping is smooth at that scale.
  frame.jacobian_x = 0.5f * (project(ray(cursor_px + dx)) - project(ray(cursor_px - dx)));
  frame.jacobian_y = 0.5f * (project(ray(cursor_px + dy)) - project(ray(cursor_px - dy)));
  frame.zoom = 0.5f * (glm::length(frame.jacobian_x) + glm::length(frame.jacobian_y));
  // The rotation closest to the Jacobian [a b; c d] (columns jacobian_x, jacobian_y) turns by
  // atan2(c - b, a + d); with y down a positive angle is clockwise on screen.
  frame.roll_deg = static_cast<float>(glm::degrees(std::atan2(
      frame.jacobian_x.y - frame.jacobian_y.x, frame.jacobian_x.x + frame.jacobian_y.y)));
  return frame;
}

ZoomView::ZoomView(ColorFormat format) : format_(format) {}

ZoomView::~ZoomView() = default;

uint32_t ZoomView::render(const PanoramaRenderer& renderer, const PanoramaView& view, int width,
                          int height) {
  RELUME_REQUIRE(width > 0 && height > 0,
                 "zoomed view size " + std::to_string(width) + "x" + std::to_string(height));
  if (!target_ || target_->width() != width || target_->height() != height) {
    target_.reset();
    target_ = std::make_unique<RenderTarget>(width, height, format_);
    // Bilinear: the loupe may be shown turned (ZoomFrame::roll_deg), which resamples it.
    glTextureParameteri(target_->colorTexture(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(target_->colorTexture(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  }
  GLint previous_framebuffer = 0, previous_viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  glGetIntegerv(GL_VIEWPORT, previous_viewport);
  target_->bind();
  renderer.draw(view, width, height);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
  glViewport(previous_viewport[0], previous_viewport[1], previous_viewport[2],
             previous_viewport[3]);
  return target_->colorTexture();
}

}  // namespace relume
