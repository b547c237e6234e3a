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

#include <chrono>
#include <cmath>

#include "reconstruct/model/room_solve_internal.h"

// Relume's Eigen allocates as Debian's Ceres does (glibc's malloc, already 16-byte aligned): the
// allocation functions are inline and merged across both, so a mismatch frees memory the wrong
// way (cmake/relume_policy.cmake, issue 9).
static_assert(EIGEN_MALLOC_ALREADY_ALIGNED == 1,
              "Eigen must allocate as Debian's Ceres was compiled (EIGEN_MALLOC_ALREADY_ALIGNED)");

namespace relume {
namespace room_solve_detail {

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

}  // namespace room_solve_detail

using namespace room_solve_detail;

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
