// The room solve's placement (room_solve_internal.h): validation of the inputs, where each pick
// meets its plane, the closed-form starting values of every wall, ceiling, box and rectangle,
// and the residual specs of every line and pick.
#include "reconstruct/model/room_solve_internal.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace relume::room_solve_detail {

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

std::string roleList(const std::vector<int>& corners) {
  std::string out;
  for (std::size_t i = 0; i < corners.size(); ++i)
    out += (i ? ", " : "") + std::to_string(corners[i]);
  return out.empty() ? "none" : out;
}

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

}  // namespace relume::room_solve_detail
