// The global solve of the room (room_solve.h): closed-form placement from calibrate()'s rotation,
// then one Ceres refinement of every parameter over every pick, then the covariance.
//
// Every coordinate of every predicted point is a sum of scalar parameters plus a constant (a
// wall's offset, the ceiling height, a box's u/v/height, a stacked box's base = the heights of
// the boxes below it), so constraints are shared parameters and a residual only lists the
// scalars it reads. The rotation is world_from_probe = Exp(delta) * R0, delta a rotation vector
// in world axes; observed directions are stored rotated by R0 once.
//
// Residuals (radians, all in units of one pick's angular noise):
//   line    (Exp(delta) R0 n)_k / s: n the unit normal of the line's great circle, k its axis,
//           i.e. n . v with v = R^T e_k the axis's vanishing direction (the sine of the angle
//           between v and the great circle, as calibrate() reports it), divided by s, its
//           standard deviation per unit end-direction noise at calibrate()'s v. So a line counts
//           as much as its two end picks can say about the rotation, as in calibrate().
//   corner  the two tangent-plane components (sines) of the predicted direction probe centre ->
//   top     corner, rotated into the observed ray's tangent basis: smooth everywhere, equal to
//           the angle to first order.
//   edge    the sine of the angle between the observed ray and the plane through the probe
//           centre and the predicted edge line.
#include "reconstruct/model/room_solve.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "reconstruct/base/finite.h"

// Relume's Eigen allocates as Debian's Ceres does (glibc's malloc, already 16-byte aligned): the
// allocation functions are inline and merged across both, so a mismatch frees memory the wrong
// way (cmake/relume_policy.cmake, issue 9).
static_assert(EIGEN_MALLOC_ALREADY_ALIGNED == 1,
              "Eigen must allocate as Debian's Ceres was compiled (EIGEN_MALLOC_ALREADY_ALIGNED)");

namespace relume {
namespace {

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

Vec3 toEigen(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
glm::dvec3 toGlm(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Mat3 toEigen(const glm::dmat3& m) {
  Mat3 out;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) out(r, c) = m[c][r];
  }
  return out;
}
glm::dmat3 toGlm(const Mat3& m) {
  glm::dmat3 out;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) out[c][r] = m(r, c);
  }
  return out;
}

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

std::string label(const Primitive& p) {
  return std::string(primitiveKindName(p.kind)) + " " + std::to_string(p.id);
}

Mat3 expRotation(const Vec3& delta) {
  const double angle = delta.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix();
}

// The plane's in-plane axes (room_model.h): wall on X: u = y, v = z; wall on Y: u = x, v = z;
// horizontal: u = x, v = y.
void planeAxes(int fixed, int* u, int* v) {
  *u = fixed == 0 ? 1 : 0;
  *v = fixed == 2 ? 1 : 2;
}

// A sum of scalar parameters (coefficient 1 each) plus a constant.
struct Expr {
  double constant = 0.0;
  std::vector<int> params;
};
Expr constantExpr(double c) { return {c, {}}; }
Expr paramExpr(int i) { return {0.0, {i}}; }
Expr sum(const Expr& a, const Expr& b) {
  Expr out = a;
  out.constant += b.constant;
  out.params.insert(out.params.end(), b.params.begin(), b.params.end());
  return out;
}
double eval(const Expr& e, const std::vector<double>& x) {
  double s = e.constant;
  for (int i : e.params) s += x[static_cast<std::size_t>(i)];
  return s;
}
using PointExpr = std::array<Expr, 3>;
Vec3 eval(const PointExpr& p, const std::vector<double>& x) {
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

// Where the ray from `centre` along world direction `ray` meets the plane coordinate[fixed] = w.
// Horizontal planes go through intersectHorizontalPlane (one guard for floor picks everywhere).
Expected<Vec3> hitPlane(const Mat3& world_from_probe, const glm::dvec3& dir_in_probe, int fixed,
                        double w, const Vec3& centre, int pick_index, double min_angle_deg,
                        const char* plane_name) {
  if (fixed == 2) {
    Expected<glm::dvec3> hit = intersectHorizontalPlane(toGlm(world_from_probe), dir_in_probe,
                                                        w - centre.z(), pick_index, min_angle_deg);
    if (!hit) return hit.error();
    return Vec3(toEigen(*hit) + centre);
  }
  const std::string pick = "pick " + std::to_string(pick_index);
  if (!isFinite(dir_in_probe) || glm::length(dir_in_probe) == 0.0) {
    return Error{pick + ": the direction is zero or not finite"};
  }
  const Vec3 ray = (world_from_probe * toEigen(dir_in_probe)).normalized();
  const double angle_deg = std::asin(std::min(1.0, std::abs(ray[fixed]))) * kDegPerRad;
  if (angle_deg < min_angle_deg) {
    return Error{pick + " grazes the " + plane_name + " (" + format("%.3f", angle_deg) +
                 " deg), so where it meets it is unreliable"};
  }
  const double t = (w - centre[fixed]) / ray[fixed];
  if (!(t > 0.0)) return Error{pick + " points away from the " + plane_name + ", never meeting it"};
  return Vec3(centre + t * ray);
}

// The point of the vertical line through `base` nearest the ray centre + t * ray (t > 0).
Expected<Vec3> closestAbove(const Vec3& base, const Vec3& centre, const Vec3& ray,
                            const std::string& who) {
  const Vec3 up(0, 0, 1);
  const Vec3 w = base - centre;
  const double b = up.dot(ray), d = up.dot(w), e = ray.dot(w);
  const double denom = 1.0 - b * b;
  if (denom < std::pow(std::sin(0.5 * kRadPerDeg), 2)) {
    return Error{who +
                 " is (nearly) parallel to the vertical line through the base corner, so "
                 "it fixes no height"};
  }
  const double s = (b * e - d) / denom;
  const double t = (e - b * d) / denom;
  if (!(t > 0.0)) return Error{who + " points away from the base corner's vertical line"};
  return Vec3(base + s * up);
}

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

void tangentBasis(const Vec3& d, Vec3* t1, Vec3* t2) {
  const Vec3 helper = std::abs(d.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  *t1 = d.cross(helper).normalized();
  *t2 = d.cross(*t1);
}

// Variance of n . v per unit variance of each end direction's tangent noise (calibration.cpp).
double lineResidualVariance(const Vec3& a, const Vec3& b, const Vec3& v) {
  const double sine = a.cross(b).norm();
  Vec3 c1 = b.cross(v), c2 = v.cross(a);
  c1 -= c1.dot(a) * a;
  c2 -= c2.dot(b) * b;
  return std::max((c1.squaredNorm() + c2.squaredNorm()) / (sine * sine), 1e-12);
}

// The residual problem bound to Ceres: the rotation block, the scalars, one block per spec.
struct Bound {
  std::vector<Spec> specs;
  std::vector<std::vector<int>> scalars;  // per spec: the scalar parameters of blocks 1..
  std::vector<std::unique_ptr<Cost>> costs;
};

void bindSpecs(Bound* bound) {
  bound->scalars.assign(bound->specs.size(), {});
  bound->costs.clear();
  for (std::size_t i = 0; i < bound->specs.size(); ++i) {
    bound->costs.push_back(std::make_unique<Cost>(bound->specs[i], &bound->scalars[i]));
  }
}

// The residual values of spec i at (delta, x).
std::array<double, 2> evaluate(const Bound& bound, std::size_t i, const Vec3& delta,
                               const std::vector<double>& x) {
  std::vector<const double*> blocks{delta.data()};
  for (int s : bound.scalars[i]) blocks.push_back(&x[static_cast<std::size_t>(s)]);
  std::array<double, 2> r{0.0, 0.0};
  (*bound.costs[i])(blocks.data(), r.data());
  return r;
}

ceres::CostFunction* makeCostFunction(const Spec& spec, const std::vector<int>& scalars) {
  std::vector<int> ignored;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<Cost, 4>(new Cost(spec, &ignored));
  cost->AddParameterBlock(3);
  for (std::size_t k = 0; k < scalars.size(); ++k) cost->AddParameterBlock(1);
  cost->SetNumResiduals(spec.components());
  return cost;
}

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

double metresPerUnit(const DimensionPlan& plan, const std::vector<double>& x,
                     const std::optional<int>& ceiling) {
  switch (plan.scale) {
    case DimensionPlan::Scale::kNone:
      return 1.0;
    case DimensionPlan::Scale::kProbeHeight:
      return plan.metres;
    case DimensionPlan::Scale::kFloorToCeiling:
      return plan.metres / x[static_cast<std::size_t>(*ceiling)];
    case DimensionPlan::Scale::kTwoPoints:
      const auto at = [&](int k) { return x[static_cast<std::size_t>(plan.scale_points[k])]; };
      return plan.metres / std::hypot(at(0) - at(2), at(1) - at(3));
  }
  return 1.0;
}

// The entries' values in metres followed by the probe height in metres.
std::vector<double> dimensionValues(const DimensionPlan& plan, const std::vector<double>& x,
                                    const std::optional<int>& ceiling) {
  const double s = metresPerUnit(plan, x, ceiling);
  std::vector<double> out;
  out.reserve(plan.entries.size() + 1);
  for (const auto& e : plan.entries) {
    const double d = eval(e.b, x) - eval(e.a, x);
    out.push_back(s * (e.absolute ? std::abs(d) : d));
  }
  out.push_back(s);
  return out;
}

std::string roleList(const std::vector<int>& corners) {
  std::string out;
  for (std::size_t i = 0; i < corners.size(); ++i)
    out += (i ? ", " : "") + std::to_string(corners[i]);
  return out.empty() ? "none" : out;
}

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
  void fill(RoomSolution* solution);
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

Status Solver::validate() {
  bool has_ceiling = false;
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    if (!index_of_.emplace(p.id, i).second) {
      return Error{"room solve: two primitives have the id " + std::to_string(p.id)};
    }
    if (p.kind == PrimitiveKind::kCeiling) {
      if (ceiling_index_) {
        return fail(i, "a second ceiling (" + label(prim(*ceiling_index_)) + " is the first)");
      }
      ceiling_index_ = i;
      has_ceiling = true;
    }
  }
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    for (std::size_t k = 0; k < p.picks.size(); ++k) {
      const PrimitivePick& pick = p.picks[k];
      const std::string which = "pick " + std::to_string(k);
      if (!isFinite(pick.dir) || glm::length(pick.dir) == 0.0) {
        return fail(i, which + ": the direction is zero or not finite");
      }
      const bool edge = pick.role == PickRole::kFloorEdge || pick.role == PickRole::kCeilingEdge;
      switch (p.kind) {
        case PrimitiveKind::kWall:
          if (!edge) {
            return fail(i, which + " is a " + pickRoleName(pick.role) +
                               " pick; a wall takes floor_edge and ceiling_edge picks");
          }
          if (pick.role == PickRole::kCeilingEdge && !has_ceiling) {
            return fail(i, which +
                               " is a ceiling_edge pick, but the project has no ceiling "
                               "primitive to meet; add a ceiling or make it a floor_edge pick");
          }
          break;
        case PrimitiveKind::kBox:
        case PrimitiveKind::kRectangle:
          if (edge || (p.kind == PrimitiveKind::kRectangle && pick.role == PickRole::kTop)) {
            return fail(i, which + " is a " + pickRoleName(pick.role) + " pick; a " +
                               primitiveKindName(p.kind) + " takes corner" +
                               (p.kind == PrimitiveKind::kBox ? " and top picks" : " picks"));
          }
          if (pick.corner < 0 || pick.corner > 3) {
            return fail(i, which + " names corner " + std::to_string(pick.corner) +
                               ", which does not exist (corners are 0..3)");
          }
          break;
        case PrimitiveKind::kFloor:
        case PrimitiveKind::kCeiling:
          break;
      }
    }
    if (p.kind != PrimitiveKind::kBox && p.kind != PrimitiveKind::kRectangle) {
      if ((p.kind == PrimitiveKind::kFloor || p.kind == PrimitiveKind::kCeiling) &&
          !p.picks.empty()) {
        warnings_.push_back(label(p) +
                            ": its own picks are not used (the floor is z = 0; the ceiling's "
                            "height comes from the walls' ceiling_edge picks)");
      }
      continue;
    }
    const SupportRef& s = p.support;
    if (s.kind == SupportRef::Kind::kWall || s.kind == SupportRef::Kind::kBoxTop) {
      const auto target = indexOf(s.primitive_id);
      const PrimitiveKind want =
          s.kind == SupportRef::Kind::kWall ? PrimitiveKind::kWall : PrimitiveKind::kBox;
      if (!target) {
        return fail(i, "its support names primitive " + std::to_string(s.primitive_id) +
                           ", which does not exist");
      }
      if (prim(*target).kind != want) {
        return fail(i, "its support (" + std::string(supportKindName(s.kind)) + ") names " +
                           label(prim(*target)) + ", not a " + primitiveKindName(want));
      }
      if (*target == i) return fail(i, "it cannot rest on itself");
    }
    if (s.kind == SupportRef::Kind::kCeiling && !has_ceiling) {
      return fail(i, "it lies on the ceiling, but the project has no ceiling primitive");
    }
    if (p.kind == PrimitiveKind::kBox && s.kind != SupportRef::Kind::kFloor &&
        s.kind != SupportRef::Kind::kBoxTop) {
      return fail(i, std::string("a box stands on the floor or on another box's top, not on ") +
                         (s.kind == SupportRef::Kind::kWall ? "a wall" : "the ceiling"));
    }
    if (p.kind == PrimitiveKind::kRectangle && !p.snaps.empty()) {
      warnings_.push_back(label(p) + ": snaps apply to boxes only; ignored");
    }
    bool snapped[2] = {false, false};
    for (const WallSnap& snap : p.kind == PrimitiveKind::kBox ? p.snaps : std::vector<WallSnap>{}) {
      const auto target = indexOf(snap.wall_id);
      if (!target || prim(*target).kind != PrimitiveKind::kWall) {
        return fail(
            i, "it is snapped to primitive " + std::to_string(snap.wall_id) +
                   (target ? ", which is a " + std::string(primitiveKindName(prim(*target).kind)) +
                                 ", not a wall"
                           : ", which does not exist"));
      }
      const int axis = static_cast<int>(prim(*target).wall_axis);
      if (axis > 1)
        return fail(i, "it is snapped to " + label(prim(*target)) + ", whose axis is Z");
      if (snapped[axis]) {
        return fail(i, std::string("it is snapped to two walls of axis ") +
                           axisName(static_cast<Axis>(axis)) + " (at most one per axis)");
      }
      snapped[axis] = true;
    }
  }
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    if (prim(i).kind == PrimitiveKind::kWall && prim(i).wall_axis == Axis::kZ) {
      return fail(i,
                  "a wall's axis is X (plane x = d) or Y (plane y = d), not Z; a horizontal "
                  "plane is the floor or the ceiling");
    }
  }
  return Status::success();
}

Status Solver::checkScale() {
  if (!room_.scale) {
    warnings_.push_back(
        "scale: no known distance is set, so the room is solved with the probe 1 m above the "
        "floor; set the probe height, the floor-to-ceiling height or two floor points");
    return Status::success();
  }
  const KnownDistance& k = *room_.scale;
  if (!std::isfinite(k.metres) || k.metres <= 0.0) {
    return Error{std::string("scale: the ") + scaleKindName(k.kind) + " distance " +
                 format("%g", k.metres) + " m must be a positive number of metres"};
  }
  if (k.kind == ScaleKind::kFloorToCeiling && !ceiling_index_) {
    return Error{
        "scale: floor_to_ceiling needs a ceiling primitive (placed from ceiling_edge picks on "
        "the walls); add one or give the probe height instead"};
  }
  if (k.kind == ScaleKind::kTwoPoints) {
    Expected<double> s = scaleFromTwoPoints(toGlm(r0_), k.pick_a, 0, k.pick_b, 1, k.metres);
    if (!s) return Error{"scale (two_points, pick 0 = a, pick 1 = b): " + s.error().message};
    message_scale_ = *s;
  } else if (k.kind == ScaleKind::kProbeHeight) {
    message_scale_ = k.metres;
  }
  return Status::success();
}

Status Solver::placeWalls() {
  model_.wall.assign(room_.primitives.size(), std::nullopt);
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    if (p.kind != PrimitiveKind::kWall) continue;
    for (std::size_t k = 0; k < p.picks.size(); ++k) {
      if (p.picks[k].role != PickRole::kFloorEdge) continue;
      Expected<Vec3> hit = hitPlane(r0_, p.picks[k].dir, 2, 0.0, Vec3(0, 0, 1), static_cast<int>(k),
                                    options_.min_plane_angle_deg, "floor");
      if (!hit) return fail(i, hit.error().message);  // every such pick must meet the plane
      if (!model_.wall[i]) model_.wall[i] = model_.add((*hit)[static_cast<int>(p.wall_axis)]);
    }
  }
  return Status::success();
}

Status Solver::placeCeiling() {
  if (!ceiling_index_) return Status::success();
  double total = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    if (p.kind != PrimitiveKind::kWall || !model_.wall[i]) continue;
    const int axis = static_cast<int>(p.wall_axis);
    for (std::size_t k = 0; k < p.picks.size(); ++k) {
      if (p.picks[k].role != PickRole::kCeilingEdge) continue;
      Expected<Vec3> hit =
          hitPlane(r0_, p.picks[k].dir, axis, model_.x[static_cast<std::size_t>(*model_.wall[i])],
                   Vec3(0, 0, 1), static_cast<int>(k), options_.min_plane_angle_deg, "wall");
      if (!hit) return fail(i, hit.error().message);
      total += hit->z();
      ++count;
    }
  }
  if (count == 0) {
    return fail(*ceiling_index_,
                "no ceiling_edge pick on a wall placed from its floor_edge picks fixes its "
                "height; pick where a wall meets the ceiling");
  }
  const double c = total / count;
  if (c <= 1.0 + kMinSizeUnits) {
    return fail(*ceiling_index_, "its ceiling_edge picks put it " + format("%.3f", c) +
                                     " probe heights above the floor, not above the probe");
  }
  model_.ceiling = model_.add(c);
  if (room_.scale && room_.scale->kind == ScaleKind::kFloorToCeiling) {
    message_scale_ = room_.scale->metres / c;
  }
  // Walls seen only along their head.
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    if (p.kind != PrimitiveKind::kWall || model_.wall[i]) continue;
    for (std::size_t k = 0; k < p.picks.size(); ++k) {
      if (p.picks[k].role != PickRole::kCeilingEdge) continue;
      Expected<Vec3> hit = hitPlane(r0_, p.picks[k].dir, 2, c, Vec3(0, 0, 1), static_cast<int>(k),
                                    options_.min_plane_angle_deg, "ceiling");
      if (!hit) return fail(i, hit.error().message);  // every such pick must meet the plane
      if (!model_.wall[i]) model_.wall[i] = model_.add((*hit)[static_cast<int>(p.wall_axis)]);
    }
  }
  return Status::success();
}

Status Solver::cornersOnPlane(std::size_t i, Planar* planar, std::array<double, 4>* uv,
                              std::array<bool, 4>* known, std::vector<int>* corners) {
  const Primitive& p = prim(i);
  std::array<double, 4> total{};
  std::array<int, 4> count{};
  const double w = eval(planar->w, model_.x);
  const char* plane_name = "support plane";
  switch (p.support.kind) {
    case SupportRef::Kind::kFloor:
      plane_name = "floor";
      break;
    case SupportRef::Kind::kCeiling:
      plane_name = "ceiling";
      break;
    case SupportRef::Kind::kWall:
      plane_name = "wall";
      break;
    case SupportRef::Kind::kBoxTop:
      plane_name = "box top";
      break;
  }
  for (std::size_t k = 0; k < p.picks.size(); ++k) {
    const PrimitivePick& pick = p.picks[k];
    if (pick.role != PickRole::kCorner) continue;
    Expected<Vec3> hit = hitPlane(r0_, pick.dir, planar->fixed, w, Vec3(0, 0, 1),
                                  static_cast<int>(k), options_.min_plane_angle_deg, plane_name);
    if (!hit) return fail(i, hit.error().message);
    const int c = pick.corner;
    const int ui = c == 0 || c == 2 ? 0 : 2, vi = c == 0 || c == 3 ? 1 : 3;
    total[ui] += (*hit)[planar->u_axis];
    total[vi] += (*hit)[planar->v_axis];
    ++count[ui];
    ++count[vi];
    corners->push_back(c);
  }
  for (int k = 0; k < 4; ++k) {
    (*known)[k] = count[k] > 0;
    (*uv)[k] = count[k] > 0 ? total[k] / count[k] : 0.0;
  }
  return Status::success();
}

// The corners whose u (slot 0) or v (slot 1) is parameter `index` (0..3: u_a, v_a, u_b, v_b).
std::string cornersOf(int index) {
  switch (index) {
    case 0:
      return "corner 0 or 2";
    case 1:
      return "corner 0 or 3";
    case 2:
      return "corner 1 or 3";
    default:
      return "corner 1 or 2";
  }
}

std::string namedLabel(const Primitive& p) {
  return label(p) + (p.name.empty() ? "" : " (" + p.name + ")");
}

void Solver::topEstimates(std::size_t i, const Planar& planar, std::array<double, 4>* uv,
                          std::array<bool, 4>* known) {
  const Primitive& p = prim(i);
  std::array<double, 4> total{};
  std::array<int, 4> count{};
  for (std::size_t k = 0; k < p.picks.size(); ++k) {
    const PrimitivePick& pick = p.picks[k];
    if (pick.role != PickRole::kTop) continue;
    const int c = pick.corner;
    const int ui = c == 0 || c == 2 ? 0 : 2, vi = c == 0 || c == 3 ? 1 : 3;
    if ((*known)[ui] == (*known)[vi]) continue;  // both known (no news) or neither (a line)
    // The top corner lies on the vertical face plane through the known coordinate.
    const int fixed = (*known)[ui] ? planar.u_axis : planar.v_axis;
    const int other = (*known)[ui] ? planar.v_axis : planar.u_axis;
    const int missing = (*known)[ui] ? vi : ui;
    Expected<Vec3> hit =
        hitPlane(r0_, pick.dir, fixed, (*uv)[(*known)[ui] ? ui : vi], Vec3(0, 0, 1),
                 static_cast<int>(k), options_.min_plane_angle_deg, "box face");
    if (!hit) continue;  // grazing or behind: it fixes nothing; the extent stays undetermined
    total[missing] += (*hit)[other];
    ++count[missing];
  }
  for (int k = 0; k < 4; ++k) {
    if ((*known)[k] || count[k] == 0) continue;
    (*uv)[k] = total[k] / count[k];
    (*known)[k] = true;
  }
}

Status Solver::resolveExtents(std::size_t i, Planar* planar, std::array<double, 4>* uv,
                              const std::array<bool, 4>& known, const std::vector<int>& corners) {
  const Primitive& p = prim(i);
  const bool box = p.kind == PrimitiveKind::kBox;
  const std::string given = " (corners given: " + roleList(corners) + ")";
  const auto undetermined = [&](int world_axis, const std::string& what) {
    const char lower = static_cast<char>('x' + world_axis);
    return Error{"room solve: " + namedLabel(p) + ": its " + lower + " extent is undetermined" +
                 given + ": " + what};
  };
  std::array<bool, 4> shared{};
  for (int slot = 0; slot < 2; ++slot) {
    const int ia = slot, ib = slot + 2;
    const int world_axis = slot == 0 ? planar->u_axis : planar->v_axis;
    const char lower = static_cast<char>('x' + world_axis);
    const char* upper = axisName(static_cast<Axis>(world_axis));
    std::optional<std::size_t> wall;
    for (const WallSnap& snap : box ? p.snaps : std::vector<WallSnap>{}) {
      const std::size_t w = *indexOf(snap.wall_id);
      if (static_cast<int>(prim(w).wall_axis) == world_axis) wall = w;
    }
    if (!wall) {
      if (known[ia] && known[ib]) continue;
      const std::string snap_hint =
          box && world_axis < 2 ? std::string(" or snap it to a wall on the ") + upper + " axis"
                                : std::string();
      if (!known[ia] && !known[ib]) {
        return undetermined(world_axis,
                            std::string("no corner pick places it; pick two diagonal ") +
                                (box ? "base " : "") + "corners (0 and 1, or 2 and 3)");
      }
      const int missing = known[ia] ? ib : ia;
      return undetermined(world_axis, std::string("pick a corner with a different ") + lower +
                                          " (" + cornersOf(missing) + ")" + snap_hint);
    }
    if (!model_.wall[*wall]) {
      return fail(i, "it is snapped to " + label(prim(*wall)) + ", unplaced");
    }
    const double d = model_.x[static_cast<std::size_t>(*model_.wall[*wall])];
    if (!known[ia] && !known[ib]) {
      return undetermined(world_axis, "its snap to " + label(prim(*wall)) +
                                          " fixes one side only; pick a base corner");
    }
    // The side whose picked coordinate is farther from the wall stays free; a side no pick
    // fixes is the one on the wall.
    int side = known[ia] ? ib : ia;
    if (known[ia] && known[ib]) side = std::abs((*uv)[ia] - d) <= std::abs((*uv)[ib] - d) ? ia : ib;
    const int other = side == ia ? ib : ia;
    if (std::abs((*uv)[other] - d) < kMinSizeUnits) {
      return undetermined(world_axis, "its picked corners lie on " + label(prim(*wall)) +
                                          ", which it is snapped to; pick a corner with a "
                                          "different " +
                                          lower + " (" + cornersOf(side) + ")");
    }
    planar->uv[side] = paramExpr(*model_.wall[*wall]);
    (*uv)[side] = d;
    shared[side] = true;
  }
  for (int k = 0; k < 4; ++k) {
    if (!shared[k]) planar->uv[k] = paramExpr(model_.add((*uv)[k]));
  }
  return Status::success();
}

Status Solver::placeBox(std::size_t i) {
  const Primitive& p = prim(i);
  Planar planar;
  planar.fixed = 2;
  planeAxes(2, &planar.u_axis, &planar.v_axis);
  if (p.support.kind == SupportRef::Kind::kBoxTop) {
    planar.w = model_.planar[*indexOf(p.support.primitive_id)]->topExpr();
  }
  std::array<double, 4> uv{};
  std::array<bool, 4> known{};
  std::vector<int> corners;
  if (Status s = cornersOnPlane(i, &planar, &uv, &known, &corners); !s) return s;
  topEstimates(i, planar, &uv, &known);
  if (Status s = resolveExtents(i, &planar, &uv, known, corners); !s) return s;
  if (std::abs(uv[2] - uv[0]) < kMinSizeUnits || std::abs(uv[3] - uv[1]) < kMinSizeUnits) {
    return fail(i, "its base corners give a side of " +
                       format("%.3f", message_scale_ * std::min(std::abs(uv[2] - uv[0]),
                                                                std::abs(uv[3] - uv[1]))) +
                       " m; pick two diagonal corners of its base");
  }
  double total = 0.0;
  int count = 0;
  const double base_z = eval(planar.w, model_.x);
  for (std::size_t k = 0; k < p.picks.size(); ++k) {
    const PrimitivePick& pick = p.picks[k];
    if (pick.role != PickRole::kTop) continue;
    const std::string who = "its top pick (pick " + std::to_string(k) + ")";
    // The base corner below may be unpicked: its u and v are known once the extents are.
    const Vec3 base = eval(planar.corner(pick.corner, false), model_.x);
    const Vec3 ray = (r0_ * toEigen(pick.dir)).normalized();
    Expected<Vec3> top = closestAbove(base, Vec3(0, 0, 1), ray, who);
    if (!top) return fail(i, top.error().message);
    const double h = top->z() - base_z;
    if (h < kMinSizeUnits) {
      return fail(i, who + " gives a height of " + format("%.3f", message_scale_ * h) +
                         " m; the top corner must be above base corner " +
                         std::to_string(pick.corner) + " (pick it straight above that corner)");
    }
    total += h;
    ++count;
  }
  if (count == 0) return fail(i, "no top pick fixes its height; pick a top corner");
  planar.height = model_.add(total / count);
  planar.normal = {0.0, 0.0, 1.0};
  model_.planar[i] = planar;
  return Status::success();
}

Status Solver::placeBoxes() {
  model_.planar.assign(room_.primitives.size(), std::nullopt);
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    if (prim(i).kind == PrimitiveKind::kBox) pending.push_back(i);
  }
  // Floor boxes first, then boxes on placed boxes, until nothing moves (a cycle).
  while (!pending.empty()) {
    std::vector<std::size_t> next;
    for (std::size_t i : pending) {
      const SupportRef& s = prim(i).support;
      if (s.kind == SupportRef::Kind::kBoxTop && !model_.planar[*indexOf(s.primitive_id)]) {
        next.push_back(i);
        continue;
      }
      if (Status st = placeBox(i); !st) return st;
    }
    if (next.size() == pending.size()) {
      return fail(next.front(), "its support box " +
                                    std::to_string(prim(next.front()).support.primitive_id) +
                                    " stands, directly or through other boxes, on it (a cycle)");
    }
    pending = std::move(next);
  }
  return Status::success();
}

Status Solver::placeRectangle(std::size_t i) {
  const Primitive& p = prim(i);
  Planar planar;
  switch (p.support.kind) {
    case SupportRef::Kind::kFloor:
      planar.fixed = 2;
      planar.normal = {0, 0, 1};
      break;
    case SupportRef::Kind::kCeiling:
      planar.fixed = 2;
      planar.w = paramExpr(*model_.ceiling);
      planar.normal = {0, 0, -1};
      break;
    case SupportRef::Kind::kWall: {
      const std::size_t wall = *indexOf(p.support.primitive_id);
      planar.fixed = static_cast<int>(prim(wall).wall_axis);
      planar.w = paramExpr(*model_.wall[wall]);
      glm::dvec3 n(0.0);
      n[planar.fixed] = model_.x[static_cast<std::size_t>(*model_.wall[wall])] > 0.0 ? -1.0 : 1.0;
      planar.normal = n;
      break;
    }
    case SupportRef::Kind::kBoxTop:
      planar.fixed = 2;
      planar.w = model_.planar[*indexOf(p.support.primitive_id)]->topExpr();
      planar.normal = {0, 0, 1};
      break;
  }
  planeAxes(planar.fixed, &planar.u_axis, &planar.v_axis);
  std::array<double, 4> uv{};
  std::array<bool, 4> known{};
  std::vector<int> corners;
  if (Status s = cornersOnPlane(i, &planar, &uv, &known, &corners); !s) return s;
  if (Status s = resolveExtents(i, &planar, &uv, known, corners); !s) return s;
  if (std::abs(uv[2] - uv[0]) < kMinSizeUnits || std::abs(uv[3] - uv[1]) < kMinSizeUnits) {
    return fail(i, "its corners give a side of " +
                       format("%.3f", message_scale_ * std::min(std::abs(uv[2] - uv[0]),
                                                                std::abs(uv[3] - uv[1]))) +
                       " m; pick two diagonal corners");
  }
  model_.planar[i] = planar;
  return Status::success();
}

Status Solver::placeRectangles() {
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    if (prim(i).kind != PrimitiveKind::kRectangle) continue;
    if (Status s = placeRectangle(i); !s) return s;
  }
  return Status::success();
}

void Solver::buildSpecs() {
  std::vector<Spec>& specs = bound_.specs;
  // Calibration lines, those calibrate() kept.
  for (std::size_t i = 0; i < room_.lines.size(); ++i) {
    const LineReport& report = calibration_.lines[i];
    if (report.likely_misassigned || report.weight <= 0.0) continue;
    const Vec3 a = toEigen(glm::normalize(room_.lines[i].a));
    const Vec3 b = toEigen(glm::normalize(room_.lines[i].b));
    const int axis = static_cast<int>(room_.lines[i].axis);
    const Vec3 v = r0_.row(axis).transpose();
    Spec s;
    s.kind = Spec::Kind::kLine;
    s.line_index = static_cast<int>(i);
    s.axis = axis;
    s.w0 = r0_ * a.cross(b).normalized();
    s.scale = std::sqrt(lineResidualVariance(a, b, v));
    specs.push_back(s);
  }
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    for (std::size_t k = 0; k < p.picks.size(); ++k) {
      const PrimitivePick& pick = p.picks[k];
      Spec s;
      s.primitive_index = static_cast<int>(i);
      s.pick_index = static_cast<int>(k);
      s.w0 = (r0_ * toEigen(pick.dir)).normalized();
      if (p.kind == PrimitiveKind::kWall) {
        const int fixed = static_cast<int>(p.wall_axis);
        s.kind = Spec::Kind::kEdge;
        s.axis = 1 - fixed;  // a wall on X runs along Y and vice versa
        s.point[fixed] = paramExpr(*model_.wall[i]);
        s.point[s.axis] = constantExpr(0.0);
        s.point[2] =
            pick.role == PickRole::kFloorEdge ? constantExpr(0.0) : paramExpr(*model_.ceiling);
      } else if (model_.planar[i]) {
        s.kind = Spec::Kind::kPoint;
        s.point = model_.planar[i]->corner(pick.corner, pick.role == PickRole::kTop);
        tangentBasis(s.w0, &s.t1, &s.t2);
      } else {
        continue;  // floor / ceiling picks are not used
      }
      specs.push_back(s);
    }
  }
  if (room_.scale && room_.scale->kind == ScaleKind::kTwoPoints) {
    const glm::dvec3 picks[2] = {room_.scale->pick_a, room_.scale->pick_b};
    for (int k = 0; k < 2; ++k) {
      Spec s;
      s.kind = Spec::Kind::kPoint;
      s.pick_index = k;  // primitive_index -1: a scale pick
      s.w0 = (r0_ * toEigen(picks[k])).normalized();
      s.point = {paramExpr(scale_points_[2 * k]), paramExpr(scale_points_[2 * k + 1]),
                 constantExpr(0.0)};
      tangentBasis(s.w0, &s.t1, &s.t2);
      specs.push_back(s);
    }
  }
  bindSpecs(&bound_);
}

void Solver::refine(RoomSolution* solution) {
  const std::size_t n = model_.x.size();
  outlier_.assign(bound_.specs.size(), false);
  const auto buildProblem = [&](ceres::Problem* problem) {
    problem->AddParameterBlock(delta_.data(), 3);
    for (std::size_t j = 0; j < n; ++j) problem->AddParameterBlock(&model_.x[j], 1);
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      std::vector<double*> blocks{delta_.data()};
      for (int s : bound_.scalars[i]) blocks.push_back(&model_.x[static_cast<std::size_t>(s)]);
      const bool robust = outlier_[i] || (robust_all_ && bound_.specs[i].kind != Spec::Kind::kLine);
      ceres::LossFunction* loss = robust ? new ceres::CauchyLoss(cauchy_scale_) : nullptr;
      problem->AddResidualBlock(makeCostFunction(bound_.specs[i], bound_.scalars[i]), loss, blocks);
    }
  };
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = n < 400 ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options_.max_iterations;
  solver_options.function_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-16;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;

  const auto solve = [&]() {
    if (!options_.refine || options_.max_iterations == 0) return;
    ceres::Problem problem;
    buildProblem(&problem);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    iterations_ += static_cast<int>(summary.iterations.size()) - 1;
    if (summary.termination_type == ceres::FAILURE) {
      warnings_.push_back("refinement: Ceres failed (" + summary.message +
                          "); the closed-form placement is reported");
    }
  };
  solve();

  // Outliers: picks far above the residuals' robust spread (kOutlierSigmas).
  const auto pickAngles = [&]() {
    std::vector<double> angles(bound_.specs.size(), 0.0);
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      const auto r = evaluate(bound_, i, delta_, model_.x);
      angles[i] = std::asin(std::min(1.0, std::hypot(r[0], r[1])));
    }
    return angles;
  };
  // The robust spread of the pick residuals (per component), floored at the assumed noise.
  const auto robustSpread = [&](const std::vector<double>& angles) {
    std::vector<double> normalised;
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      if (bound_.specs[i].kind == Spec::Kind::kLine || bound_.specs[i].primitive_index < 0) {
        continue;
      }
      normalised.push_back(angles[i] / std::sqrt(bound_.specs[i].components()));
    }
    double spread = 0.0;
    if (!normalised.empty()) {
      std::nth_element(normalised.begin(), normalised.begin() + normalised.size() / 2,
                       normalised.end());
      spread = 1.4826 * normalised[normalised.size() / 2];
    }
    return std::max(spread, options_.pick_sigma_deg * kRadPerDeg);
  };
  const auto exceeds = [&](const std::vector<double>& angles, double spread, std::size_t i) {
    const Spec& s = bound_.specs[i];
    return s.kind != Spec::Kind::kLine && s.primitive_index >= 0 &&
           angles[i] > kOutlierSigmas * std::sqrt(s.components()) * spread;
  };
  std::vector<double> angles = pickAngles();
  double spread = robustSpread(angles);
  bool any = false;
  for (std::size_t i = 0; i < bound_.specs.size(); ++i) any |= exceeds(angles, spread, i);
  if (any) {
    // A mis-click drags the least-squares fit, so its neighbours look bad too: judge the picks
    // against a fit with a Cauchy loss on every pick, then refit with it on the flagged only.
    robust_all_ = true;
    cauchy_scale_ = kCauchyScale * spread;
    solve();
    robust_all_ = false;
    angles = pickAngles();
    spread = robustSpread(angles);
    cauchy_scale_ = kCauchyScale * spread;
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      if (!exceeds(angles, spread, i)) continue;
      const Spec& s = bound_.specs[i];
      outlier_[i] = true;
      warnings_.push_back(label(prim(static_cast<std::size_t>(s.primitive_index))) + ": pick " +
                          std::to_string(s.pick_index) + " is an outlier (residual " +
                          format("%.3f", angles[i] * kDegPerRad) +
                          " deg, far above the others); it was probably mis-clicked and counts "
                          "less");
    }
    solve();
  }

  // Sigma from the inlier residuals (components), floored at the assumed pick noise.
  double ssr = 0.0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
    if (outlier_[i]) continue;
    const auto r = evaluate(bound_, i, delta_, model_.x);
    ssr += r[0] * r[0] + r[1] * r[1];
    m += static_cast<std::size_t>(bound_.specs[i].components());
  }
  const std::size_t params = n + 3;
  sigma_rad_ = options_.pick_sigma_deg * kRadPerDeg;
  if (m > params) {
    sigma_rad_ = std::max(sigma_rad_, std::sqrt(ssr / static_cast<double>(m - params)));
  }
  solution->sigma_deg = sigma_rad_ * kDegPerRad;

  if (!options_.uncertainties) return;
  ceres::Problem problem;
  buildProblem(&problem);
  std::vector<const double*> blocks{delta_.data()};
  for (std::size_t j = 0; j < n; ++j) blocks.push_back(&model_.x[j]);
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::SPARSE_QR;
  cov_options.num_threads = 1;
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < blocks.size(); ++a) {
    for (std::size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(params, params);
  bool ok = false;
  {
    ceres::Covariance covariance(cov_options);
    ok = covariance.Compute(pairs, &problem) && covariance.GetCovarianceMatrix(blocks, cov.data());
  }
  if (!ok) {
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.null_space_rank = -1;  // pseudo-inverse: drop the undetermined directions
    ceres::Covariance covariance(cov_options);
    ok = covariance.Compute(pairs, &problem) && covariance.GetCovarianceMatrix(blocks, cov.data());
    warnings_.push_back(
        "uncertainties: the parameters are not all determined by the picks (rank-deficient "
        "covariance); the sigmas use a pseudo-inverse and understate what is undetermined");
  }
  if (!ok) {
    warnings_.push_back("uncertainties: the covariance could not be computed; sigmas are 0");
    return;
  }
  covariance_ = cov * (sigma_rad_ * sigma_rad_);
}

// The room's bounding walls on each side of the probe, per horizontal axis: the nearest on the
// negative and on the positive side (indices into the primitives), when present.
struct Bounds {
  std::array<std::optional<std::size_t>, 2> lo, hi;
};

void Solver::fill(RoomSolution* solution) {
  const std::vector<double>& x = model_.x;
  const Mat3 world_from_probe = expRotation(delta_) * r0_;
  solution->world_from_probe = toGlm(world_from_probe);

  DimensionPlan plan;
  if (room_.scale) {
    plan.metres = room_.scale->metres;
    switch (room_.scale->kind) {
      case ScaleKind::kProbeHeight:
        plan.scale = DimensionPlan::Scale::kProbeHeight;
        break;
      case ScaleKind::kFloorToCeiling:
        plan.scale = DimensionPlan::Scale::kFloorToCeiling;
        break;
      case ScaleKind::kTwoPoints:
        plan.scale = DimensionPlan::Scale::kTwoPoints;
        plan.scale_points = scale_points_;
        break;
    }
  }
  const double s = metresPerUnit(plan, x, model_.ceiling);
  solution->metres_per_unit = s;

  Bounds bounds;
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    if (prim(i).kind != PrimitiveKind::kWall || !model_.wall[i]) continue;
    const int axis = static_cast<int>(prim(i).wall_axis);
    const double d = x[static_cast<std::size_t>(*model_.wall[i])];
    auto& lo = bounds.lo[axis];
    auto& hi = bounds.hi[axis];
    if (d < 0.0 && (!lo || d > x[static_cast<std::size_t>(*model_.wall[*lo])])) lo = i;
    if (d > 0.0 && (!hi || d < x[static_cast<std::size_t>(*model_.wall[*hi])])) hi = i;
  }
  const auto wallValue = [&](std::size_t i) {
    return x[static_cast<std::size_t>(*model_.wall[i])];
  };

  // Extent of everything solved, for walls with a missing neighbour and for the top without a
  // ceiling (model units).
  Vec3 lo_all(0, 0, 0), hi_all(0, 0, 1);
  std::vector<std::vector<Vec3>> wall_points(room_.primitives.size());
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    if (model_.planar[i]) {
      const Planar& pl = *model_.planar[i];
      for (int k = 0; k < 4; ++k) {
        for (bool top : {false, true}) {
          if (top && !pl.height) continue;
          const Vec3 c = eval(pl.corner(k, top), x);
          lo_all = lo_all.cwiseMin(c);
          hi_all = hi_all.cwiseMax(c);
          if (p.kind == PrimitiveKind::kRectangle && p.support.kind == SupportRef::Kind::kWall) {
            wall_points[*indexOf(p.support.primitive_id)].push_back(c);
          }
          for (const WallSnap& snap :
               p.kind == PrimitiveKind::kBox ? p.snaps : std::vector<WallSnap>{}) {
            wall_points[*indexOf(snap.wall_id)].push_back(c);
          }
        }
      }
    }
    if (p.kind == PrimitiveKind::kWall && model_.wall[i]) {
      const int axis = static_cast<int>(p.wall_axis);
      for (std::size_t k = 0; k < p.picks.size(); ++k) {
        Expected<Vec3> hit = hitPlane(world_from_probe, p.picks[k].dir, axis, wallValue(i),
                                      Vec3(0, 0, 1), 0, 0.0, "wall");
        if (!hit) continue;
        wall_points[i].push_back(*hit);
        lo_all = lo_all.cwiseMin(*hit);
        hi_all = hi_all.cwiseMax(*hit);
      }
    }
  }
  const double top = model_.ceiling ? x[static_cast<std::size_t>(*model_.ceiling)]
                                    : hi_all.z() * (1.0 + kTopMargin);
  // The room's horizontal range along axis a: bounding walls, else everything's extent.
  const auto roomRange = [&](int a) {
    return std::pair<double, double>(bounds.lo[a] ? wallValue(*bounds.lo[a]) : lo_all[a],
                                     bounds.hi[a] ? wallValue(*bounds.hi[a]) : hi_all[a]);
  };

  std::vector<std::array<int, 3>> size_entry(room_.primitives.size(), {-1, -1, -1});
  std::vector<int> offset_entry(room_.primitives.size(), -1);
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    const Primitive& p = prim(i);
    SolvedPrimitive out;
    out.id = p.id;
    out.kind = p.kind;
    out.wall_axis = p.wall_axis;
    switch (p.kind) {
      case PrimitiveKind::kFloor:
      case PrimitiveKind::kCeiling: {
        const auto [x0, x1] = roomRange(0);
        const auto [y0, y1] = roomRange(1);
        const double z = p.kind == PrimitiveKind::kFloor ? 0.0 : top;
        out.min = glm::dvec3(x0, y0, z) * s;
        out.max = glm::dvec3(x1, y1, z) * s;
        out.offset.metres = z * s;
        out.normal = {0.0, 0.0, p.kind == PrimitiveKind::kFloor ? 1.0 : -1.0};
        if (p.kind == PrimitiveKind::kCeiling) {
          offset_entry[i] = plan.add(constantExpr(0.0), paramExpr(*model_.ceiling));
        }
        break;
      }
      case PrimitiveKind::kWall: {
        const int a = static_cast<int>(p.wall_axis), o = 1 - a;
        const double d = wallValue(i);
        double lo = bounds.lo[o] ? wallValue(*bounds.lo[o]) : 0.0;
        double hi = bounds.hi[o] ? wallValue(*bounds.hi[o]) : 0.0;
        if (!bounds.lo[o] || !bounds.hi[o]) {
          double plo = 0.0, phi = 0.0;
          bool first = true;
          for (const Vec3& q : wall_points[i]) {
            plo = first ? q[o] : std::min(plo, q[o]);
            phi = first ? q[o] : std::max(phi, q[o]);
            first = false;
          }
          if (!bounds.lo[o]) lo = plo;
          if (!bounds.hi[o]) hi = phi;
        }
        glm::dvec3 mn(0.0), mx(0.0);
        mn[a] = mx[a] = d;
        mn[o] = std::min(lo, hi);
        mx[o] = std::max(lo, hi);
        mx[2] = top;
        out.min = mn * s;
        out.max = mx * s;
        out.offset.metres = d * s;
        glm::dvec3 n(0.0);
        n[a] = d > 0.0 ? -1.0 : 1.0;
        out.normal = n;
        offset_entry[i] = plan.add(constantExpr(0.0), paramExpr(*model_.wall[i]), false);
        break;
      }
      case PrimitiveKind::kBox:
      case PrimitiveKind::kRectangle: {
        const Planar& pl = *model_.planar[i];
        Vec3 mn = eval(pl.corner(0, false), x), mx = mn;
        for (int k = 0; k < 4; ++k) {
          for (bool t : {false, true}) {
            if (t && !pl.height) continue;
            const Vec3 c = eval(pl.corner(k, t), x);
            mn = mn.cwiseMin(c);
            mx = mx.cwiseMax(c);
          }
        }
        out.min = toGlm(Vec3(mn * s));
        out.max = toGlm(Vec3(mx * s));
        out.normal = pl.normal;
        if (p.kind == PrimitiveKind::kBox) {
          // width along x (u), depth along y (v), height.
          size_entry[i] = {plan.add(pl.uv[0], pl.uv[2]), plan.add(pl.uv[1], pl.uv[3]),
                           plan.add(constantExpr(0.0), paramExpr(*pl.height))};
        } else {
          size_entry[i] = {plan.add(pl.uv[0], pl.uv[2]), plan.add(pl.uv[1], pl.uv[3]), -1};
        }
        out.offset.metres = eval(pl.w, x) * s;
        break;
      }
    }
    solution->primitives.push_back(out);
  }
  std::array<int, 3> room_entry{-1, -1, -1};
  for (int a = 0; a < 2; ++a) {
    if (bounds.lo[a] && bounds.hi[a]) {
      room_entry[a] =
          plan.add(paramExpr(*model_.wall[*bounds.lo[a]]), paramExpr(*model_.wall[*bounds.hi[a]]));
    }
  }
  if (model_.ceiling) room_entry[2] = plan.add(constantExpr(0.0), paramExpr(*model_.ceiling));

  // Values and their sigmas: J C J^T with a central-difference J over (delta, x).
  const std::vector<double> values = dimensionValues(plan, x, model_.ceiling);
  std::vector<double> sigmas(values.size(), 0.0);
  if (covariance_.size() > 0) {
    const std::size_t n = x.size() + 3;
    Eigen::MatrixXd jacobian(values.size(), n);
    constexpr double kStep = 1e-6;
    jacobian.setZero();  // columns 0..2, the rotation: no dimension reads it directly
    for (std::size_t j = 3; j < n; ++j) {
      std::vector<double> xp = x, xm = x;
      xp[j - 3] += kStep;
      xm[j - 3] -= kStep;
      const std::vector<double> vp = dimensionValues(plan, xp, model_.ceiling);
      const std::vector<double> vm = dimensionValues(plan, xm, model_.ceiling);
      for (std::size_t r = 0; r < values.size(); ++r) {
        jacobian(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) =
            (vp[r] - vm[r]) / (2.0 * kStep);
      }
    }
    const Eigen::MatrixXd propagated = jacobian * covariance_ * jacobian.transpose();
    for (std::size_t r = 0; r < values.size(); ++r) {
      sigmas[r] = std::sqrt(
          std::max(0.0, propagated(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(r))));
    }
  }
  const auto dimension = [&](int entry) {
    if (entry < 0) return Dimension{};
    return Dimension{values[static_cast<std::size_t>(entry)],
                     sigmas[static_cast<std::size_t>(entry)]};
  };
  for (std::size_t i = 0; i < solution->primitives.size(); ++i) {
    SolvedPrimitive& out = solution->primitives[i];
    if (offset_entry[i] >= 0) out.offset = dimension(offset_entry[i]);
    for (int k = 0; k < 3; ++k) {
      if (size_entry[i][k] >= 0) out.size[k] = dimension(size_entry[i][k]);
    }
  }
  solution->room.width = dimension(room_entry[0]);
  solution->room.length = dimension(room_entry[1]);
  solution->room.height = dimension(room_entry[2]);
  solution->probe_height = {values.back(), sigmas.back()};

  // Residuals: every pick of every primitive, every calibration line.
  std::map<std::pair<int, int>, std::size_t> spec_of_pick;
  for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
    const Spec& sp = bound_.specs[i];
    if (sp.kind != Spec::Kind::kLine) spec_of_pick[{sp.primitive_index, sp.pick_index}] = i;
  }
  double pick_ss = 0.0;
  int pick_count = 0;
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    for (std::size_t k = 0; k < prim(i).picks.size(); ++k) {
      PickResidual r;
      r.primitive_id = prim(i).id;
      r.pick_index = static_cast<int>(k);
      const auto it = spec_of_pick.find({static_cast<int>(i), static_cast<int>(k)});
      if (it != spec_of_pick.end()) {
        const auto v = evaluate(bound_, it->second, delta_, x);
        r.residual_deg = std::asin(std::min(1.0, std::hypot(v[0], v[1]))) * kDegPerRad;
        r.outlier = outlier_.empty() ? false : outlier_[it->second];
        pick_ss += r.residual_deg * r.residual_deg;
        ++pick_count;
      }
      solution->picks.push_back(r);
    }
  }
  solution->rms_pick_residual_deg = pick_count ? std::sqrt(pick_ss / pick_count) : 0.0;
  double line_ss = 0.0;
  int line_count = 0;
  for (std::size_t i = 0; i < room_.lines.size(); ++i) {
    const Vec3 a = toEigen(glm::normalize(room_.lines[i].a));
    const Vec3 b = toEigen(glm::normalize(room_.lines[i].b));
    const Vec3 n = world_from_probe * a.cross(b).normalized();
    const double r =
        std::asin(std::min(1.0, std::abs(n[static_cast<int>(room_.lines[i].axis)]))) * kDegPerRad;
    solution->line_residual_deg.push_back(r);
    if (!calibration_.lines[i].likely_misassigned && calibration_.lines[i].weight > 0.0) {
      line_ss += r * r;
      ++line_count;
    }
  }
  solution->rms_line_residual_deg = line_count ? std::sqrt(line_ss / line_count) : 0.0;
}

Expected<RoomSolution> Solver::run() {
  const auto start = std::chrono::steady_clock::now();
  std::vector<LineSegment> segments;
  for (const ModelLine& line : room_.lines) segments.push_back(line.segment());
  Expected<Calibration> calibration = calibrate(segments, options_.calibration);
  if (!calibration) return calibration.error();
  calibration_ = *calibration;
  r0_ = toEigen(calibration_.world_from_probe);
  for (int k = 0; k < 3; ++k) {
    if (calibration_.axes[k] && calibration_.axes[k]->ill_conditioned) {
      warnings_.push_back(std::string("calibration: axis ") + axisName(static_cast<Axis>(k)) +
                          " is ill-conditioned (its lines fan out by only " +
                          format("%.1f", calibration_.axes[k]->spread_deg) +
                          " deg); draw its edges further apart");
    }
  }
  for (const LineReport& line : calibration_.lines) {
    if (line.likely_misassigned) {
      // Named by its id, as the UI's line list and the project file name it.
      warnings_.push_back("calibration: line " + std::to_string(room_.lines[line.index].id) +
                          " (axis " + axisName(line.axis) + ", residual " +
                          format("%.2f", line.residual_deg) +
                          " deg) is likely assigned to the wrong axis; it is left out");
    }
  }
  if (Status s = validate(); !s) return *s.failure;
  if (Status s = checkScale(); !s) return *s.failure;
  if (Status s = placeWalls(); !s) return *s.failure;
  if (Status s = placeCeiling(); !s) return *s.failure;
  for (std::size_t i = 0; i < room_.primitives.size(); ++i) {
    if (prim(i).kind == PrimitiveKind::kWall && !model_.wall[i]) {
      return fail(i,
                  "no floor_edge pick places it (and no ceiling_edge pick with a placed "
                  "ceiling); pick a point where it meets the floor");
    }
  }
  if (Status s = placeBoxes(); !s) return *s.failure;
  if (Status s = placeRectangles(); !s) return *s.failure;
  if (room_.scale && room_.scale->kind == ScaleKind::kTwoPoints) {
    const glm::dvec3 picks[2] = {room_.scale->pick_a, room_.scale->pick_b};
    for (int k = 0; k < 2; ++k) {
      Expected<Vec3> hit =
          hitPlane(r0_, picks[k], 2, 0.0, Vec3(0, 0, 1), k, options_.min_plane_angle_deg, "floor");
      if (!hit) return Error{"scale (two_points, pick 0 = a, pick 1 = b): " + hit.error().message};
      scale_points_[2 * k] = model_.add(hit->x());
      scale_points_[2 * k + 1] = model_.add(hit->y());
    }
  }
  buildSpecs();

  RoomSolution solution;
  solution.calibration = calibration_;
  refine(&solution);
  if (room_.scale && room_.scale->kind == ScaleKind::kTwoPoints) {
    // The scale picks must still meet the floor under the refined rotation.
    const glm::dmat3 r = toGlm(Mat3(expRotation(delta_) * r0_));
    Expected<double> check =
        scaleFromTwoPoints(r, room_.scale->pick_a, 0, room_.scale->pick_b, 1, room_.scale->metres);
    if (!check)
      return Error{"scale (two_points, pick 0 = a, pick 1 = b): " + check.error().message};
  }
  fill(&solution);
  solution.iterations = iterations_;
  solution.warnings = warnings_;
  solution.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

nlohmann::ordered_json vec(const glm::dvec3& v) {
  return nlohmann::ordered_json::array({v.x, v.y, v.z});
}
nlohmann::ordered_json dim(const Dimension& d) {
  return {{"metres", d.metres}, {"sigma_m", d.sigma_m}};
}
nlohmann::ordered_json matrix(const glm::dmat3& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m[0][r], m[1][r], m[2][r]});
  return rows;
}

}  // namespace

bool RoomSolveOptions::check() const {
  return calibration.check() && std::isfinite(pick_sigma_deg) && pick_sigma_deg > 0.0 &&
         max_iterations >= 0 && std::isfinite(min_plane_angle_deg) && min_plane_angle_deg >= 0.0 &&
         min_plane_angle_deg < 90.0;
}

Expected<RoomSolution> solveRoom(const RoomInputs& room, const RoomSolveOptions& options) {
  RELUME_REQUIRE(options.check(), "RoomSolveOptions out of range");
  Solver solver(room, options);
  return solver.run();
}

std::string roomReportJson(const RoomSolution& solution, const RoomInputs& room) {
  using json = nlohmann::ordered_json;  // fields in the documented order
  json report;
  report["format"] = "relume-solve-report";
  report["version"] = 1;
  report["world_from_probe"] = matrix(solution.world_from_probe);
  report["calibration_world_from_probe"] = matrix(solution.calibration.world_from_probe);
  report["tilt_deg"] = solution.calibration.tilt_deg;
  json axes = json::array();
  const Mat3 r = toEigen(solution.world_from_probe);
  for (int k = 0; k < 3; ++k) {
    json a;
    a["axis"] = axisName(static_cast<Axis>(k));
    a["dir_in_probe"] = vec(toGlm(Vec3(r.row(k).transpose())));
    const auto& v = solution.calibration.axes[k];
    a["given"] = v.has_value();
    if (v) {
      a["vanishing_dir_in_probe"] = vec(v->dir_in_probe);
      a["lines_used"] = v->lines_used;
      a["rms_residual_deg"] = v->rms_residual_deg;
      a["robust_sigma_deg"] = v->robust_sigma_deg;
      a["condition"] = v->condition;
      a["spread_deg"] = v->spread_deg;
      a["ill_conditioned"] = v->ill_conditioned;
    }
    a["non_orthogonality_deg"] = solution.calibration.non_orthogonality_deg[k];
    axes.push_back(a);
  }
  report["axes"] = axes;
  json scale;
  scale["kind"] = room.scale ? scaleKindName(room.scale->kind) : "none";
  scale["metres"] = room.scale ? room.scale->metres : 0.0;
  scale["metres_per_unit"] = solution.metres_per_unit;
  report["scale"] = scale;
  report["probe_height"] = dim(solution.probe_height);
  report["room"] = {{"width", dim(solution.room.width)},
                    {"length", dim(solution.room.length)},
                    {"height", dim(solution.room.height)}};
  std::map<int, const Primitive*> input;
  for (const Primitive& p : room.primitives) input[p.id] = &p;
  json primitives = json::array();
  for (const SolvedPrimitive& p : solution.primitives) {
    json j;
    j["id"] = p.id;
    j["kind"] = primitiveKindName(p.kind);
    const auto it = input.find(p.id);
    j["name"] = it != input.end() ? it->second->name : "";
    j["min"] = vec(p.min);
    j["max"] = vec(p.max);
    switch (p.kind) {
      case PrimitiveKind::kFloor:
        break;
      case PrimitiveKind::kCeiling:
        j["height"] = dim(p.offset);
        break;
      case PrimitiveKind::kWall:
        j["axis"] = axisName(p.wall_axis);
        j["offset"] = dim(p.offset);
        break;
      case PrimitiveKind::kBox:
        j["size"] = {
            {"width", dim(p.size[0])}, {"depth", dim(p.size[1])}, {"height", dim(p.size[2])}};
        break;
      case PrimitiveKind::kRectangle:
        j["size"] = {{"u", dim(p.size[0])}, {"v", dim(p.size[1])}};
        j["normal"] = vec(p.normal);
        break;
    }
    if (it != input.end() &&
        (p.kind == PrimitiveKind::kBox || p.kind == PrimitiveKind::kRectangle)) {
      j["support"] = {{"kind", supportKindName(it->second->support.kind)},
                      {"id", it->second->support.primitive_id}};
    }
    primitives.push_back(j);
  }
  report["primitives"] = primitives;
  json picks = json::array();
  for (const PickResidual& p : solution.picks) {
    json j = {{"primitive_id", p.primitive_id},
              {"pick_index", p.pick_index},
              {"residual_deg", p.residual_deg},
              {"outlier", p.outlier}};
    const auto it = input.find(p.primitive_id);
    if (it != input.end() && p.pick_index < static_cast<int>(it->second->picks.size())) {
      j["role"] = pickRoleName(it->second->picks[static_cast<std::size_t>(p.pick_index)].role);
    }
    picks.push_back(j);
  }
  report["picks"] = picks;
  json lines = json::array();
  for (std::size_t i = 0; i < solution.line_residual_deg.size(); ++i) {
    json j = {{"index", i}, {"residual_deg", solution.line_residual_deg[i]}};
    if (i < room.lines.size()) {
      j["id"] = room.lines[i].id;
      j["axis"] = axisName(room.lines[i].axis);
    }
    if (i < solution.calibration.lines.size()) {
      const LineReport& l = solution.calibration.lines[i];
      j["calibration_residual_deg"] = l.residual_deg;
      j["weight"] = l.weight;
      j["likely_misassigned"] = l.likely_misassigned;
    }
    lines.push_back(j);
  }
  report["lines"] = lines;
  report["residuals"] = {{"rms_pick_deg", solution.rms_pick_residual_deg},
                         {"rms_line_deg", solution.rms_line_residual_deg},
                         {"sigma_deg", solution.sigma_deg}};
  report["iterations"] = solution.iterations;
  report["solve_ms"] = solution.solve_ms;
  report["warnings"] = solution.warnings;
  return report.dump(2) + "\n";
}

glm::dvec3 boundsCorner(const SolvedPrimitive& primitive, int index) {
  RELUME_REQUIRE(index >= 0 && index < 8, "corner index must be 0..7");
  return {index & 1 ? primitive.max.x : primitive.min.x,
          index & 2 ? primitive.max.y : primitive.min.y,
          index & 4 ? primitive.max.z : primitive.min.z};
}

glm::dvec3 probeCentre(const RoomSolution& solution) {
  return {0.0, 0.0, solution.probe_height.metres};
}

Expected<glm::dvec3> pointOnSupport(const RoomSolution& solution, const SupportRef& support,
                                    const glm::dvec3& dir_in_probe, double min_angle_deg) {
  int fixed = 2;
  double w = 0.0;
  const char* name = "floor";
  const auto find = [&](int id, PrimitiveKind kind) -> const SolvedPrimitive* {
    for (const SolvedPrimitive& p : solution.primitives) {
      if (p.kind == kind && (id < 0 || p.id == id)) return &p;
    }
    return nullptr;
  };
  switch (support.kind) {
    case SupportRef::Kind::kFloor:
      break;
    case SupportRef::Kind::kCeiling: {
      const SolvedPrimitive* c = find(-1, PrimitiveKind::kCeiling);
      if (!c) return Error{"the room has no solved ceiling"};
      w = c->offset.metres;
      name = "ceiling";
      break;
    }
    case SupportRef::Kind::kWall: {
      const SolvedPrimitive* wall = find(support.primitive_id, PrimitiveKind::kWall);
      if (!wall) return Error{"wall " + std::to_string(support.primitive_id) + " is not solved"};
      fixed = static_cast<int>(wall->wall_axis);
      w = wall->offset.metres;
      name = "wall";
      break;
    }
    case SupportRef::Kind::kBoxTop: {
      const SolvedPrimitive* box = find(support.primitive_id, PrimitiveKind::kBox);
      if (!box) return Error{"box " + std::to_string(support.primitive_id) + " is not solved"};
      w = box->max.z;
      name = "box top";
      break;
    }
  }
  const Vec3 centre = toEigen(probeCentre(solution));
  Expected<Vec3> hit = hitPlane(toEigen(solution.world_from_probe), dir_in_probe, fixed, w, centre,
                                0, min_angle_deg, name);
  if (!hit) {
    std::string message = hit.error().message;
    if (message.rfind("pick 0", 0) == 0) message.replace(0, 6, "the pick");
    return Error{message};
  }
  return toGlm(*hit);
}

Expected<glm::dvec3> pointAboveBase(const RoomSolution& solution, const glm::dvec3& base,
                                    const glm::dvec3& dir_in_probe) {
  if (!isFinite(dir_in_probe) || glm::length(dir_in_probe) == 0.0) {
    return Error{"the height pick's direction is zero or not finite"};
  }
  const Vec3 ray = (toEigen(solution.world_from_probe) * toEigen(dir_in_probe)).normalized();
  Expected<Vec3> p =
      closestAbove(toEigen(base), toEigen(probeCentre(solution)), ray, "the height pick");
  if (!p) return p.error();
  return toGlm(*p);
}

}  // namespace relume
