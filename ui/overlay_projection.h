#pragma once
// Projection of 3D edges into the perspective view for the modelling overlays: pure math, no
// ImGui, so the clipping is tested on its own. Points are in the probe frame relative to the
// probe centre (any unit: a direction is the point one unit along it). An edge is clipped at the
// camera's near plane before projection, so an edge that passes behind the viewer is cut where
// it leaves the view instead of wrapping around through infinity, and a straight 3D edge stays a
// straight screen segment (a perspective view maps lines to lines).
#include <optional>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/probe/view_camera.h"

namespace relume {

struct ScreenSegment {
  glm::vec2 a{0.0f}, b{0.0f};  // window pixels, y down
};

/// The part of the 3D edge from `a_in_probe` to `b_in_probe` in front of the near plane (at
/// view depth `near`), projected into a width x height view and clipped to a guard band of
/// `guard` view sizes around the window (keeps coordinates finite and small). Nothing when the
/// edge lies entirely behind the near plane or outside the guard band.
std::optional<ScreenSegment> projectEdge(const ViewCamera& camera, int width, int height,
                                         const glm::dvec3& a_in_probe, const glm::dvec3& b_in_probe,
                                         double near = 1e-3, float guard = 2.0f);

/// A world point (metres) in the probe frame relative to the probe centre:
/// transpose(world_from_probe) * (point - probe_centre).
glm::dvec3 probeFromWorldPoint(const glm::dmat3& world_from_probe,
                               const glm::dvec3& probe_centre_in_world,
                               const glm::dvec3& point_in_world);

/// Distance in pixels from `p` to the segment.
float distanceToSegment(glm::vec2 p, const ScreenSegment& segment);

/// The end of the great-circle extension of a calibration line towards its vanishing direction:
/// +v or -v, whichever the segment from `a` to `b` heads towards (both unit, probe frame).
glm::dvec3 vanishingEnd(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& vanishing);

}  // namespace relume
