// The room solve's solution (room_solve_internal.h): every primitive in world metres with its
// uncertainty, the walls' extents as the room bounds them, the room's dimensions, and the
// residual of every pick and line.
#include "reconstruct/model/room_solve_internal.h"

#include <algorithm>
#include <cmath>

namespace relume::room_solve_detail {

// The room's bounding walls on each side of the probe, per horizontal axis: the nearest on the
// negative and on the positive side (indices into the primitives), when present.
struct Bounds {
  std::array<std::optional<std::size_t>, 2> lo, hi;
};

DimensionPlan Solver::scalePlan() const {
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
  return plan;
}

// J C J^T with a central-difference J over (delta, x): the standard deviation of every value of
// `plan` (zero without a covariance).
std::vector<double> Solver::sigmasOf(const DimensionPlan& plan,
                                     const std::vector<double>& values) const {
  const std::vector<double>& x = model_.x;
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
  return sigmas;
}

void Solver::fillResiduals(const Mat3& world_from_probe, RoomSolution* solution) const {
  const std::vector<double>& x = model_.x;
  // Every pick of every primitive, every calibration line.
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

void Solver::fill(RoomSolution* solution) {
  const std::vector<double>& x = model_.x;
  const Mat3 world_from_probe = expRotation(delta_) * r0_;
  solution->world_from_probe = toGlm(world_from_probe);

  DimensionPlan plan = scalePlan();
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

  // Values and their sigmas.
  const std::vector<double> values = dimensionValues(plan, x, model_.ceiling);
  const std::vector<double> sigmas = sigmasOf(plan, values);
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

  fillResiduals(world_from_probe, solution);
}

}  // namespace relume::room_solve_detail
