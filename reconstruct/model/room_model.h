#pragma once
// The room's primitives as the user placed them (paper section 3.1): each is defined by picks
// (unit directions in the probe frame, DESIGN.md section 2) and by constraints that are part of
// its parameterisation, never approximations:
//
//   floor      the plane z = 0 of the world frame (calibration.h); it has no parameters.
//   ceiling    the plane z = c.
//   wall       an axis-aligned plane x = d (axis X) or y = d (axis Y).
//   rectangle  an axis-aligned rectangle lying in a support plane (floor, ceiling, a wall or a
//              box's top): a door, a window, a picture, a rug.
//   box        an axis-aligned box resting on a support (the floor or another box's top), its
//              sides optionally snapped onto walls.
//
// Picks say which feature of which primitive they see (PickRole); the solve (room_solve.h) turns
// every pick into an angular residual. Corners of rectangles and of a box's base use one labelling
// (kCornerA..kCornerAB below) in the support plane's two in-plane axes (u, v):
//
//   wall on axis X (x = d): u = world y, v = world z      floor / ceiling / box top: u = x, v = y
//   wall on axis Y (y = d): u = world x, v = world z
//
// corner 0 = (u_a, v_a), corner 1 = (u_b, v_b) (the diagonal the user clicked first), corner 2 =
// (u_a, v_b), corner 3 = (u_b, v_a). Any picks and snaps that fix u_a, v_a, u_b, v_b place it:
// two diagonal corners; two front corners of a box snapped to the wall behind it; one corner and a
// top pick above another corner. More picks over-determine it.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/model/calibration.h"

namespace relume {

enum class PrimitiveKind { kFloor, kCeiling, kWall, kRectangle, kBox };
/// "floor", "ceiling", "wall", "rectangle", "box".
const char* primitiveKindName(PrimitiveKind kind);
std::optional<PrimitiveKind> parsePrimitiveKind(const std::string& name);

/// What a pick looks at.
enum class PickRole {
  /// wall: a point on the wall's foot, the line where it meets the floor (the paper's
  /// floor-wall edge). One such pick places the wall; more over-determine it.
  kFloorEdge,
  /// wall: a point on the wall's head, where it meets the ceiling (needs a ceiling primitive).
  kCeilingEdge,
  /// rectangle, box base: corner `corner` (0..3, labelling in the file comment).
  kCorner,
  /// box: the top corner straight above base corner `corner`; fixes the height.
  kTop,
};
/// "floor_edge", "ceiling_edge", "corner", "top".
const char* pickRoleName(PickRole role);
std::optional<PickRole> parsePickRole(const std::string& name);

struct PrimitivePick {
  glm::dvec3 dir{0.0, 1.0, 0.0};  // unit, probe frame
  PickRole role = PickRole::kCorner;
  int corner = 0;  // kCorner, kTop: 0..3

  bool operator==(const PrimitivePick&) const = default;
};

/// The plane a rectangle lies in or a box stands on.
struct SupportRef {
  enum class Kind { kFloor, kCeiling, kWall, kBoxTop };
  Kind kind = Kind::kFloor;
  int primitive_id = -1;  // kWall, kBoxTop: the id of that wall or box

  bool operator==(const SupportRef&) const = default;
};
/// "floor", "ceiling", "wall", "box_top".
const char* supportKindName(SupportRef::Kind kind);
std::optional<SupportRef::Kind> parseSupportKind(const std::string& name);

/// A box side lying flush on a wall: the side of the box nearer that wall (at the initial
/// estimate) takes the wall's offset as its own coordinate. The wall's axis says which side.
struct WallSnap {
  int wall_id = -1;
  bool operator==(const WallSnap&) const = default;
};

struct Primitive {
  int id = 0;  // stable across edits and saves; unique within a project
  PrimitiveKind kind = PrimitiveKind::kFloor;
  std::string name;             // shown in the UI ("door", "bed"); may be empty
  int material = 0;             // index into Project::materials
  Axis wall_axis = Axis::kX;    // kWall: X (plane x = d) or Y (plane y = d)
  SupportRef support;           // kRectangle, kBox
  std::vector<WallSnap> snaps;  // kBox: at most one per wall axis
  std::vector<PrimitivePick> picks;

  bool operator==(const Primitive&) const = default;
};

/// A material group: the faces that share one reflectance in the radiometry (DESIGN.md step 3).
struct MaterialGroup {
  std::string name;
  glm::vec3 display_colour{0.8f, 0.8f, 0.8f};  // wireframe / list colour in the UI, sRGB 0..1

  bool operator==(const MaterialGroup&) const = default;
};

/// The groups a new project starts with: "floor", "ceiling", "walls", "openings" (doors and
/// windows), "furniture".
std::vector<MaterialGroup> defaultMaterialGroups();

/// One user-drawn room edge (paper section 3.1): unit end directions in the probe frame.
struct ModelLine {
  int id = 0;  // stable across edits and saves; unique within a project
  Axis axis = Axis::kX;
  glm::dvec3 a{0.0, 1.0, 0.0};
  glm::dvec3 b{0.0, 1.0, 0.0};

  bool operator==(const ModelLine&) const = default;
  LineSegment segment() const { return {a, b, axis, id}; }
};

/// What a known distance measures.
enum class ScaleKind { kProbeHeight, kFloorToCeiling, kTwoPoints };
const char* scaleKindName(ScaleKind kind);  // "probe_height", "floor_to_ceiling", "two_points"
std::optional<ScaleKind> parseScaleKind(const std::string& name);

/// The one distance the user typed that fixes the model's scale.
struct KnownDistance {
  ScaleKind kind = ScaleKind::kProbeHeight;
  double metres = 1.0;  // > 0
  /// kTwoPoints only: the two floor picks, unit probe-frame directions. Not written otherwise.
  glm::dvec3 pick_a{0.0, 0.0, -1.0};
  glm::dvec3 pick_b{0.0, 0.0, -1.0};

  bool operator==(const KnownDistance&) const = default;
};

/// The modelled room as the solve (room_solve.h) reads it: views of the calibration lines and the
/// primitives (which must outlive it) and the known distance (unset: the probe 1 m above the
/// floor, with a warning).
struct RoomInputs {
  std::span<const ModelLine> lines;
  std::span<const Primitive> primitives;
  std::optional<KnownDistance> scale;
};

}  // namespace relume
