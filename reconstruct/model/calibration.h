#pragma once
// Calibration of the probe's orientation from user-drawn room edges (paper section 3.1).
//
// The user draws line segments over room edges in perspective views from the probe centre and
// assigns each to a world axis. A segment is stored as its two end directions in the probe frame
// (reconstruct/probe/latlong.h: +Z up, +Y forward), never as pixels, so nothing here depends on the
// view it was drawn in. Each segment spans a great circle of the sphere of directions; every
// edge parallel to one world axis has a great circle through that axis's vanishing direction.
// Working on the sphere makes a vanishing point at infinity in the view, or behind the camera, an
// ordinary case.
//
// World frame (DESIGN.md section 4): right-handed, metres, Z up, origin on the floor below the
// probe centre. Sign convention of the solved rotation: world +Z is the vanishing direction on the
// probe's upper side (dot with probe +Z > 0); world +Y is the one nearest the probe's forward +Y
// (dot > 0); world +X completes a right-handed frame (X = Y x Z). With the probe roughly upright
// and the room within +-90 degrees of yaw of the probe's forward axis, world_from_probe is then the
// rotation nearest the identity among the 24 axis relabellings.
#include <array>
#include <optional>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"

namespace relume {

enum class Axis { kX = 0, kY = 1, kZ = 2 };

/// "X", "Y" or "Z".
const char* axisName(Axis axis);

/// One user-drawn edge: its end directions in the probe frame (need not be unit; they are
/// normalised) and the world axis the edge is parallel to.
struct LineSegment {
  glm::dvec3 a{0.0, 1.0, 0.0};
  glm::dvec3 b{0.0, 1.0, 0.0};
  Axis axis = Axis::kX;
  /// How error messages name the line: the caller's id (a project line's id, as the window's
  /// line list shows it), or its position in the input when negative.
  int id = -1;
};

/// Tuning of calibrate(). Angles in degrees.
struct CalibrationOptions {
  /// A segment whose ends are closer than this (or nearly antipodal) spans no defined great circle.
  double min_segment_deg = 0.05;
  /// Error when all the great circles of an axis lie within this angle of one another: the
  /// vanishing direction is then undetermined along the common circle.
  double min_spread_deg = 0.5;
  /// Below this spread (or above max_condition) an axis is reported as ill_conditioned.
  double warn_spread_deg = 5.0;
  /// Largest acceptable ratio of the two smallest scatter eigenvalues before ill_conditioned.
  double max_condition = 0.25;
  /// Error when two axes' vanishing directions are closer than this.
  double min_axis_separation_deg = 20.0;
  /// Residual under which a line counts as an inlier when scoring candidate pairs (MSAC).
  double inlier_threshold_deg = 1.5;
  /// A line is flagged likely_misassigned when its residual, in degrees of equivalent
  /// end-direction noise (see VanishingDirection::robust_sigma_deg), exceeds
  /// max(misassigned_sigmas * robust sigma, misassigned_min_deg).
  double misassigned_sigmas = 3.0;
  double misassigned_min_deg = 1.0;
  /// Leave flagged lines out of the final fit (when at least two lines remain).
  bool drop_misassigned = true;
  /// Iterations of reweighted least squares after the pair search.
  int irls_iterations = 10;

  /// True when every field is in range.
  bool check() const;
};

/// What the solve made of one input line.
struct LineReport {
  int index = 0;  // position in the input vector
  Axis axis = Axis::kX;
  double residual_deg = 0.0;  // angle between its great circle and its axis's direction
  double weight = 0.0;  // final least-squares weight: inverse residual variance (0 when dropped)
  bool likely_misassigned = false;  // residual far above the axis's other lines
};

/// The vanishing direction of one axis: the unit v minimising sum_i w_i (n_i . v)^2 over the
/// great-circle normals n_i of the axis's lines (section 3.1), i.e. the eigenvector of the
/// smallest eigenvalue of sum_i w_i n_i n_i^T. w_i is the inverse variance of n_i . v for
/// isotropic noise on the end directions (short segments and far extrapolations count less),
/// times a Cauchy robust factor, or 0 for a line flagged likely_misassigned.
struct VanishingDirection {
  Axis axis = Axis::kX;
  glm::dvec3 dir_in_probe{0.0};   // unit, signed by the convention in the file comment
  int lines_used = 0;             // lines with non-zero weight in the final fit
  double rms_residual_deg = 0.0;  // over the lines used
  /// 1.4826 * median over all the axis's lines of the residual divided by its standard deviation
  /// per unit end-direction noise: an estimate of the pick noise per end direction.
  double robust_sigma_deg = 0.0;
  /// Eigenvalues (ascending) of the weight-normalised scatter matrix.
  std::array<double, 3> eigenvalues{};
  /// eigenvalues[0] / eigenvalues[1]: near 0 well determined, near 1 undetermined (noise
  /// dominates the spread of the great circles).
  double condition = 0.0;
  /// Largest angle between two used great circles: how far the lines fan out around v.
  double spread_deg = 0.0;
  bool ill_conditioned = false;
};

struct Calibration {
  /// Rotation taking probe-frame directions to world directions: world_from_probe * dir_in_probe.
  glm::dmat3 world_from_probe{1.0};
  /// Per axis (indexed by Axis), when lines for it were given.
  std::array<std::optional<VanishingDirection>, 3> axes;
  /// One report per input line, in input order.
  std::vector<LineReport> lines;
  /// Signed angle minus 90 degrees between the raw directions of X-Y, Y-Z and Z-X; 0 for a pair
  /// with a missing axis.
  std::array<double, 3> non_orthogonality_deg{};
  /// Angle between each given raw direction and the fitted rotation's axis (0 when not given).
  std::array<double, 3> axis_fit_residual_deg{};
  /// Angle between world +Z and the probe's +Z.
  double tilt_deg = 0.0;
};

/// Vanishing directions and world_from_probe from the assigned lines (section 3.1): a robust
/// vanishing direction per axis (pair search, then reweighted least squares), then the rotation
/// nearest to them (orthogonal Procrustes, each axis weighted by the information of its
/// direction; a missing third axis is the cross product of the other two). Needs at least two axes,
/// each given axis at least two usable lines. Errors name the lines (by index) and the problem.
Expected<Calibration> calibrate(const std::vector<LineSegment>& lines,
                                const CalibrationOptions& options = {});

/// Default for the grazing-angle guard of intersectHorizontalPlane().
inline constexpr double kMinPlaneElevationDeg = 0.5;

/// Where the ray from the probe centre along dir_in_probe meets the horizontal plane
/// z = plane_z_relative_to_probe (world axes, origin at the probe centre; the floor is at
/// -probe height). The point is returned relative to the probe centre in world axes. Error
/// (naming pick_index) when the direction is zero, points away from the plane, or lies within
/// min_elevation_deg of the horizon, where the hit point is unreliable.
Expected<glm::dvec3> intersectHorizontalPlane(const glm::dmat3& world_from_probe,
                                              const glm::dvec3& dir_in_probe,
                                              double plane_z_relative_to_probe, int pick_index,
                                              double min_elevation_deg = kMinPlaneElevationDeg);

/// A floor pick in world coordinates (origin on the floor below the probe centre) for a probe
/// probe_height_m above the floor.
Expected<glm::dvec3> floorPointInWorld(const glm::dmat3& world_from_probe,
                                       const glm::dvec3& dir_in_probe, double probe_height_m,
                                       int pick_index);

/// Metres per model unit when the user types the probe height: the height itself; Error when it
/// is not a positive finite number.
Expected<double> scaleFromProbeHeight(double probe_height_m);

/// Metres per model unit from two floor picks a typed distance apart, the probe height unknown:
/// the picks are placed with the probe 1 unit above the floor and the factor that makes their
/// distance distance_m is returned (it is also the probe height in metres). Errors name the picks.
Expected<double> scaleFromTwoPoints(const glm::dmat3& world_from_probe, const glm::dvec3& pick_a,
                                    int index_a, const glm::dvec3& pick_b, int index_b,
                                    double distance_m);

}  // namespace relume
