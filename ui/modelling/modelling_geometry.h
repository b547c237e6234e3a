#pragma once
// The solved room as the modelling tools see it: the wireframe edges of each primitive (world
// metres) and the first surface a ray from the probe centre meets (which support a click lands
// on, which primitive it selects). Pure math on a RoomSolution; no ImGui.
#include <optional>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/model/room_model.h"
#include "reconstruct/model/room_solve.h"

namespace relume {

using Edge3 = std::pair<glm::dvec3, glm::dvec3>;

/// The wireframe of a solved primitive in world metres: a box's 12 edges, a rectangle's or a
/// wall's 4; the floor and ceiling as the outline of the walls' extent at their height (nothing
/// when the room has no walls).
std::vector<Edge3> primitiveEdges(const RoomSolution& solution, const SolvedPrimitive& primitive);

/// The corners of an axis-aligned rectangle given by two opposite corners in a plane of constant
/// `flat_axis` coordinate, in the labelling of room_model.h (0 = a, 1 = b, 2 = (u_a, v_b),
/// 3 = (u_b, v_a)) where (u, v) are the plane's in-plane axes.
std::vector<glm::dvec3> rectangleCorners(const glm::dvec3& a, const glm::dvec3& b, int flat_axis);

/// The in-plane axes (u, v) of a support: floor/ceiling/box top (x, y); a wall on axis X (y, z);
/// on axis Y (x, z). Returns the flat axis (the plane's normal axis).
int supportFlatAxis(const RoomSolution& solution, const SupportRef& support);

struct SurfaceHit {
  double distance = 0.0;  // metres from the probe centre
  glm::dvec3 point{0.0};  // world metres
  int primitive_id = -1;  // -1: the floor plane without a floor primitive
  PrimitiveKind kind = PrimitiveKind::kFloor;
  /// The support a rectangle or box could be placed on at this point; unset for a box's side or
  /// a rectangle.
  std::optional<SupportRef> support;
};

/// The first surface of the solved room along the ray from the probe centre in direction
/// `dir_in_probe`: the floor plane (always), the ceiling, walls (within their extent), boxes
/// (any face) and, when `rectangles`, rectangles (which lie on their support and win a tie with
/// it). Nothing when the ray meets nothing.
std::optional<SurfaceHit> firstSurfaceHit(const RoomSolution& solution,
                                          const glm::dvec3& dir_in_probe, bool rectangles = true);

/// The solved primitive with `id`, or null.
const SolvedPrimitive* solvedPrimitive(const RoomSolution& solution, int id);

}  // namespace relume
