#pragma once
// The global solve of the room (paper section 3.1, refined): from the calibration lines, the
// primitives' picks and one known distance, every parameter at once.
//
// Unknowns: the rotation world_from_probe (3, a local rotation vector about calibrate()'s
// estimate), the ceiling height, each wall's offset, each rectangle's (u_a, v_a, u_b, v_b) and
// each box's (u_a, v_a, u_b, v_b, height), shared where a constraint ties them (a snapped box side
// is its wall's offset, a box on a box stands at its top, a rectangle on a wall lies at the wall's
// offset). A box or rectangle needs no particular corners: each corner pick fixes its corner's u
// and v (room_model.h), a box's top pick above a corner of which one base coordinate is known
// fixes the other (the top corner lies on that face), and a box's snap fixes one side on that
// axis, the one nearer the wall when picks fix both, otherwise the one no pick fixes (so a box
// against a wall is placed from its front corners, one in a room's corner from one corner and a
// top pick). The solve runs in model units with the probe centre 1 unit above the floor, which
// fixes the gauge: angular residuals do not change when the whole room is scaled about the floor
// point below the probe. The known distance then gives metres per unit (for two_points, the two
// floor points are unknowns too, so their picks' noise reaches the scale's uncertainty).
//
// Residuals, all angles (radians inside, degrees in the report), each in units of one pick
// direction's noise: a calibration line's great circle against its axis's vanishing direction
// R^T e_axis (the sine of the angle between them, as calibrate() reports it, divided by its
// standard deviation per unit end-direction noise, so a line weighs what its two end picks say;
// lines calibrate() flags likely_misassigned are left out); a corner or top pick against the
// direction from the probe centre to its predicted corner (two tangent-plane components); an
// edge pick against the plane through the probe centre and its predicted edge line. Ceres
// (Levenberg-Marquardt) minimises their sum of squares; picks far above the others are flagged as
// outliers (judged against a fit with a Cauchy loss on every pick) and keep a Cauchy loss in the
// final fit. The covariance of the parameters, scaled to the pick noise sigma^2, propagated
// linearly (with the scale's own uncertainty), gives the uncertainty of every dimension.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"
#include "reconstruct/model/calibration.h"
#include "reconstruct/model/room_model.h"

namespace relume {

struct RoomSolveOptions {
  CalibrationOptions calibration;
  /// Standard deviation of one pick's direction, degrees, assumed when the residuals cannot
  /// estimate it (no redundancy) and used as a floor otherwise. 0.06 deg is 1 pixel of a
  /// 1000-pixel-wide view with a 60 degree field of view.
  double pick_sigma_deg = 0.06;
  /// Run the joint refinement (false: calibrate() plus closed-form placement only; the baseline
  /// the benchmark compares against, and a fallback the UI shows while dragging).
  bool refine = true;
  int max_iterations = 100;
  /// Compute the covariance and the dimensions' uncertainties (costs about as much as the solve).
  bool uncertainties = true;
  /// Grazing guard for picks placed on a plane by intersection (calibration.h).
  double min_plane_angle_deg = kMinPlaneElevationDeg;

  /// True when every field is in range (solveRoom requires it).
  bool check() const;
};

/// A length of the model and its standard deviation, metres.
struct Dimension {
  double metres = 0.0;
  double sigma_m = 0.0;
};

/// One solved primitive in world metres.
struct SolvedPrimitive {
  int id = 0;
  PrimitiveKind kind = PrimitiveKind::kFloor;
  /// kCeiling: its height; kWall: its offset along wall_axis (x = d or y = d).
  Dimension offset;
  Axis wall_axis = Axis::kX;
  /// kBox: the box's lower and upper corners; kRectangle: the rectangle's bounds (one
  /// coordinate equal in both, the support plane's). kWall: the extent of the wall face as
  /// bounded by the room (floor to ceiling, between its neighbouring walls or the picks).
  glm::dvec3 min{0.0}, max{0.0};
  /// kBox: width (x), depth (y), height (z); kRectangle: its two in-plane sides (u, v), the
  /// third is 0; kWall/kCeiling: unused.
  std::array<Dimension, 3> size{};
  /// The rectangle's support normal (unit, world) pointing away from the surface it lies on,
  /// towards the probe; unused otherwise.
  glm::dvec3 normal{0.0, 0.0, 1.0};
};

/// One pick's residual after the solve.
struct PickResidual {
  int primitive_id = 0;
  int pick_index = 0;  // into Primitive::picks
  double residual_deg = 0.0;
  bool outlier = false;  // far above the others (likely mis-clicked)
};

/// The room's overall dimensions when walls bound it: width along X, length along Y (both 0 when
/// a pair of opposite walls is missing) and height floor to ceiling (0 without a ceiling).
struct RoomDimensions {
  Dimension width, length, height;
};

struct RoomSolution {
  Calibration calibration;  // calibrate()'s result (its world_from_probe before refinement)
  glm::dmat3 world_from_probe{1.0};  // after the joint refinement
  double metres_per_unit = 1.0;
  Dimension probe_height;                   // the probe centre above the floor, metres
  std::vector<SolvedPrimitive> primitives;  // one per input primitive, in input order
  std::vector<PickResidual> picks;          // every pick of every primitive
  std::vector<double> line_residual_deg;    // per calibration line, after refinement
  RoomDimensions room;
  double rms_pick_residual_deg = 0.0;
  double rms_line_residual_deg = 0.0;
  /// The pick noise the uncertainties are scaled to: the residuals' estimate when there is
  /// redundancy, never below options.pick_sigma_deg.
  double sigma_deg = 0.0;
  int iterations = 0;
  double solve_ms = 0.0;
  /// Ill-conditioned axes, lines left out as likely mis-assigned, outlier picks, an unset scale,
  /// a rank-deficient covariance, ignored picks (naming the line, primitive or pick). A
  /// primitive that cannot be placed is an error of solveRoom, not a warning.
  std::vector<std::string> warnings;
};

/// Solves the whole room. Errors (naming the lines, primitives or picks) when the calibration
/// fails (calibration.h), the scale is missing or not positive, a pick cannot be placed (above
/// the horizon on the floor, grazing), a box or rectangle has an undetermined extent (naming
/// the corners to pick or the wall axis to snap to) or a zero side or height, or a reference
/// names a missing primitive. `room.scale` unset solves with the probe 1 m above the floor and
/// warns.
Expected<RoomSolution> solveRoom(const RoomInputs& room, const RoomSolveOptions& options = {});

/// The solution as the report JSON `relume solve --report` writes (documented in
/// docs/project-format.md).
std::string roomReportJson(const RoomSolution& solution, const RoomInputs& room);

/// Corner `index` (0..7) of a solved box or rectangle's bounds: bit 0 picks max.x over min.x,
/// bit 1 max.y, bit 2 max.z.
glm::dvec3 boundsCorner(const SolvedPrimitive& primitive, int index);

/// The probe centre in world metres: (0, 0, probe height).
glm::dvec3 probeCentre(const RoomSolution& solution);

/// Where the ray from the probe centre along dir_in_probe meets a support plane of the solved
/// room (world metres); for the UI's live previews before a primitive is committed. Errors when
/// the support is missing from the solution, or the ray misses it or grazes it.
Expected<glm::dvec3> pointOnSupport(const RoomSolution& solution, const SupportRef& support,
                                    const glm::dvec3& dir_in_probe,
                                    double min_angle_deg = kMinPlaneElevationDeg);

/// The point of the vertical line through `base` (world metres) nearest the ray from the probe
/// centre along dir_in_probe: how the box tool reads a height pick. Errors when the ray is
/// (nearly) parallel to the line.
Expected<glm::dvec3> pointAboveBase(const RoomSolution& solution, const glm::dvec3& base,
                                    const glm::dvec3& dir_in_probe);

}  // namespace relume
