#pragma once
// The Estimate step's overlay (issue 4, "UI"): the radiometry patches drawn over the photograph,
// filled with the colour of what was estimated for them (reflectance, the radiance estimate,
// the fraction the probe saw, or which patches were hidden from it), and the important lights
// outlined with their rank. Pure functions (no ImGui, no GL), so the projection, the clipping
// and the colours are tested headless; DrawEstimateOverlay paints the result into an ImGui draw
// list, under the modelling wireframe.
//
// The view looks from the probe centre, so what the view can see of a patch is what the probe
// saw of it: reflectance and radiance are drawn for patches the probe saw at least in part, far
// ones first so nearer ones cover them; patches facing away from the probe are never drawn.
// Corners are taken to the view frame and the polygon is clipped at the near plane before
// projection (a patch that passes behind the viewer is cut where it leaves the view, as the
// wireframe's edges are, overlay_projection.h).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/tonemap.h"
#include "reconstruct/probe/view_camera.h"
#include "reconstruct/radiometry/important_lights.h"
#include "reconstruct/radiometry/patches.h"
#include "reconstruct/radiometry/reflectance.h"
#include "ui/overlay_shape.h"

struct ImDrawList;

namespace relume {

enum class EstimateOverlayMode { kOff, kReflectance, kRadiance, kVisibility, kHidden };
inline constexpr int kEstimateOverlayModeCount = 5;
/// "off", "reflectance", "radiance", "visibility", "hidden patches".
const char* estimateOverlayModeName(EstimateOverlayMode mode);

struct EstimateOverlayOptions {
  EstimateOverlayMode mode = EstimateOverlayMode::kReflectance;
  float opacity = 0.7f;  // of the fills, 0..1
  /// Reflectance mode: each patch's material's reflectance instead of the patch's own B/E.
  bool per_material = false;
  bool show_lights = true;
  int highlighted_light = -1;  // index into ImportantLights::lights, -1: none

  bool operator==(const EstimateOverlayOptions&) const = default;
};

/// A convex polygon in window pixels: a quad clipped by one plane has at most 5 corners.
inline constexpr int kMaxOverlayPolygonPoints = 5;
struct OverlayPolygon {
  std::array<glm::vec2, kMaxOverlayPolygonPoints> points{};
  int count = 0;
  uint32_t colour = 0;  // rgba() packed, as ImGui takes it
};

struct OverlayLabel {
  glm::vec2 at{0.0f};  // centre of the text, window pixels
  std::string text;
  uint32_t colour = 0;
  bool highlighted = false;
};

struct EstimateOverlay {
  std::vector<OverlayPolygon> fills;   // drawing order: far to near, then the highlighted light
  std::vector<OverlayShape> outlines;  // the important lights' outlines
  std::vector<OverlayLabel> labels;    // their rank numbers
  int patches_considered = 0;          // front-facing patches of the mode
};

struct EstimateOverlayInput {
  ViewCamera camera;
  int width = 0, height = 0;  // the view, window pixels
  ToneMap tone;               // the view's exposure, for the radiance mode
  ProbePose pose;             // where the probe is in the patches' world frame
  const PatchSet* patches = nullptr;
  const Observation* observation = nullptr;        // per patch; null: nothing drawn
  const ReflectanceResult* reflectance = nullptr;  // per patch and material; null: nothing drawn
  const ImportantLights* lights = nullptr;         // null: no outlines
  EstimateOverlayOptions options;
};

/// The overlay's shapes for one view. Empty for the mode kOff without lights, or when the
/// inputs do not match (sizes differ).
EstimateOverlay buildEstimateOverlay(const EstimateOverlayInput& in);

/// A patch polygon (world corners) in window pixels: clipped at view depth `near` (metres), then
/// projected. count 0 when it lies entirely behind the near plane.
OverlayPolygon projectPatchPolygon(const ViewCamera& camera, int width, int height,
                                   const ProbePose& pose, const Patch& patch, double near = 0.02);

/// The fill colours. A reflectance is shown as an albedo on screen (sRGB of rho, clamped to 1);
/// a radiance tone-mapped like the photograph; a visible fraction on a dark-blue to yellow ramp
/// (viridis). Non-finite or negative inputs show as black (never NaN in a colour).
uint32_t reflectanceColour(const glm::dvec3& reflectance, int alpha = 255);
uint32_t radianceColour(const glm::dvec3& radiance, const ToneMap& tone, int alpha = 255);
uint32_t visibilityColour(double visible_fraction, int alpha = 255);
/// The hidden-patches mode: hidden (filled by hole filling) and emitter patches.
inline constexpr uint32_t kHiddenPatchColour = rgba(235, 60, 205);
inline constexpr uint32_t kEmitterPatchColour = rgba(255, 236, 110);
/// Important lights' outlines: strong orange, the highlighted one white.
inline constexpr uint32_t kLightOutlineColour = rgba(255, 128, 0);
inline constexpr uint32_t kLightHighlightColour = rgba(255, 255, 255);

/// Paints the overlay into `list` (the background list: over the photograph, under the
/// wireframe and the panels); returns the number of polygons drawn.
int DrawEstimateOverlay(ImDrawList* list, const EstimateOverlay& overlay);

}  // namespace relume
