#pragma once
// The magnifier loupe of the modelling mode: a small picture beside the cursor showing the
// panorama magnified around the pick direction, with a crosshair at exactly the direction
// ViewCamera::rayDirection gives for the cursor (what a pick there records). The picture is
// rendered by render/zoom_view.h (ui/ makes no GL calls) and drawn into ImGui's foreground draw
// list, so it takes no input, no focus and never hides the cursor.
//
// How to call it (ui/viewer.cpp):
//   LoupeSettings loupe_settings;  // with the window's other settings (a plain struct)
//   LoupeState loupe;              // after the GL context, destroyed before it (a texture)
//   // every frame, between ImGui::NewFrame() and ImGui::Render():
//   if (<loupe key pressed> && !capture.text_input) toggleLoupe(loupe_settings);
//   if (<modelling mode> && <cursor over the view, not over a panel>) {
//     DrawLoupe(*renderer, view /* the PanoramaView the window draws */, cursor /* window px */,
//               {win.x, win.y} /* the size picks use with rayDirection */, loupe_settings, loupe,
//               [&](ImDrawList* list, const ViewCamera& camera, glm::ivec2 size) {
//                 OverlayInput in = ...;  // as for the main view, but with this camera and size
//                 in.camera = camera; in.width = size.x; in.height = size.y;
//                 in.cursor_known = false;  // the loupe draws its own crosshair
//                 DrawModellingOverlay(list, in);
//               });
//   }
//   // in a panel: DrawLoupeSettings(loupe_settings);  wheel with a modifier: stepLoupeZoom.
// The overlay callback is optional; the lines and circles it draws in the magnified camera's
// pixels are mapped onto the picture (turned and clipped with it; text is not). Window and
// framebuffer pixels are assumed equal (on a HiDPI screen the picture is upsampled).
#include <functional>

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "render/panorama_renderer.h"
#include "render/zoom_view.h"

struct ImDrawList;

namespace relume {

inline constexpr float kMinLoupeZoom = 2.0f, kMaxLoupeZoom = 16.0f;

struct LoupeSettings {
  bool enabled = false;  // shown (the key the viewer binds toggles this)
  /// Magnification: picture pixels per view pixel at the cursor, [kMinLoupeZoom, kMaxLoupeZoom].
  float zoom = 4.0f;
  int size_px = 192;  // side of the square picture in window pixels, [64, 512]
  /// true: the picture is turned (and sheared) like the view around the cursor, so moving the
  /// mouse moves the picture the same way; false: upright, the room's verticals vertical.
  bool follow_view = true;

  bool operator==(const LoupeSettings&) const = default;
  /// The fields are in their ranges.
  bool check() const;
};

/// Shows or hides the loupe.
void toggleLoupe(LoupeSettings& settings);
/// The zoom `steps` powers of two up (or down), clamped to [kMinLoupeZoom, kMaxLoupeZoom].
float stepLoupeZoom(float zoom, int steps);

/// Where the loupe goes and how its picture maps to the magnified image: pure math, no GL.
struct LoupeLayout {
  ZoomFrame frame;              // the magnified camera, its image size and the pick in it
  glm::vec2 picture_min{0.0f};  // top-left of the picture, window pixels
  float side = 0.0f;            // side of the picture, window pixels
  glm::vec2 crosshair{0.0f};    // the picture's centre: shows frame.pick_px, the pick
  /// Magnified-image pixel offset (from pick_px) per window pixel offset (from crosshair).
  glm::mat2 image_from_screen{1.0f};
  float label_height = 0.0f;  // room below the picture for the zoom/direction line
};

/// The loupe for a cursor at `cursor_px` in a `viewport_px` view drawn with `main`: the picture
/// beside the cursor (below right, else flipped to the left/above, kept inside the viewport),
/// the magnified image large enough to cover the picture however it is turned.
LoupeLayout layoutLoupe(const ViewCamera& main, glm::vec2 cursor_px, glm::ivec2 viewport_px,
                        const LoupeSettings& settings, float label_height = 0.0f);

/// Top-left of a `size` box placed `gap` pixels below right of the cursor, on the other side
/// where it would leave the viewport, then clamped into it.
glm::vec2 loupeBoxPosition(glm::vec2 cursor_px, glm::vec2 size, glm::ivec2 viewport_px, float gap);

/// Magnified-image pixel shown at window pixel `screen`, and back.
glm::vec2 loupeImageFromScreen(const LoupeLayout& layout, glm::vec2 screen);
glm::vec2 loupeScreenFromImage(const LoupeLayout& layout, glm::vec2 image);
/// Window pixel at which the picture shows a probe-frame direction; false when it is behind the
/// magnified camera.
bool loupeScreenFromDirection(const LoupeLayout& layout, glm::vec3 dir_in_probe, glm::vec2* screen);

/// The loupe's GL resources and what it showed last.
struct LoupeState {
  ZoomView view;       // owns the texture (needs the GL context when destroyed)
  bool shown = false;  // drawn this frame
  LoupeLayout layout;  // valid when shown
};

/// Draws extra overlays into the loupe, in the pixels of `camera` on a `size` image (as for the
/// main view); they are mapped onto the picture.
using LoupeOverlay =
    std::function<void(ImDrawList* list, const ViewCamera& camera, glm::ivec2 size)>;

/// Renders and draws the loupe when settings.enabled and the renderer has a panorama; sets
/// state.shown. `view` is the main view (its camera and tone curve).
void DrawLoupe(const PanoramaRenderer& renderer, const PanoramaView& view, glm::vec2 cursor_px,
               glm::ivec2 viewport_px, const LoupeSettings& settings, LoupeState& state,
               const LoupeOverlay& overlay = {});

/// The loupe's controls (show, zoom 2x-16x, size, follow the view) for a panel; true on a change.
bool DrawLoupeSettings(LoupeSettings& settings);

}  // namespace relume
