#pragma once
// The room solve's stages, shared by its files (room_solve.h has the interface; nothing outside
// reconstruct/model/room_solve*.cpp includes this):
//   room_solve_internal.h  the expression model (Expr, Planar, Model), the residual specs and the
//                          cost functor, the dimension plan, the Solver
//   room_solve_place.cpp   validation and the closed-form placement of every primitive; the specs
//   room_solve_cost.cpp    binding the specs to Ceres cost functions, residual evaluation
//   room_solve_refine.cpp  the Ceres refinement, outliers, the covariance and its propagation
//   room_solve_fill.cpp    the solution: primitives in metres, walls' extents, residuals
//   room_solve.cpp         the stages in order (Solver::run) and the public helpers
//   room_report.cpp        the report JSON
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include "reconstruct/base/finite.h"
#include "reconstruct/model/room_solve.h"

namespace relume::room_solve_detail {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// A box or rectangle side, or a box height, below this (model units, the probe 1 unit above the
// floor) is treated as zero: 1 mm for a probe 1 m up.
constexpr double kMinSizeUnits = 1e-3;
// Picks whose residual exceeds this many standard deviations (per residual component) are
// flagged as outliers and get a Cauchy loss in a second solve.
constexpr double kOutlierSigmas = 4.0;
// Scale of the Cauchy loss relative to the robust sigma (95% efficiency for Gaussian noise).
constexpr double kCauchyScale = 2.385;
// The room's top without a ceiling: the highest solved point plus this fraction.
constexpr double kTopMargin = 0.1;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline Vec3 toEigen(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
inline glm::dvec3 toGlm(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Mat3 toEigen(const glm::dmat3& m) {
  Mat3 out;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) out(r, c) = m[c][r];
  }
  return out;
}
inline glm::dmat3 toGlm(const Mat3& m) {
  glm::dmat3 out;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) out[c][r] = m(r, c);
  }
  return out;
}

inline std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

inline std::string label(const Primitive& p) {
  return std::string(primitiveKindName(p.kind)) + " " + std::to_string(p.id);
}

inline Mat3 expRotation(const Vec3& delta) {
  const double angle = delta.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix();
}

// The plane's in-plane axes (room_model.h): wall on X: u = y, v = z; wall on Y: u = x, v = z;
// horizontal: u = x, v = y.
inline void planeAxes(int fixed, int* u, int* v) {
  *u = fixed == 0 ? 1 : 0;
  *v = fixed == 2 ? 1 : 2;
}

// A sum of scalar parameters (coefficient 1 each) plus a constant.
struct Expr {
  double constant = 0.0;
  std::vector<int> params;
};
inline Expr constantExpr(double c) { return {c, {}}; }
inline Expr paramExpr(int i) { return {0.0, {i}}; }
inline Expr sum(const Expr& a, const Expr& b) {
  Expr out = a;
  out.constant += b.constant;
  out.params.insert(out.params.end(), b.params.begin(), b.params.end());
  return out;
}
inline double eval(const Expr& e, const std::vector<double>& x) {
  double s = e.constant;
  for (int i : e.params) s += x[static_cast<std::size_t>(i)];
  return s;
}
using PointExpr = std::array<Expr, 3>;
inline Vec3 eval(const PointExpr& p, const std::vector<double>& x) {
  return {eval(p[0], x), eval(p[1], x), eval(p[2], x)};
}

// A rectangle or a box's base: an axis-aligned rectangle in the plane coordinate[fixed] = w.
struct Planar {
  int fixed = 2, u_axis = 0, v_axis = 1;
  Expr w;
  std::array<Expr, 4> uv;     // u_a, v_a, u_b, v_b
  std::optional<int> height;  // a box's height parameter
  glm::dvec3 normal{0.0, 0.0, 1.0};

  const Expr& u(int corner) const { return corner == 0 || corner == 2 ? uv[0] : uv[2]; }
  const Expr& v(int corner) const { return corner == 0 || corner == 3 ? uv[1] : uv[3]; }
  PointExpr corner(int k, bool top) const {
    PointExpr p;
    p[u_axis] = u(k);
    p[v_axis] = v(k);
    p[fixed] = top ? sum(w, paramExpr(*height)) : w;
    return p;
  }
  Expr topExpr() const { return height ? sum(w, paramExpr(*height)) : w; }
};

// The placed model: scalar parameters and, per primitive (by input index), how it reads them.
struct Model {
  std::vector<double> x;
  std::vector<std::optional<int>> wall;  // a wall's offset parameter
  std::optional<int> ceiling;            // the ceiling height parameter
  std::vector<std::optional<Planar>> planar;
  int add(double value) {
    x.push_back(value);
    return static_cast<int>(x.size()) - 1;
  }
};
// One residual block before it is bound to Ceres parameter blocks.
struct Spec {
  enum class Kind { kLine, kPoint, kEdge } kind = Kind::kPoint;
  int primitive_index = -1, pick_index = -1, line_index = -1;
  PointExpr point;         // kPoint: the corner; kEdge: a point on the edge line
  int axis = 0;            // kEdge: the world axis the edge runs along; kLine: the line's axis
  Vec3 w0 = Vec3::Zero();  // observed ray in the R0 world frame (kLine: great-circle normal)
  Vec3 t1 = Vec3::Zero(), t2 = Vec3::Zero();  // kPoint: tangent basis at w0
  double scale = 1.0;
  int components() const { return kind == Kind::kPoint ? 2 : 1; }
};

// The residual functor: block 0 is the rotation increment, blocks 1.. the scalars it reads.
class Cost {
 public:
  struct Local {
    double constant = 0.0;
    std::vector<int> blocks;
  };
  Cost(const Spec& spec, std::vector<int>* scalars) : spec_(spec) {
    std::map<int, int> block_of;
    const auto local = [&](const Expr& e) {
      Local l{e.constant, {}};
      for (int p : e.params) {
        auto [it, inserted] = block_of.emplace(p, static_cast<int>(scalars->size()) + 1);
        if (inserted) scalars->push_back(p);
        l.blocks.push_back(it->second);
      }
      return l;
    };
    if (spec.kind != Spec::Kind::kLine) {
      for (int k = 0; k < 3; ++k) point_[k] = local(spec.point[k]);
    }
  }

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const T* delta = p[0];
    if (spec_.kind == Spec::Kind::kLine) {
      const T n[3] = {T(spec_.w0.x()), T(spec_.w0.y()), T(spec_.w0.z())};
      T rn[3];
      ceres::AngleAxisRotatePoint(delta, n, rn);
      r[0] = rn[spec_.axis] / T(spec_.scale);
      return true;
    }
    T q[3];
    for (int k = 0; k < 3; ++k) {
      T s(point_[k].constant);
      for (int b : point_[k].blocks) s += p[b][0];
      q[k] = s;
    }
    q[2] -= T(1.0);  // relative to the probe centre (0, 0, 1)
    if (spec_.kind == Spec::Kind::kPoint) {
      const T minus[3] = {-delta[0], -delta[1], -delta[2]};
      T qr[3];
      ceres::AngleAxisRotatePoint(minus, q, qr);
      const T norm = sqrt(qr[0] * qr[0] + qr[1] * qr[1] + qr[2] * qr[2]);
      r[0] = (spec_.t1.x() * qr[0] + spec_.t1.y() * qr[1] + spec_.t1.z() * qr[2]) / norm;
      r[1] = (spec_.t2.x() * qr[0] + spec_.t2.y() * qr[1] + spec_.t2.z() * qr[2]) / norm;
      return true;
    }
    // Edge: the plane through the probe centre and the line point + s e_axis has normal e x q.
    T n[3];
    const int a = spec_.axis, b = (a + 1) % 3, c = (a + 2) % 3;
    n[a] = T(0.0);
    n[b] = -q[c];  // e_a x q: component b = -q_c, component c = q_b (cyclic order a, b, c)
    n[c] = q[b];
    const T norm = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const T w[3] = {T(spec_.w0.x()), T(spec_.w0.y()), T(spec_.w0.z())};
    T o[3];
    ceres::AngleAxisRotatePoint(delta, w, o);
    r[0] = (n[0] * o[0] + n[1] * o[1] + n[2] * o[2]) / norm;
    return true;
  }

 private:
  Spec spec_;
  std::array<Local, 3> point_;
};

// The residual problem bound to Ceres: the rotation block, the scalars, one block per spec.
struct Bound {
  std::vector<Spec> specs;
  std::vector<std::vector<int>> scalars;  // per spec: the scalar parameters of blocks 1..
  std::vector<std::unique_ptr<Cost>> costs;
};

// Everything reported as a Dimension, as a function of the parameters, so one numeric Jacobian
// propagates the covariance to all of them.
struct DimensionPlan {
  enum class Scale { kNone, kProbeHeight, kFloorToCeiling, kTwoPoints } scale = Scale::kNone;
  double metres = 1.0;
  std::array<int, 4> scale_points{};  // kTwoPoints: x_a, y_a, x_b, y_b parameters
  // Each entry: a length in units as (expr_b - expr_a), absolute, times metres per unit.
  struct Entry {
    Expr a, b;
    bool absolute = true;
  };
  std::vector<Entry> entries;
  int add(const Expr& a, const Expr& b, bool absolute = true) {
    entries.push_back({a, b, absolute});
    return static_cast<int>(entries.size()) - 1;
  }
};

Expected<Vec3> hitPlane(const Mat3& world_from_probe, const glm::dvec3& dir_in_probe, int fixed,
                        double w, const Vec3& centre, int pick_index, double min_angle_deg,
                        const char* plane_name);

Expected<Vec3> closestAbove(const Vec3& base, const Vec3& centre, const Vec3& ray,
                            const std::string& who);

void tangentBasis(const Vec3& d, Vec3* t1, Vec3* t2);

double lineResidualVariance(const Vec3& a, const Vec3& b, const Vec3& v);

void bindSpecs(Bound* bound);

std::array<double, 2> evaluate(const Bound& bound, std::size_t i, const Vec3& delta,
                               const std::vector<double>& x);

ceres::CostFunction* makeCostFunction(const Spec& spec, const std::vector<int>& scalars);

double metresPerUnit(const DimensionPlan& plan, const std::vector<double>& x,
                     const std::optional<int>& ceiling);

std::vector<double> dimensionValues(const DimensionPlan& plan, const std::vector<double>& x,
                                    const std::optional<int>& ceiling);

std::string roleList(const std::vector<int>& corners);

class Solver {
 public:
  Solver(const RoomInputs& room, const RoomSolveOptions& options)
      : room_(room), options_(options) {}

  Expected<RoomSolution> run();

 private:
  Status validate();
  Status checkScale();
  Status placeWalls();
  Status placeCeiling();
  Status placeBoxes();
  Status placeRectangles();
  Status placeBox(std::size_t i);
  Status placeRectangle(std::size_t i);
  // Initial values of a rectangle's or base's u_a, v_a, u_b, v_b from its corner picks on the
  // plane; known[k] says whether a pick fixes uv[k].
  Status cornersOnPlane(std::size_t i, Planar* planar, std::array<double, 4>* uv,
                        std::array<bool, 4>* known, std::vector<int>* corners);
  // A box's top pick above a corner of which one base coordinate is known fixes the other: the
  // top corner lies on the vertical face through the known one (the bed's foot seen only at
  // the top). Fills uv/known where no base pick did.
  void topEstimates(std::size_t i, const Planar& planar, std::array<double, 4>* uv,
                    std::array<bool, 4>* known);
  // Binds planar->uv: a snapped box side is its wall's offset, the rest are new parameters.
  // Errors, naming what to pick, when a parameter stays undetermined.
  Status resolveExtents(std::size_t i, Planar* planar, std::array<double, 4>* uv,
                        const std::array<bool, 4>& known, const std::vector<int>& corners);
  void buildSpecs();
  void refine(RoomSolution* solution);
  // The solution from the refined parameters: every primitive in metres with its uncertainty,
  // the walls' extents, the room's dimensions, the residuals.
  void fill(RoomSolution* solution);
  // The known distance as the dimension plan's scale.
  DimensionPlan scalePlan() const;
  std::vector<double> sigmasOf(const DimensionPlan& plan, const std::vector<double>& values) const;
  void fillResiduals(const Mat3& world_from_probe, RoomSolution* solution) const;
  double unitsToMetresForMessages() const { return message_scale_; }
  const Primitive& prim(std::size_t i) const { return room_.primitives[i]; }
  std::optional<std::size_t> indexOf(int id) const {
    const auto it = index_of_.find(id);
    if (it == index_of_.end()) return std::nullopt;
    return it->second;
  }
  Error fail(std::size_t i, const std::string& what) const {
    return Error{"room solve: " + label(prim(i)) + ": " + what};
  }

  const RoomInputs& room_;
  const RoomSolveOptions& options_;
  std::unordered_map<int, std::size_t> index_of_;
  std::optional<std::size_t> ceiling_index_;
  Calibration calibration_;
  Mat3 r0_ = Mat3::Identity();
  Model model_;
  Bound bound_;
  Vec3 delta_ = Vec3::Zero();
  double message_scale_ = 1.0;
  std::vector<std::string> warnings_;
  std::vector<bool> outlier_;  // per spec
  // two_points scale: the two floor points (x_a, y_a, x_b, y_b) are parameters with their picks
  // as residuals, so their noise reaches the scale's uncertainty through the covariance.
  std::array<int, 4> scale_points_{};
  bool robust_all_ = false;    // a Cauchy loss on every pick (the outlier search)
  double cauchy_scale_ = 0.0;  // radians
  int iterations_ = 0;
  double sigma_rad_ = 0.0;
  Eigen::MatrixXd covariance_;  // (3 + n) square, scaled by sigma^2; empty without
};

}  // namespace relume::room_solve_detail
