#pragma once
// Placing a virtual object in the photographed room (issue 11, render mode: "an object rests on
// a support (floor, a box top) and stays out of walls"): where the user points (placeObject),
// dragging it along its support (moveOnSupport), and checking an object given directly, as on the
// command line (checkPlacement).
//
// Conventions: world metres, Z up (DESIGN.md section 4). An object is its bounds in its own frame
// (object_mesh.h: the origin is the bottom centre), turned by yaw about +Z and scaled uniformly,
// world_from_object = translate(position) * Rz(yaw) * scale (augmentation.h); its footprint is
// the turned, scaled rectangle of the bounds' x and y. Placement works on those bounds (a sphere
// keeps its bounding cube out of the walls).
//
// The room's faces, by their normal: a support (normal.z > 0.9: the floor, a box top) is what an
// object stands on; a wall (|normal.z| < 0.2: a wall or a box side) is what its footprint keeps
// out of, above the support height and below the object's top; the ceiling (normal.z < -0.9) and
// sloping faces are neither.
//
// The wall rule: while the footprint crosses a wall face, push it along that face's horizontal
// normal until it only touches (of several crossed faces, the one needing the least push, which
// leaves a box by its nearest side and a room corner by both walls in turn); an object that still
// crosses after PlacementOptions::max_pushes does not fit there (it is larger than the room, or
// than the gap it was dropped in). Touching a wall exactly is not crossing it.
//
// Hard numbers (DESIGN.md section 4): a pick at a grazing angle to its support gives a point that
// moves far for a small pick error, so it is refused under min_grazing_deg and its condition is
// reported otherwise (Placement::metres_per_degree); a pick parallel to the floor meets a wall or
// nothing, and says so; a pick from inside a box (or from outside the room) first meets the back
// of a face, and says so.
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"
#include "reconstruct/model/object_mesh.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/radiometry/ray_scene.h"
#include "reconstruct/scene/augmentation.h"

namespace relume {

/// Within this a contact is a contact (metres): a cut, a float or a wall crossing shallower than
/// this is not reported. A tenth of a millimetre: far below what shows in a picture, far above
/// the rounding of a solved room.
inline constexpr double kPlacementToleranceM = 1e-4;

/// An object's bounds in its own frame (object_mesh.h): min.z is 0 for a mesh whose origin is the
/// bottom centre.
struct ObjectBounds {
  glm::dvec3 min{0.0}, max{0.0};
  /// Empty when usable (finite, min <= max on every axis), else what is wrong.
  std::string problem() const;
};
inline ObjectBounds boundsOf(const ObjectMesh& mesh) {
  return {glm::dvec3(mesh.bounds_min), glm::dvec3(mesh.bounds_max)};
}

/// A ray in world metres; the direction need not be unit.
struct PickRay {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};
};

/// One face of the room as placement sees it.
struct PlacementFace {
  enum class Kind { kSupport, kWall, kCeiling, kSloping };
  Kind kind = Kind::kSloping;
  std::vector<glm::dvec3> polygon;  // convex, counter-clockwise seen from its front
  glm::dvec3 normal{0.0};           // unit, from the polygon
  int face = -1;                    // index of the face in the room mesh
  int primitive = -1;               // the primitive it belongs to, -1 for none
  std::string material;             // its material group's name, empty when unknown
};

/// The room prepared once for many picks and drags: its faces, classified, and a ray scene of
/// them (reconstruct/radiometry/ray_scene.h). Read-only after build; queries are thread-safe.
class PlacementScene {
 public:
  /// From a room mesh (modelled or imported). Errors when it has no face or Embree fails.
  static Expected<PlacementScene> build(const RoomMesh& room);

  const std::vector<PlacementFace>& faces() const { return faces_; }
  const RayScene& rays() const { return rays_; }
  /// The lowest support's height (the floor), metres.
  double floorHeight() const { return floor_height_; }
  /// What a face is, for messages: "the floor (face 0, primitive 1, material 'floor')",
  /// "a box top (...)", "a wall or box side (...)", "the ceiling (...)".
  std::string describe(int face) const;

 private:
  std::vector<PlacementFace> faces_;
  RayScene rays_;
  double floor_height_ = 0.0;
};

struct PlacementOptions {
  /// A pick closer than this to parallel with its support is refused (degrees, > 0): 1 degree of
  /// pick error would move the point by more than 57 times its distance.
  double min_grazing_deg = 1.0;
  /// Wall pushes before an object is said not to fit (>= 1).
  int max_pushes = 16;
  bool check() const { return min_grazing_deg > 0.0 && min_grazing_deg < 90.0 && max_pushes >= 1; }
};

/// Where an object went, and how well that is known.
struct Placement {
  glm::dvec3 position_m{0.0};    // the object's origin (PlacedObject::position_m)
  glm::dvec3 pick_point_m{0.0};  // where the pick met the support, before the wall rule
  int support_face = -1;         // the face picked (placeObject); -1 for a drag (moveOnSupport)
  double support_height_m = 0.0;
  /// How far the wall rule moved the object (horizontally, from the pick point) and in how many
  /// pushes.
  double pushed_m = 0.0;
  int pushes = 0;
  /// The share of the footprint with a support at its height under it (sampled on a 9 x 9 grid
  /// that includes the origin): below 1 the object overhangs an edge (warned).
  double support_coverage = 1.0;
  /// The pick's angle to the support plane, and how far the point moves per degree of pick
  /// error (distance / sin(angle), per radian, times pi / 180): the pick's condition.
  double grazing_deg = 90.0;
  double metres_per_degree = 0.0;
  std::vector<std::string> warnings;  // an overhang, a push off the support
};

/// Drops an object where the pick ray first meets a support, then applies the wall rule.
/// Errors (naming what the pick met and how far away): nothing hit; the back of a face first
/// (the pick starts inside a box or outside the room); a wall or the ceiling first; a grazing
/// pick; an object that does not fit. Throws PreconditionError for unusable bounds, a scale
/// that is not > 0 or options that fail check().
Expected<Placement> placeObject(const PlacementScene& scene, const PickRay& pick,
                                const ObjectBounds& bounds, double yaw_deg, double scale,
                                const PlacementOptions& options = {});

/// Drags an object along its support plane (z = support_height_m): the point where the new pick
/// ray meets that plane, whatever lies in front of it, then the wall rule. Errors: a ray that
/// does not go down to the plane, a grazing one, an object that does not fit, and one that would
/// have no support at all under it (dragged off a box top: the caller keeps the last position).
Expected<Placement> moveOnSupport(const PlacementScene& scene, double support_height_m,
                                  const PickRay& pick, const ObjectBounds& bounds, double yaw_deg,
                                  double scale, const PlacementOptions& options = {});

/// A point an object must not enclose: the probe centre, the view camera.
struct NamedPoint {
  std::string name;  // "the probe centre"
  glm::dvec3 point_m{0.0};
};

struct PlacementIssue {
  enum class Kind { kCutsWall, kCutsFloor, kCutsCeiling, kFloats, kNoSupport, kEncloses };
  Kind kind = Kind::kCutsWall;
  double depth_m = 0.0;  // how deep the cut, how high the float; 0 for the others
  std::string message;   // names the object: "object 'ball': cuts 0.050 m into a wall ..."
};

/// What is wrong with an object given directly (command line, a project): it cuts into a wall or
/// box side, the floor or a box top, or the ceiling (by more than kPlacementToleranceM; one issue
/// per primitive, the deepest), floats above the highest support under its footprint, has no
/// support under it at all, or encloses one of `points`. Reported, not refused: an empty list is
/// a clean placement. Throws PreconditionError for unusable bounds or a scale that is not > 0.
std::vector<PlacementIssue> checkPlacement(const PlacementScene& scene, const PlacedObject& object,
                                           const ObjectBounds& bounds,
                                           const std::vector<NamedPoint>& points = {});

}  // namespace relume
