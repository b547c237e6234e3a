// Calibration from assigned room edges (paper section 3.1); see calibration.h for the frames and
// the sign convention.
#include "reconstruct/model/calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include "reconstruct/base/finite.h"

namespace relume {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// Scale of the Cauchy weight relative to the robust sigma (95% efficiency for Gaussian noise).
constexpr double kCauchyScale = 2.385;
// Robust sigma never drops below this (radians): noise-free inliers must not give every other
// line a zero weight through a division by ~0.
constexpr double kSigmaFloorRad = 1e-4 * kRadPerDeg;

std::string formatDeg(double deg) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, deg < 0.1 ? "%.3f" : "%.1f", deg);
  return buffer;
}

std::string joinIndices(const std::vector<int>& indices) {
  std::string out;
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(indices[i]);
  }
  return out;
}

// The number a message gives a line: its id when the caller set one, else its position.
int lineName(const LineSegment& line, std::size_t index) {
  return line.id >= 0 ? line.id : static_cast<int>(index);
}

std::string linesOf(Axis axis, const std::vector<int>& indices) {
  return std::string("axis ") + axisName(axis) + " (line" + (indices.size() == 1 ? " " : "s ") +
         joinIndices(indices) + ")";
}

Eigen::Vector3d toEigen(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
glm::dvec3 toGlm(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

double angleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a.b stays accurate near 0 and 180 degrees, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

// Angular residual of a great circle with unit normal n against direction v: the angle between v
// and the circle's plane.
double residualRad(const Eigen::Vector3d& n, const Eigen::Vector3d& v) {
  return std::asin(std::min(1.0, std::abs(n.dot(v))));
}

double median(std::vector<double> values) {
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  double m = values[mid];
  if (values.size() % 2 == 0) {
    m = 0.5 *
        (m + *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return m;
}

// One line of an axis: unit end directions and the unit normal of its great circle.
struct AxisLine {
  Eigen::Vector3d a, b, n;
  double sine = 0.0;  // |a x b|
};

// Variance of n . v per unit variance of each end direction's tangent noise (first order).
// n . v = (a x b) . v / |a x b|, so d(n . v) = (da . (b x v) + db . (v x a)) / |a x b|: a short
// segment, or a vanishing direction far from the segment along its circle, constrains v less.
// Weighting by its inverse makes the fit the maximum-likelihood one for isotropic pick noise.
double residualVariance(const AxisLine& line, const Eigen::Vector3d& v) {
  Eigen::Vector3d c1 = line.b.cross(v), c2 = v.cross(line.a);
  c1 -= c1.dot(line.a) * line.a;  // only tangent noise moves an end direction
  c2 -= c2.dot(line.b) * line.b;
  return std::max((c1.squaredNorm() + c2.squaredNorm()) / (line.sine * line.sine), 1e-12);
}

struct WeightedFit {
  Eigen::Vector3d v;
  std::array<double, 3> eigenvalues;  // of sum_i w_i n_i n_i^T, ascending, not normalised
};

// The unit v minimising sum_i w_i (n_i . v)^2: the eigenvector of the smallest eigenvalue of the
// scatter matrix sum_i w_i n_i n_i^T (section 3.1, the vanishing point as the common point of
// the great circles). Computed as the last right singular vector of the rows sqrt(w_i) n_i, which
// keeps full precision (the scatter's eigenvector is only good to sqrt(epsilon)).
WeightedFit fitWeighted(const std::vector<AxisLine>& lines, const std::vector<double>& weights) {
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(std::max<std::size_t>(lines.size(), 3)), 3);
  rows.setZero();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    rows.row(static_cast<Eigen::Index>(i)) = std::sqrt(weights[i]) * lines[i].n.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(rows, Eigen::ComputeThinV);
  const Eigen::Vector3d s = svd.singularValues();  // descending
  return {svd.matrixV().col(2).normalized(), {s[2] * s[2], s[1] * s[1], s[0] * s[0]}};
}

struct AxisFit {
  VanishingDirection direction;
  std::vector<double> residual_deg;
  std::vector<double> weight;
  std::vector<bool> flagged;
  double information = 0.0;  // inverse variance of the direction, for weighting the rotation fit
};

// Robust vanishing direction of one axis (indices name its lines in messages): an MSAC search
// over pairs of great circles (their crossing is a candidate direction), reweighted least squares
// (Cauchy weights on the residual in units of pick noise, times each line's precision), then the
// lines whose residual stands far above the others are flagged and the rest refitted.
Expected<AxisFit> fitAxis(Axis axis, const std::vector<int>& indices,
                          const std::vector<AxisLine>& lines, const CalibrationOptions& options) {
  const std::size_t m = lines.size();
  if (m < 2) {
    return Error{"calibration: " + linesOf(axis, indices) +
                 " has fewer than two lines; an axis needs two or more to fix its vanishing "
                 "direction (draw another edge parallel to it)"};
  }
  std::vector<double> residual(m), scaled(m), precision(m), weight(m, 1.0);
  // Angular residual, and the residual in radians of equivalent end-direction noise.
  const auto computeResiduals = [&](const Eigen::Vector3d& v) {
    for (std::size_t i = 0; i < m; ++i) {
      residual[i] = residualRad(lines[i].n, v);
      precision[i] = 1.0 / residualVariance(lines[i], v);
      scaled[i] = std::abs(lines[i].n.dot(v)) * std::sqrt(precision[i]);
    }
  };

  // 1. Pair search (MSAC: truncated quadratic score on the angular residual).
  Eigen::Vector3d v = fitWeighted(lines, weight).v;
  const double threshold = options.inlier_threshold_deg * kRadPerDeg;
  const double min_cross = std::sin(options.min_spread_deg * kRadPerDeg);
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = i + 1; j < m; ++j) {
      const Eigen::Vector3d cross = lines[i].n.cross(lines[j].n);
      if (cross.norm() < min_cross) continue;  // nearly the same circle: an unstable crossing
      const Eigen::Vector3d candidate = cross.normalized();
      double score = 0.0;
      for (std::size_t k = 0; k < m; ++k) {
        const double r = residualRad(lines[k].n, candidate);
        score += std::min(r * r, threshold * threshold);
      }
      if (score < best_score) {
        best_score = score;
        v = candidate;
      }
    }
  }

  // 2. Iteratively reweighted least squares.
  for (int iteration = 0; iteration < options.irls_iterations; ++iteration) {
    computeResiduals(v);
    const double sigma = std::max(1.4826 * median(scaled), kSigmaFloorRad);
    for (std::size_t i = 0; i < m; ++i) {
      const double t = scaled[i] / (kCauchyScale * sigma);
      weight[i] = precision[i] / (1.0 + t * t);
    }
    const Eigen::Vector3d next = fitWeighted(lines, weight).v;
    const double change = next.cross(v).norm();
    v = next;
    if (change < 1e-15) break;
  }

  // 3. Flag lines far above the robust spread; refit on the rest (the precision depends on v,
  // so a few rounds).
  computeResiduals(v);
  const double sigma = 1.4826 * median(scaled);
  const double flag_above =
      std::max(options.misassigned_sigmas * sigma, options.misassigned_min_deg * kRadPerDeg);
  std::vector<bool> flagged(m);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < m; ++i) {
    flagged[i] = scaled[i] > flag_above;
    if (!flagged[i]) ++kept;
  }
  const bool drop = options.drop_misassigned && kept >= 2;
  WeightedFit fit = fitWeighted(lines, weight);
  for (int round = 0; drop && round < 3; ++round) {
    for (std::size_t i = 0; i < m; ++i) weight[i] = flagged[i] ? 0.0 : precision[i];
    fit = fitWeighted(lines, weight);
    computeResiduals(fit.v);
  }
  v = fit.v;
  computeResiduals(v);

  // 4. Conditioning: how far the used great circles fan out around v.
  AxisFit out;
  VanishingDirection& d = out.direction;
  d.axis = axis;
  d.dir_in_probe = toGlm(v);
  double total_weight = 0.0;
  for (double w : weight) total_weight += w;
  for (int k = 0; k < 3; ++k) d.eigenvalues[k] = fit.eigenvalues[k] / total_weight;
  d.condition = fit.eigenvalues[1] > 0.0 ? fit.eigenvalues[0] / fit.eigenvalues[1] : 1.0;
  d.robust_sigma_deg = sigma * kDegPerRad;
  out.information =
      fit.eigenvalues[1] > 0.0 ? 1.0 / (1.0 / fit.eigenvalues[1] + 1.0 / fit.eigenvalues[2]) : 0.0;
  std::vector<int> used;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    if (weight[i] <= 0.0) continue;
    used.push_back(indices[i]);
    sum_sq += residual[i] * residual[i];
    for (std::size_t j = i + 1; j < m; ++j) {
      if (weight[j] <= 0.0) continue;
      const double cosine = std::min(1.0, std::abs(lines[i].n.dot(lines[j].n)));
      const double sine = lines[i].n.cross(lines[j].n).norm();
      d.spread_deg = std::max(d.spread_deg, std::atan2(sine, cosine) * kDegPerRad);
    }
  }
  d.lines_used = static_cast<int>(used.size());
  d.rms_residual_deg = used.empty() ? 0.0 : std::sqrt(sum_sq / used.size()) * kDegPerRad;
  if (d.spread_deg < options.min_spread_deg) {
    return Error{"calibration: the great circles of " + linesOf(axis, used) +
                 " are practically the same (they fan out by only " + formatDeg(d.spread_deg) +
                 " deg), so the vanishing direction is undetermined along them; draw edges of "
                 "this axis at clearly different heights or depths"};
  }
  d.ill_conditioned = d.spread_deg < options.warn_spread_deg || d.condition > options.max_condition;
  out.residual_deg.resize(m);
  for (std::size_t i = 0; i < m; ++i) out.residual_deg[i] = residual[i] * kDegPerRad;
  out.weight = weight;
  out.flagged = flagged;
  return out;
}

}  // namespace

const char* axisName(Axis axis) {
  switch (axis) {
    case Axis::kX:
      return "X";
    case Axis::kY:
      return "Y";
    case Axis::kZ:
      return "Z";
  }
  return "?";
}

bool CalibrationOptions::check() const {
  return min_segment_deg > 0.0 && min_spread_deg > 0.0 && warn_spread_deg >= min_spread_deg &&
         max_condition > 0.0 && max_condition <= 1.0 && min_axis_separation_deg > 0.0 &&
         min_axis_separation_deg <= 90.0 && inlier_threshold_deg > 0.0 &&
         misassigned_sigmas > 0.0 && misassigned_min_deg >= 0.0 && irls_iterations >= 0;
}

Expected<Calibration> calibrate(const std::vector<LineSegment>& lines,
                                const CalibrationOptions& options) {
  RELUME_REQUIRE(options.check(), "CalibrationOptions out of range");

  // 1. Great-circle normals n_i = normalize(a x b); degenerate segments are reported together.
  std::vector<AxisLine> axis_lines_all(lines.size());
  std::string degenerate;
  const double min_sine = std::sin(options.min_segment_deg * kRadPerDeg);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const LineSegment& line = lines[i];
    std::string problem;
    if (!isFinite(line.a) || !isFinite(line.b) || glm::length(line.a) == 0.0 ||
        glm::length(line.b) == 0.0) {
      problem = "an end direction is zero or not finite";
    } else {
      const Eigen::Vector3d a = toEigen(glm::normalize(line.a));
      const Eigen::Vector3d b = toEigen(glm::normalize(line.b));
      const Eigen::Vector3d n = a.cross(b);
      if (n.norm() < min_sine) {
        problem = a.dot(b) > 0.0 ? "its two ends coincide (" + formatDeg(angleBetweenDeg(a, b)) +
                                       " deg apart), so it spans no great circle"
                                 : "its two ends are opposite directions, so its great circle "
                                   "is undetermined";
      } else {
        axis_lines_all[i] = {a, b, n.normalized(), n.norm()};
      }
    }
    if (!problem.empty()) {
      if (!degenerate.empty()) degenerate += "; ";
      degenerate += "line " + std::to_string(lineName(line, i)) + " (axis " + axisName(line.axis) +
                    "): " + problem;
    }
  }
  if (!degenerate.empty()) return Error{"calibration: " + degenerate};

  // 2. A robust vanishing direction per axis that has lines.
  Calibration result;
  result.lines.resize(lines.size());
  std::array<std::vector<int>, 3> axis_lines;
  // axis_names: the same lines as messages name them (LineSegment::id, else the position).
  std::array<std::vector<int>, 3> axis_names;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    axis_lines[static_cast<int>(lines[i].axis)].push_back(static_cast<int>(i));
    axis_names[static_cast<int>(lines[i].axis)].push_back(lineName(lines[i], i));
  }
  std::array<bool, 3> given{};
  std::vector<std::string> given_names;
  for (int k = 0; k < 3; ++k) {
    if (axis_lines[k].empty()) continue;
    given[k] = true;
    given_names.push_back(linesOf(static_cast<Axis>(k), axis_names[k]));
  }
  if (given_names.size() < 2) {
    return Error{"calibration: lines on at least two axes are needed; got " +
                 (given_names.empty() ? std::string("no lines") : "only " + given_names[0])};
  }
  std::array<Eigen::Vector3d, 3> dir;
  std::array<double, 3> information{};
  for (int k = 0; k < 3; ++k) {
    if (!given[k]) continue;
    std::vector<AxisLine> lines_of_axis;
    for (int i : axis_lines[k]) lines_of_axis.push_back(axis_lines_all[i]);
    Expected<AxisFit> fit = fitAxis(static_cast<Axis>(k), axis_names[k], lines_of_axis, options);
    if (!fit) return fit.error();
    for (std::size_t j = 0; j < axis_lines[k].size(); ++j) {
      LineReport& report = result.lines[axis_lines[k][j]];
      report.index = axis_lines[k][j];
      report.axis = static_cast<Axis>(k);
      report.residual_deg = fit->residual_deg[j];
      report.weight = fit->weight[j];
      report.likely_misassigned = fit->flagged[j];
    }
    dir[k] = toEigen(fit->direction.dir_in_probe);
    information[k] = fit->information;
    result.axes[k] = fit->direction;
  }

  // 3. Signs (calibration.h): Z up, Y forward, X completing a right-handed frame.
  const Eigen::Vector3d up(0, 0, 1), forward(0, 1, 0);
  constexpr int kX = 0, kY = 1, kZ = 2;
  if (given[kZ] && dir[kZ].dot(up) < 0.0) dir[kZ] = -dir[kZ];
  if (given[kY] && dir[kY].dot(forward) < 0.0) dir[kY] = -dir[kY];
  if (given[kX]) {
    double side = 0.0;
    if (given[kY] && given[kZ]) {
      side = dir[kX].dot(dir[kY].cross(dir[kZ]));
    } else if (given[kZ]) {
      side = dir[kZ].cross(dir[kX]).dot(forward);  // the implied Y must look forward
    } else {
      side = dir[kX].cross(dir[kY]).dot(up);  // the implied Z must point up
    }
    if (side < 0.0) dir[kX] = -dir[kX];
  }
  for (int k = 0; k < 3; ++k) {
    if (given[k]) result.axes[k]->dir_in_probe = toGlm(dir[k]);
  }

  // 4. Axes that coincide cannot span a frame.
  for (int k = 0; k < 3; ++k) {
    const int l = (k + 1) % 3;
    if (!given[k] || !given[l]) continue;
    const double angle = angleBetweenDeg(dir[k], dir[l]);
    const double folded = std::min(angle, 180.0 - angle);
    if (folded < options.min_axis_separation_deg) {
      const int first = std::min(k, l), second = std::max(k, l);
      return Error{"calibration: the vanishing directions of " +
                   linesOf(static_cast<Axis>(first), axis_names[first]) + " and " +
                   linesOf(static_cast<Axis>(second), axis_names[second]) + " are only " +
                   formatDeg(folded) +
                   " deg apart; some lines are probably assigned to the "
                   "wrong axis"};
    }
    result.non_orthogonality_deg[k] = angle - 90.0;
  }

  // 5. A missing axis is the cross product of the other two; it adds no information, and takes
  // the smaller weight of the two.
  std::array<Eigen::Vector3d, 3> frame = dir;
  for (int k = 0; k < 3; ++k) {
    if (given[k]) continue;
    const int next = (k + 1) % 3, after = (k + 2) % 3;
    frame[k] = dir[next].cross(dir[after]).normalized();
    information[k] = std::min(information[next], information[after]);
  }

  // 6. Orthogonal Procrustes (Kabsch), each axis weighted by the information of its vanishing
  // direction: the rotation R minimising sum_k w_k |R d_k - e_k|^2. With
  // H = sum_k w_k d_k e_k^T = [w_X d_X, w_Y d_Y, w_Z d_Z] = U S V^T, R = V diag(1, 1, det(V U^T))
  // U^T.
  const double largest = std::max({information[0], information[1], information[2]});
  Eigen::Matrix3d h;
  for (int k = 0; k < 3; ++k) {
    h.col(k) = (largest > 0.0 ? information[k] / largest : 1.0) * frame[k];
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d world_from_probe = svd.matrixV() * fix * svd.matrixU().transpose();
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) result.world_from_probe[c][r] = world_from_probe(r, c);
  }
  for (int k = 0; k < 3; ++k) {
    // Row k of R is world axis k seen from the probe.
    const Eigen::Vector3d axis_in_probe = world_from_probe.row(k).transpose();
    if (given[k]) result.axis_fit_residual_deg[k] = angleBetweenDeg(axis_in_probe, dir[k]);
  }
  result.tilt_deg = angleBetweenDeg(world_from_probe.row(kZ).transpose(), up);
  return result;
}

Expected<glm::dvec3> intersectHorizontalPlane(const glm::dmat3& world_from_probe,
                                              const glm::dvec3& dir_in_probe,
                                              double plane_z_relative_to_probe, int pick_index,
                                              double min_elevation_deg) {
  const std::string pick = "pick " + std::to_string(pick_index);
  if (!std::isfinite(plane_z_relative_to_probe) || plane_z_relative_to_probe == 0.0) {
    return Error{pick + ": the plane must be a finite non-zero height above or below the probe"};
  }
  if (!isFinite(dir_in_probe) || glm::length(dir_in_probe) == 0.0) {
    return Error{pick + ": the direction is zero or not finite"};
  }
  const glm::dvec3 dir_in_world = glm::normalize(world_from_probe * dir_in_probe);
  const double elevation_deg = std::asin(std::clamp(dir_in_world.z, -1.0, 1.0)) * kDegPerRad;
  const bool below = plane_z_relative_to_probe < 0.0;
  const char* plane = below ? "floor" : "ceiling";
  if (std::abs(elevation_deg) < min_elevation_deg) {
    return Error{pick + " is too close to the horizon (" + formatDeg(std::abs(elevation_deg)) +
                 " deg) to place on the " + plane};
  }
  if ((elevation_deg < 0.0) != below) {
    return Error{pick + " points " + (below ? "above" : "below") + " the horizon (elevation " +
                 formatDeg(elevation_deg) + " deg), so it never meets the " + plane};
  }
  // Ray p = t * d meets z = plane_z at t = plane_z / d_z > 0.
  return dir_in_world * (plane_z_relative_to_probe / dir_in_world.z);
}

Expected<glm::dvec3> floorPointInWorld(const glm::dmat3& world_from_probe,
                                       const glm::dvec3& dir_in_probe, double probe_height_m,
                                       int pick_index) {
  if (!std::isfinite(probe_height_m) || probe_height_m <= 0.0) {
    return Error{"pick " + std::to_string(pick_index) + ": the probe height " +
                 std::to_string(probe_height_m) + " m must be positive"};
  }
  Expected<glm::dvec3> hit =
      intersectHorizontalPlane(world_from_probe, dir_in_probe, -probe_height_m, pick_index);
  if (!hit) return hit;
  return *hit + glm::dvec3(0.0, 0.0, probe_height_m);  // origin on the floor below the probe
}

Expected<double> scaleFromProbeHeight(double probe_height_m) {
  if (!std::isfinite(probe_height_m) || probe_height_m <= 0.0) {
    return Error{"scale: the probe height " + std::to_string(probe_height_m) +
                 " m must be a positive number of metres"};
  }
  return probe_height_m;
}

Expected<double> scaleFromTwoPoints(const glm::dmat3& world_from_probe, const glm::dvec3& pick_a,
                                    int index_a, const glm::dvec3& pick_b, int index_b,
                                    double distance_m) {
  const std::string picks = "picks " + std::to_string(index_a) + " and " + std::to_string(index_b);
  if (!std::isfinite(distance_m) || distance_m <= 0.0) {
    return Error{"scale from " + picks + ": the distance " + std::to_string(distance_m) +
                 " m must be a positive number of metres"};
  }
  // Place both picks with the probe 1 unit above the floor; the distance scales linearly.
  Expected<glm::dvec3> a = intersectHorizontalPlane(world_from_probe, pick_a, -1.0, index_a);
  if (!a) return a.error();
  Expected<glm::dvec3> b = intersectHorizontalPlane(world_from_probe, pick_b, -1.0, index_b);
  if (!b) return b.error();
  const double unit_distance = glm::length(*a - *b);
  if (unit_distance < 1e-6) {
    return Error{"scale from " + picks + ": the two floor points coincide"};
  }
  return distance_m / unit_distance;
}

}  // namespace relume
