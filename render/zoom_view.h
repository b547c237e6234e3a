#pragma once
// A magnified view of the panorama around one direction (the modelling mode's loupe): the camera
// math (zoomFrameAt, no GL) and a pass that renders it into an owned, reusable render target
// (ZoomView). The magnified camera is a roll-free look-at (ViewCamera has no roll) centred on
// exactly the direction ViewCamera::rayDirection gives for the cursor, so what lies under the
// loupe's crosshair is what a pick there records.
//
// Poles: ViewCamera clamps pitch to +-89.9 degrees, so a direction within 0.1 degree of the
// zenith or nadir cannot be the camera's centre. The camera then looks at the same azimuth at
// +-89.9 degrees (or, exactly at a pole, along the main view's yaw) and the pick lies up to 0.1
// degree from the image centre, straight up (zenith) or down (nadir) in the image: ZoomFrame
// reports that offset (centre_error_deg) and the exact pixel of the pick (pick_px), which is where
// the loupe draws its crosshair.
#include <cstdint>
#include <memory>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/probe/view_camera.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"

namespace relume {

/// The roll-free camera looking along `dir_in_probe` (need not be unit; non-zero) with the given
/// vertical field of view. Exactly at a pole, where the azimuth is undefined, the yaw is
/// `pole_yaw_deg`. `centre_error_deg` (optional) receives the angle between the camera's forward
/// and the direction: 0 up to rounding except within 0.1 degree of a pole.
ViewCamera lookAtCamera(glm::vec3 dir_in_probe, float fov_y_deg, float pole_yaw_deg,
                        float* centre_error_deg = nullptr);

/// A magnified view around the pick under a cursor.
struct ZoomFrame {
  ViewCamera camera;              // centred on pick_dir (see lookAtCamera)
  int size_px = 0;                // the magnified image is size_px x size_px (see zoomFrameAt)
  glm::vec3 pick_dir{0, 1, 0};    // main.rayDirection(cursor, viewport): what a pick records
  glm::vec2 pick_px{0, 0};        // pick_dir's continuous pixel in the magnified image (y down)
  float centre_error_deg = 0.0f;  // angle between the image centre and pick_dir (poles only)
  /// Magnification achieved: magnified-image pixels per main-view pixel at the cursor. Equal to
  /// the requested zoom unless the image would have to exceed kMaxZoomImagePx.
  float zoom = 1.0f;
  /// The magnified image shows the scene around the cursor turned by roll_deg (clockwise on
  /// screen) relative to the main view: a roll-free camera centred away from the main view's
  /// centre, or near a pole, is rolled relative to it. The rotation closest to the Jacobian.
  float roll_deg = 0.0f;
  /// Magnified-image pixel offset per main-view pixel offset at the cursor (x right, y down),
  /// column-major: d(pick_px)/d(cursor). Its rotation part is roll_deg, its scale about zoom.
  glm::vec2 jacobian_x{1, 0}, jacobian_y{0, 1};
};

/// The largest image zoomFrameAt enlarges a magnified view to (see there).
inline constexpr int kMaxZoomImagePx = 2048;

/// The magnified view of `main` (drawn in a viewport_px-sized image) around the cursor, zoom times
/// larger than the main view there (pixels per pixel, mean of the horizontal and vertical
/// scales). The image is at least min_size_px square, larger where ViewCamera's narrowest field of
/// view (1 degree) needs more pixels for that magnification (a narrow main view at a high zoom),
/// up to kMaxZoomImagePx, beyond which the zoom achieved is lower. Throws PreconditionError for a
/// non-positive size or a zoom below 1.
ZoomFrame zoomFrameAt(const ViewCamera& main, glm::vec2 cursor_px, glm::ivec2 viewport_px,
                      float zoom, int min_size_px);

/// Renders views into an owned render target that is reused from frame to frame (recreated only
/// when the size changes), for display as a texture (ImGui::Image). Needs a current GL context
/// for render() and for its destruction.
class ZoomView {
 public:
  /// kRgba8 for display (tone-mapped views); kRgba32F for measurement.
  explicit ZoomView(ColorFormat format = ColorFormat::kRgba8);
  ~ZoomView();
  ZoomView(const ZoomView&) = delete;
  ZoomView& operator=(const ZoomView&) = delete;

  /// Draws `view` at width x height into the target and returns its GL colour texture (row 0 at
  /// the bottom, as GL stores it; bilinear filtering, clamped at the edges). Restores the draw
  /// framebuffer and viewport it found, so it may run in the middle of building a UI frame.
  /// Needs renderer.hasEnvironment().
  uint32_t render(const PanoramaRenderer& renderer, const PanoramaView& view, int width,
                  int height);
  /// The target last rendered into (nullptr before the first render).
  const RenderTarget* target() const { return target_.get(); }

 private:
  ColorFormat format_;
  std::unique_ptr<RenderTarget> target_;
};

}  // namespace relume
