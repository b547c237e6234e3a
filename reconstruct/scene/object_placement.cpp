// Placing objects on supports and out of walls (object_placement.h): the room's faces in a ray
// scene for picks and for what lies under an object; separating-axis tests for what an object's
// box crosses.
#include "reconstruct/scene/object_placement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "reconstruct/base/finite.h"

namespace relume {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
// Face kinds by their unit normal's z (object_placement.h).
constexpr double kSupportMinNormalZ = 0.9;
constexpr double kWallMaxNormalZ = 0.2;
// The footprint is sampled on this grid (odd, so its centre is a sample) to find what is under it.
constexpr int kCoverageGrid = 9;
// A support counts as under an object at height h when it is within this of h (metres): a
// millimetre, so a support face's float ray hit and a slightly sloping box top still count.
constexpr double kCoverageWindowM = 1e-3;
// Ray hits that are not what is looked for are stepped over by this (metres; float precision of
// a ray parameter in a room of tens of metres is about 1e-6).
constexpr float kStepOverM = 1e-5f;

std::string metres(double x) {
  char text[48];
  if (std::abs(x) < 0.01) {
    std::snprintf(text, sizeof text, "%.2f mm", x * 1000.0);
  } else {
    std::snprintf(text, sizeof text, "%.3f m", x);
  }
  return text;
}
std::string degrees(double x) {
  char text[48];
  std::snprintf(text, sizeof text, "%.2f degrees", x);
  return text;
}
std::string point(const glm::dvec3& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", p.x, p.y, p.z);
  return text;
}

// An interval of projections onto an axis, and how far two must move apart along it to be
// separate (<= 0: apart, or touching).
struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
};
double penetration(const Interval& a, const Interval& b) {
  return std::min(a.hi - b.lo, b.hi - a.lo);
}

// The object's bounds in the world: a box turned by yaw about +Z.
struct WorldBox {
  glm::dvec3 centre{0.0};
  std::array<glm::dvec3, 3> axis{};  // the object's x and y turned by yaw, and +Z
  glm::dvec3 half{0.0};              // half extents along them, scaled
  double bottom() const { return centre.z - half.z; }
  double top() const { return centre.z + half.z; }
  // The point at fractions (fx, fy) of the half extents from the centre, at height z.
  glm::dvec3 at(double fx, double fy, double z) const {
    glm::dvec3 p = centre + fx * half.x * axis[0] + fy * half.y * axis[1];
    p.z = z;
    return p;
  }
  // The footprint's corners, counter-clockwise seen from above.
  std::array<glm::dvec2, 4> footprint() const {
    std::array<glm::dvec2, 4> c;
    const double f[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int k = 0; k < 4; ++k) c[k] = glm::dvec2(at(f[k][0], f[k][1], 0.0));
    return c;
  }
  Interval along(const glm::dvec3& a) const {
    const double c = glm::dot(centre, a);
    const double r = half.x * std::abs(glm::dot(axis[0], a)) +
                     half.y * std::abs(glm::dot(axis[1], a)) +
                     half.z * std::abs(glm::dot(axis[2], a));
    return {c - r, c + r};
  }
};

WorldBox worldBox(const ObjectBounds& bounds, double yaw_deg, double scale,
                  const glm::dvec3& position) {
  // world_from_object = translate(position) * Rz(yaw) * scale: +X turns towards +Y.
  const double c = std::cos(yaw_deg * kDegree), s = std::sin(yaw_deg * kDegree);
  WorldBox box;
  box.axis = {glm::dvec3(c, s, 0.0), glm::dvec3(-s, c, 0.0), glm::dvec3(0.0, 0.0, 1.0)};
  const glm::dvec3 mid = 0.5 * (bounds.min + bounds.max) * scale;
  box.centre = position + mid.x * box.axis[0] + mid.y * box.axis[1] + mid.z * box.axis[2];
  box.half = 0.5 * (bounds.max - bounds.min) * scale;
  return box;
}

void requireShape(const ObjectBounds& bounds, double yaw_deg, double scale) {
  const std::string problem = bounds.problem();
  RELUME_REQUIRE(problem.empty(), problem);
  RELUME_REQUIRE(std::isfinite(yaw_deg), "yaw is not finite");
  RELUME_REQUIRE(std::isfinite(scale) && scale > 0.0, "scale must be > 0 and finite");
}

// The height of a face's plane above (x, y); the face is a support (normal.z > 0.9).
double planeZ(const PlacementFace& face, double x, double y) {
  const glm::dvec3& n = face.normal;
  const double d = glm::dot(n, face.polygon[0]);
  return (d - n.x * x - n.y * y) / n.z;
}

// ---- Cuts: a face against the object's box (separating axes) -------------------------------

// How far the box and the convex polygon would have to move apart to be separate, the least
// over the axes that can separate them (the polygon's normal, the box's three axes, each box
// axis crossed with each polygon edge); <= 0 when apart or touching.
double boxFacePenetration(const WorldBox& box, const PlacementFace& face) {
  std::vector<glm::dvec3> axes = {face.normal, box.axis[0], box.axis[1], box.axis[2]};
  const size_t n = face.polygon.size();
  for (size_t k = 0; k < n; ++k) {
    const glm::dvec3 edge = face.polygon[(k + 1) % n] - face.polygon[k];
    for (const glm::dvec3& a : box.axis) {
      const glm::dvec3 c = glm::cross(a, edge);
      const double length = glm::length(c);
      if (length > 1e-9 * glm::length(edge)) axes.push_back(c / length);
    }
  }
  double least = std::numeric_limits<double>::infinity();
  for (const glm::dvec3& a : axes) {
    Interval polygon;
    for (const glm::dvec3& p : face.polygon) polygon.add(glm::dot(p, a));
    least = std::min(least, penetration(box.along(a), polygon));
    if (least <= 0.0) break;
  }
  return least;
}

// How far the box's deepest corner lies behind the face's plane (the depth of a cut).
double depthBehind(const WorldBox& box, const PlacementFace& face) {
  const double d = glm::dot(face.normal, face.polygon[0]);
  return d - box.along(face.normal).lo;
}

// ---- The wall rule ------------------------------------------------------------------------

// The part of a polygon between heights lo and hi (Sutherland-Hodgman against both planes).
std::vector<glm::dvec3> clipToSlab(const std::vector<glm::dvec3>& polygon, double lo, double hi) {
  const auto clip = [](const std::vector<glm::dvec3>& in, double z, double side) {
    std::vector<glm::dvec3> out;
    for (size_t k = 0; k < in.size(); ++k) {
      const glm::dvec3& a = in[k];
      const glm::dvec3& b = in[(k + 1) % in.size()];
      const double da = side * (a.z - z), db = side * (b.z - z);
      if (da >= 0.0) out.push_back(a);
      if ((da >= 0.0) != (db >= 0.0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
    return out;
  };
  return clip(clip(polygon, lo, 1.0), hi, -1.0);
}

// How far the footprint must move along the wall's horizontal normal to stop crossing the wall
// face between the object's bottom and top; 0 when it does not cross it (it is apart, touches,
// or meets the face only outside that height range).
struct WallCrossing {
  double push = 0.0;
  glm::dvec2 normal{0.0};
};
WallCrossing wallCrossing(const WorldBox& box, const PlacementFace& face) {
  const std::vector<glm::dvec3> part = clipToSlab(face.polygon, box.bottom() + kPlacementToleranceM,
                                                  box.top() - kPlacementToleranceM);
  if (part.size() < 2) return {};
  WallCrossing crossing;
  crossing.normal = glm::normalize(glm::dvec2(face.normal));  // |normal.z| < 0.2: not zero
  // Separating axes in the plan: the footprint's two, the wall's normal, the part's edge normals
  // (the part of a vertical face is a segment along the wall; of a sloping one, a thin polygon).
  const std::array<glm::dvec2, 4> footprint = box.footprint();
  std::vector<glm::dvec2> axes = {glm::dvec2(box.axis[0]), glm::dvec2(box.axis[1]),
                                  crossing.normal};
  for (size_t k = 0; k < part.size(); ++k) {
    const glm::dvec2 edge = glm::dvec2(part[(k + 1) % part.size()]) - glm::dvec2(part[k]);
    const double length = glm::length(edge);
    if (length > 1e-9) axes.push_back(glm::dvec2(-edge.y, edge.x) / length);
  }
  for (const glm::dvec2& a : axes) {
    Interval of_box, of_part;
    for (const glm::dvec2& c : footprint) of_box.add(glm::dot(c, a));
    for (const glm::dvec3& p : part) of_part.add(glm::dot(glm::dvec2(p), a));
    if (penetration(of_box, of_part) <= kPlacementToleranceM) return {};
  }
  // In front of the whole part: the footprint's rearmost corner level with its front-most point.
  Interval of_box, of_part;
  for (const glm::dvec2& c : footprint) of_box.add(glm::dot(c, crossing.normal));
  for (const glm::dvec3& p : part) of_part.add(glm::dot(glm::dvec2(p), crossing.normal));
  crossing.push = of_part.hi - of_box.lo;
  return crossing;
}

struct Pushed {
  glm::dvec3 position{0.0};
  int pushes = 0;
};

// The wall rule (object_placement.h): push the footprint out of the wall faces it crosses, the
// least push first, until it crosses none.
Expected<Pushed> keepOutOfWalls(const PlacementScene& scene, const ObjectBounds& bounds,
                                double yaw_deg, double scale, glm::dvec3 position,
                                const PlacementOptions& options) {
  for (int pushes = 0;; ++pushes) {
    const WorldBox box = worldBox(bounds, yaw_deg, scale, position);
    WallCrossing least;
    int least_face = -1;
    for (size_t i = 0; i < scene.faces().size(); ++i) {
      if (scene.faces()[i].kind != PlacementFace::Kind::kWall) continue;
      const WallCrossing crossing = wallCrossing(box, scene.faces()[i]);
      if (crossing.push > kPlacementToleranceM && (least_face < 0 || crossing.push < least.push)) {
        least = crossing;
        least_face = static_cast<int>(i);
      }
    }
    if (least_face < 0) return Pushed{position, pushes};
    if (pushes == options.max_pushes) {
      const glm::dvec3 size = (bounds.max - bounds.min) * scale;
      return Error{"the object does not fit at " + point(position) + ": after " +
                   std::to_string(pushes) + " pushes its footprint (" + metres(size.x) + " x " +
                   metres(size.y) + ", turned " + degrees(yaw_deg) + ") still crosses " +
                   scene.describe(least_face) + " by " + metres(least.push) +
                   " (larger than the room or the gap it was dropped in)"};
    }
    position.x += least.push * least.normal.x;
    position.y += least.push * least.normal.y;
  }
}

// ---- What is under an object --------------------------------------------------------------

// The first support face straight below `from` that faces up, and its height there.
std::optional<std::pair<int, double>> supportBelow(const PlacementScene& scene,
                                                   const glm::dvec3& from, float reach) {
  const glm::vec3 down(0.0f, 0.0f, -1.0f);
  float tnear = 0.0f;
  for (int step = 0; step < 64; ++step) {
    const RayHit hit = scene.rays().intersect(glm::vec3(from), down, tnear, reach);
    if (!hit.hit()) return std::nullopt;
    const PlacementFace& face = scene.faces()[static_cast<size_t>(hit.id)];
    if (hit.front && face.kind == PlacementFace::Kind::kSupport) {
      return std::pair{hit.id, planeZ(face, from.x, from.y)};
    }
    tnear = hit.t + kStepOverM;
  }
  return std::nullopt;
}

// The footprint's sample points (kCoverageGrid squared, the centre among them) at height z.
template <class F>
void forEachSample(const WorldBox& box, double z, F&& f) {
  for (int i = 0; i < kCoverageGrid; ++i) {
    for (int j = 0; j < kCoverageGrid; ++j) {
      const double fx = -1.0 + (2.0 * i + 1.0) / kCoverageGrid;
      const double fy = -1.0 + (2.0 * j + 1.0) / kCoverageGrid;
      f(box.at(fx, fy, z));
    }
  }
}

// The share of the footprint's samples with a support at `height` under them.
double supportCoverage(const PlacementScene& scene, const WorldBox& box, double height) {
  int covered = 0;
  forEachSample(box, height + kCoverageWindowM, [&](const glm::dvec3& p) {
    const auto below = supportBelow(scene, p, static_cast<float>(2.0 * kCoverageWindowM));
    covered += below && std::abs(below->second - height) <= kCoverageWindowM;
  });
  return covered / static_cast<double>(kCoverageGrid * kCoverageGrid);
}

std::optional<glm::dvec3> unitDirection(const PickRay& pick) {
  if (!isFinite(pick.origin) || !isFinite(pick.direction)) return std::nullopt;
  const double largest = std::max(
      {std::abs(pick.direction.x), std::abs(pick.direction.y), std::abs(pick.direction.z)});
  if (!(largest > 0.0)) return std::nullopt;
  return glm::normalize(pick.direction / largest);  // scaled first: no overflow or underflow
}

// The wall rule and the support under the result, for a pick point on its support.
Expected<Placement> settle(const PlacementScene& scene, Placement placement,
                           const ObjectBounds& bounds, double yaw_deg, double scale,
                           const PlacementOptions& options, const char* what) {
  Expected<Pushed> pushed =
      keepOutOfWalls(scene, bounds, yaw_deg, scale, placement.pick_point_m, options);
  if (!pushed) return Error{std::string(what) + ": " + pushed.error().message};
  placement.position_m = pushed->position;
  placement.pushes = pushed->pushes;
  placement.pushed_m = glm::length(glm::dvec2(placement.position_m - placement.pick_point_m));
  const WorldBox box = worldBox(bounds, yaw_deg, scale, placement.position_m);
  placement.support_coverage = supportCoverage(scene, box, placement.support_height_m);
  const std::string at = "the support at height " + metres(placement.support_height_m);
  if (placement.support_coverage == 0.0) {
    const std::string nothing =
        "nothing at " + at + " is under the object at " + point(placement.position_m);
    if (placement.support_face < 0) {
      return Error{std::string(what) + ": " + nothing + " (it would leave its support)"};
    }
    placement.warnings.push_back(nothing + ": the wall rule pushed it off (pushed " +
                                 metres(placement.pushed_m) + ")");
  } else if (placement.support_coverage < 1.0) {
    char share[16];
    std::snprintf(share, sizeof share, "%.0f%%", 100.0 * placement.support_coverage);
    placement.warnings.push_back("overhangs " + at + ": " + share +
                                 " of its footprint rests on it, the rest is over an edge");
  }
  return placement;
}

void requireOptions(const PlacementOptions& options) {
  RELUME_REQUIRE(options.check(), "min_grazing_deg must be in (0, 90) and max_pushes >= 1");
}

}  // namespace

std::string ObjectBounds::problem() const {
  if (!isFinite(min) || !isFinite(max)) return "object bounds are not finite";
  if (!(min.x <= max.x && min.y <= max.y && min.z <= max.z)) {
    return "object bounds have min > max: " + point(min) + " .. " + point(max);
  }
  return {};
}

Expected<PlacementScene> PlacementScene::build(const RoomMesh& room) {
  const RoomPolyMesh& mesh = room.mesh;
  PlacementScene scene;
  std::vector<glm::vec3> vertices;
  std::vector<int> ids;
  double floor = std::numeric_limits<double>::infinity();
  for (const auto fh : mesh.faces()) {
    PlacementFace face;
    for (const auto vh : mesh.fv_range(fh)) {
      const auto& p = mesh.point(vh);
      face.polygon.emplace_back(p[0], p[1], p[2]);
    }
    // Newell's normal: the polygon's own, whatever the mesh holds.
    glm::dvec3 normal(0.0);
    for (size_t k = 0; k < face.polygon.size(); ++k) {
      normal += glm::cross(face.polygon[k], face.polygon[(k + 1) % face.polygon.size()]);
    }
    const double length = glm::length(normal);
    if (face.polygon.size() < 3 || !(length > 1e-12)) continue;  // nothing to hit or stand on
    face.normal = normal / length;
    face.face = fh.idx();
    face.primitive = mesh.property(room.primitive, fh);
    const int material = mesh.property(room.material, fh);
    if (material >= 0 && static_cast<size_t>(material) < room.materials.size()) {
      face.material = room.materials[static_cast<size_t>(material)].name;
    }
    if (face.normal.z > kSupportMinNormalZ) {
      face.kind = PlacementFace::Kind::kSupport;
      for (const glm::dvec3& p : face.polygon) floor = std::min(floor, p.z);
    } else if (std::abs(face.normal.z) < kWallMaxNormalZ) {
      face.kind = PlacementFace::Kind::kWall;
    } else if (face.normal.z < -kSupportMinNormalZ) {
      face.kind = PlacementFace::Kind::kCeiling;
    }
    const int id = static_cast<int>(scene.faces_.size());
    for (size_t k = 1; k + 1 < face.polygon.size(); ++k) {  // a fan: faces are convex
      for (size_t corner : {size_t{0}, k, k + 1}) vertices.emplace_back(face.polygon[corner]);
      ids.push_back(id);
    }
    scene.faces_.push_back(std::move(face));
  }
  if (scene.faces_.empty()) return Error{"the room mesh has no faces to place objects on"};
  Expected<RayScene> rays = RayScene::build(vertices, ids);
  if (!rays) return Error{"placement scene: " + rays.error().message};
  scene.rays_ = std::move(*rays);
  scene.floor_height_ = std::isfinite(floor) ? floor : 0.0;
  return scene;
}

std::string PlacementScene::describe(int index) const {
  const PlacementFace& face = faces_.at(static_cast<size_t>(index));
  std::string what;
  switch (face.kind) {
    case PlacementFace::Kind::kSupport: {
      double top = -std::numeric_limits<double>::infinity();
      for (const glm::dvec3& p : face.polygon) top = std::max(top, p.z);
      what = top <= floor_height_ + kCoincidentM ? "the floor" : "a box top";
      break;
    }
    case PlacementFace::Kind::kWall:
      what = "a wall or box side";
      break;
    case PlacementFace::Kind::kCeiling:
      what = "the ceiling";
      break;
    case PlacementFace::Kind::kSloping:
      what = "a sloping face";
      break;
  }
  what += " (face " + std::to_string(face.face);
  if (face.primitive >= 0) what += ", primitive " + std::to_string(face.primitive);
  if (!face.material.empty()) what += ", material '" + face.material + "'";
  return what + ")";
}

Expected<Placement> placeObject(const PlacementScene& scene, const PickRay& pick,
                                const ObjectBounds& bounds, double yaw_deg, double scale,
                                const PlacementOptions& options) {
  requireShape(bounds, yaw_deg, scale);
  requireOptions(options);
  const std::optional<glm::dvec3> dir = unitDirection(pick);
  if (!dir)
    return Error{"pick: the ray's origin or direction is not finite, or it has no direction"};
  const RayHit hit = scene.rays().intersect(glm::vec3(pick.origin), glm::vec3(*dir));
  const std::string from = "pick: the ray from " + point(pick.origin);
  if (!hit.hit()) {
    return Error{from + " meets nothing (it leaves the room through an open side or a gap)"};
  }
  const PlacementFace& face = scene.faces()[static_cast<size_t>(hit.id)];
  const std::string away = metres(hit.t) + " away";
  if (!hit.front) {
    return Error{from + " first meets the back of " + scene.describe(hit.id) + ", " + away +
                 ": it starts inside a box or outside the room"};
  }
  if (face.kind != PlacementFace::Kind::kSupport) {
    return Error{from + " meets " + scene.describe(hit.id) + " " + away +
                 ", not a floor or a box top: point at a floor or a box top to place an object"};
  }
  // The point on the face's plane in double precision, and how well the pick fixes it.
  const double sin_angle = -glm::dot(*dir, face.normal);  // > 0: a front hit
  const double t = glm::dot(face.normal, face.polygon[0] - pick.origin) / -sin_angle;
  Placement placement;
  placement.grazing_deg = std::asin(std::clamp(sin_angle, 0.0, 1.0)) / kDegree;
  placement.metres_per_degree = t * kDegree / sin_angle;
  if (placement.grazing_deg < options.min_grazing_deg) {
    return Error{from + " grazes " + scene.describe(hit.id) + " at " +
                 degrees(placement.grazing_deg) + " (under " + degrees(options.min_grazing_deg) +
                 "): the point it gives moves " + metres(placement.metres_per_degree) +
                 " per degree of pick error"};
  }
  placement.pick_point_m = pick.origin + t * *dir;
  placement.support_face = hit.id;
  placement.support_height_m = placement.pick_point_m.z;
  return settle(scene, placement, bounds, yaw_deg, scale, options, "pick");
}

Expected<Placement> moveOnSupport(const PlacementScene& scene, double support_height_m,
                                  const PickRay& pick, const ObjectBounds& bounds, double yaw_deg,
                                  double scale, const PlacementOptions& options) {
  requireShape(bounds, yaw_deg, scale);
  requireOptions(options);
  RELUME_REQUIRE(std::isfinite(support_height_m), "support height is not finite");
  const std::optional<glm::dvec3> dir = unitDirection(pick);
  if (!dir)
    return Error{"drag: the ray's origin or direction is not finite, or it has no direction"};
  const std::string plane = "the support plane z = " + metres(support_height_m);
  const std::string from = "drag: the ray from " + point(pick.origin);
  if (!(dir->z < 0.0) || !(pick.origin.z > support_height_m)) {
    return Error{from + " does not go down to " + plane};
  }
  Placement placement;
  const double sin_angle = -dir->z;
  const double t = (support_height_m - pick.origin.z) / dir->z;
  placement.grazing_deg = std::asin(std::min(sin_angle, 1.0)) / kDegree;
  placement.metres_per_degree = t * kDegree / sin_angle;
  if (placement.grazing_deg < options.min_grazing_deg) {
    return Error{from + " grazes " + plane + " at " + degrees(placement.grazing_deg) + " (under " +
                 degrees(options.min_grazing_deg) + "): the point it gives moves " +
                 metres(placement.metres_per_degree) + " per degree of pick error"};
  }
  placement.pick_point_m = pick.origin + t * *dir;
  placement.pick_point_m.z = support_height_m;
  placement.support_height_m = support_height_m;
  return settle(scene, placement, bounds, yaw_deg, scale, options, "drag");
}

std::vector<PlacementIssue> checkPlacement(const PlacementScene& scene, const PlacedObject& object,
                                           const ObjectBounds& bounds,
                                           const std::vector<NamedPoint>& points) {
  requireShape(bounds, object.yaw_deg, object.scale);
  RELUME_REQUIRE(isFinite(object.position_m), "object position is not finite");
  using Kind = PlacementIssue::Kind;
  const WorldBox box = worldBox(bounds, object.yaw_deg, object.scale, object.position_m);
  const std::string who = "object '" + object.name + "': ";
  std::vector<PlacementIssue> issues;

  // Cuts: every face the box crosses, the deepest per primitive (a wall cut by a door is
  // several faces), per face where there is no primitive.
  std::map<std::pair<Kind, int>, std::pair<double, int>> deepest;
  for (size_t i = 0; i < scene.faces().size(); ++i) {
    const PlacementFace& face = scene.faces()[i];
    if (boxFacePenetration(box, face) <= kPlacementToleranceM) continue;
    const Kind kind = face.kind == PlacementFace::Kind::kSupport   ? Kind::kCutsFloor
                      : face.kind == PlacementFace::Kind::kCeiling ? Kind::kCutsCeiling
                                                                   : Kind::kCutsWall;
    const int key = face.primitive >= 0 ? face.primitive : -2 - face.face;
    const double depth = depthBehind(box, face);
    auto [at, inserted] = deepest.try_emplace({kind, key}, depth, static_cast<int>(i));
    if (!inserted && depth > at->second.first) at->second = {depth, static_cast<int>(i)};
  }
  bool floor_cut = false;
  for (const auto& [key, value] : deepest) {
    floor_cut = floor_cut || key.first == Kind::kCutsFloor;
    issues.push_back(
        {key.first, value.first,
         who + "cuts " + metres(value.first) + " into " + scene.describe(value.second)});
  }

  // What it stands on: the highest support under its footprint, looked for from its mid-height
  // (a support above that is inside it, a cut reported above), at least a centimetre above its
  // bottom (a flat object's rays do not start on the floor they look for).
  if (!floor_cut) {
    std::optional<std::pair<int, double>> highest;
    const double from = box.bottom() + std::max(box.half.z, 0.01);
    forEachSample(box, from, [&](const glm::dvec3& p) {
      const auto below = supportBelow(scene, p, std::numeric_limits<float>::infinity());
      if (below && (!highest || below->second > highest->second)) highest = below;
    });
    if (!highest) {
      issues.push_back({Kind::kNoSupport, 0.0,
                        who + "has nothing under it (no floor or box top below its footprint)"});
    } else if (const double gap = box.bottom() - highest->second; gap > kPlacementToleranceM) {
      issues.push_back(
          {Kind::kFloats, gap,
           who + "floats " + metres(gap) + " above " + scene.describe(highest->first)});
    }
  }

  // Points it must not enclose.
  for (const NamedPoint& p : points) {
    const glm::dvec3 q = p.point_m - box.centre;
    bool inside = true;
    for (int k = 0; k < 3; ++k) inside = inside && std::abs(glm::dot(q, box.axis[k])) < box.half[k];
    if (inside) {
      issues.push_back({Kind::kEncloses, 0.0,
                        who + "encloses " + p.name + " at " + point(p.point_m) +
                            ": it would cover everything seen from there"});
    }
  }
  return issues;
}

}  // namespace relume
