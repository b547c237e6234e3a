// Patches and what the probe saw of them (reconstruct/radiometry/patches.h; paper 3.2, issue 4):
// the subdivision conserves area and keeps cells near square, and the observation of analytic maps
// in hand-built box rooms gives the radiance, solid angles and visibility you can write down.
#include "reconstruct/radiometry/patches.h"

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "reconstruct/probe/latlong.h"

namespace relume {
namespace {

constexpr double kPi = std::numbers::pi;
using glm::dvec3;

// Adds a planar polygon (corners counter-clockwise seen from its front) to a RoomMesh.
void addPolygon(RoomMesh* room, const std::vector<dvec3>& corners, int material, int primitive) {
  std::vector<RoomPolyMesh::VertexHandle> vs;
  for (const dvec3& p : corners) vs.push_back(room->mesh.add_vertex({p.x, p.y, p.z}));
  const auto fh = room->mesh.add_face(vs);
  ASSERT_TRUE(fh.is_valid());
  room->mesh.property(room->material, fh) = material;
  room->mesh.property(room->primitive, fh) = primitive;
}
// A parallelogram o, o + a, o + a + b, o + b (front: a x b).
void addRect(RoomMesh* room, dvec3 o, dvec3 a, dvec3 b, int material, int primitive) {
  addPolygon(room, {o, o + a, o + a + b, o + b}, material, primitive);
}

struct BoxRoom {
  double w = 4.0, d = 4.0, h = 2.5;
  bool missing_wall_x_hi = false;
  // A box on the floor (outward faces, no bottom), when box_hi.z > 0.
  dvec3 box_lo{0.0}, box_hi{0.0};
};

// Floor 0, ceiling 1, walls 2..5 (x = 0, x = w, y = 0, y = d), box 10; materials 0..2.
RoomMesh makeRoom(const BoxRoom& r) {
  RoomMesh room;
  addRect(&room, {0, 0, 0}, {r.w, 0, 0}, {0, r.d, 0}, 0, 0);    // floor, +z
  addRect(&room, {0, 0, r.h}, {0, r.d, 0}, {r.w, 0, 0}, 1, 1);  // ceiling, -z
  addRect(&room, {0, 0, 0}, {0, r.d, 0}, {0, 0, r.h}, 2, 2);    // x = 0, +x
  if (!r.missing_wall_x_hi) addRect(&room, {r.w, 0, 0}, {0, 0, r.h}, {0, r.d, 0}, 2, 3);
  addRect(&room, {0, 0, 0}, {0, 0, r.h}, {r.w, 0, 0}, 2, 4);    // y = 0, +y
  addRect(&room, {0, r.d, 0}, {r.w, 0, 0}, {0, 0, r.h}, 2, 5);  // y = d, -y
  if (r.box_hi.z > 0.0) {
    const dvec3 lo = r.box_lo, hi = r.box_hi, s = hi - lo;
    addRect(&room, {lo.x, lo.y, hi.z}, {s.x, 0, 0}, {0, s.y, 0}, 2, 10);  // top
    addRect(&room, lo, {0, 0, s.z}, {0, s.y, 0}, 2, 10);                  // x = lo
    addRect(&room, {hi.x, lo.y, lo.z}, {0, s.y, 0}, {0, 0, s.z}, 2, 10);  // x = hi
    addRect(&room, lo, {s.x, 0, 0}, {0, 0, s.z}, 2, 10);                  // y = lo
    addRect(&room, {lo.x, hi.y, lo.z}, {0, 0, s.z}, {s.x, 0, 0}, 2, 10);  // y = hi
  }
  room.mesh.update_face_normals();
  return room;
}

double meshArea(const BoxRoom& r) {
  double a = 2.0 * r.w * r.d + 2.0 * r.w * r.h + (r.missing_wall_x_hi ? 1.0 : 2.0) * r.d * r.h;
  if (r.box_hi.z > 0.0) {
    const dvec3 s = r.box_hi - r.box_lo;
    a += s.x * s.y + 2.0 * s.x * s.z + 2.0 * s.y * s.z;
  }
  return a;
}

EnvironmentMap constantMap(int width, glm::vec3 radiance, float confidence = 1.0f) {
  EnvironmentMap map;
  map.radiance = Image(width, width / 2, radiance);
  map.confidence = ScalarImage(width, width / 2, confidence);
  return map;
}

// Solid angle of the triangle a, b, c seen from the origin (Van Oosterom and Strackee).
double triangleSolidAngle(dvec3 a, dvec3 b, dvec3 c) {
  const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
  const double num = std::abs(glm::dot(a, glm::cross(b, c)));
  const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
  return 2.0 * std::atan2(num, den);
}

// Solid angle of a patch seen from `eye`, and the integral of the direction over it
// (Lambert's vector form: half the sum over edges of the edge angle times the edge plane's
// unit normal).
void patchIntegrals(const Patch& p, dvec3 eye, double* solid_angle, dvec3* direction_integral) {
  *solid_angle = 0.0;
  dvec3 phi(0.0);
  for (int i = 1; i + 1 < p.corner_count; ++i) {
    *solid_angle +=
        triangleSolidAngle(p.corners[0] - eye, p.corners[i] - eye, p.corners[i + 1] - eye);
  }
  for (int i = 0; i < p.corner_count; ++i) {
    const dvec3 a = glm::normalize(p.corners[i] - eye);
    const dvec3 b = glm::normalize(p.corners[(i + 1) % p.corner_count] - eye);
    const double angle = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
    phi += 0.5 * angle * glm::normalize(glm::cross(a, b));
  }
  if (glm::dot(phi, p.centre - eye) < 0.0) phi = -phi;
  *direction_integral = phi;
}

void expectFinite(const Observation& o) {
  for (const PatchObservation& p : o.patches) {
    ASSERT_TRUE(std::isfinite(p.visible_fraction) && std::isfinite(p.solid_angle_sr) &&
                std::isfinite(p.luminance_cv) && std::isfinite(p.view_cos) &&
                std::isfinite(p.radiance.x) && std::isfinite(p.radiance.y) &&
                std::isfinite(p.radiance.z));
  }
  ASSERT_TRUE(std::isfinite(o.missed_solid_angle_sr) && std::isfinite(o.unused_solid_angle_sr));
}

Observation observe(const PatchSet& set, const EnvironmentMap& map, dvec3 probe,
                    ObserveOptions options = {}) {
  Expected<RayScene> scene = buildPatchScene(set);
  EXPECT_TRUE(scene.ok());
  ProbePose pose;
  pose.centre_in_world = probe;
  Expected<Observation> o = observePatches(set, *scene, map, pose, options);
  EXPECT_TRUE(o.ok()) << (o.ok() ? "" : o.error().message);
  return o.ok() ? std::move(o).value() : Observation{};
}

// --- Options ---

TEST(PatchesTest, OptionsCheck) {
  EXPECT_TRUE(PatchOptions{}.check());
  EXPECT_TRUE(ObserveOptions{}.check());
  PatchOptions p;
  p.max_area_m2 = 0.0;
  EXPECT_FALSE(p.check());
  p = {};
  p.min_area_m2 = 1.0;  // above max_area_m2
  EXPECT_FALSE(p.check());
  p = {};
  p.max_area_m2 = std::nan("");
  EXPECT_FALSE(p.check());
  p = {};
  p.max_refine_levels = -1;
  EXPECT_FALSE(p.check());
  ObserveOptions o;
  o.visibility_samples = 0;
  EXPECT_FALSE(o.check());
  o = {};
  o.pixel_supersampling = 0;
  EXPECT_FALSE(o.check());
  const RoomMesh room = makeRoom({});
  EXPECT_THROW((void)subdivideFaces(room, p), PreconditionError);
}

// --- Subdivision ---

TEST(PatchesTest, SubdivisionConservesAreaAndRespectsTheThreshold) {
  BoxRoom r;
  r.box_lo = {2.0, 1.0, 0.0};
  r.box_hi = {2.5, 3.0, 0.5};
  const RoomMesh room = makeRoom(r);
  PatchOptions options;
  options.max_area_m2 = 0.05;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok()) << set.error().message;
  double sum = 0.0;
  for (const Patch& p : set->patches) {
    sum += p.area_m2;
    EXPECT_LE(p.area_m2, options.max_area_m2 * (1.0 + 1e-12));
    EXPECT_GT(p.area_m2, 0.0);
    EXPECT_EQ(p.level, 0);
    EXPECT_EQ(p.corner_count, 4);
    EXPECT_NEAR(glm::length(p.normal), 1.0, 1e-12);
    // Counter-clockwise seen from the front, normal as the face's.
    const dvec3 n = glm::cross(p.corners[1] - p.corners[0], p.corners[2] - p.corners[0]);
    EXPECT_GT(glm::dot(n, p.normal), 0.0);
    const auto& fn = room.mesh.normal(RoomPolyMesh::FaceHandle(p.face));
    EXPECT_NEAR(glm::dot(p.normal, dvec3(fn[0], fn[1], fn[2])), 1.0, 1e-12);
    EXPECT_EQ(p.material, room.mesh.property(room.material, RoomPolyMesh::FaceHandle(p.face)));
    EXPECT_EQ(p.primitive, room.mesh.property(room.primitive, RoomPolyMesh::FaceHandle(p.face)));
  }
  EXPECT_NEAR(sum, meshArea(r), 1e-9 * meshArea(r));
  EXPECT_NEAR(set->total_area_m2, meshArea(r), 1e-9 * meshArea(r));
  // The shell faces into the room: the floor's patches point up, the ceiling's down.
  for (const Patch& p : set->patches) {
    if (p.primitive == 0) {
      EXPECT_NEAR(p.normal.z, 1.0, 1e-12);
    }
    if (p.primitive == 1) {
      EXPECT_NEAR(p.normal.z, -1.0, 1e-12);
    }
  }
}

TEST(PatchesTest, RectangleBecomesAGridOfNearSquareCellsSharingCorners) {
  RoomMesh room;
  addRect(&room, {0, 0, 0}, {2, 0, 0}, {0, 1, 0}, 0, 7);  // 2 x 1 m
  room.mesh.update_face_normals();
  PatchOptions options;
  options.max_area_m2 = 0.05;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok()) << set.error().message;
  // Side sqrt(0.05) = 0.2236 m: 9 x 5 cells of 0.222 x 0.2 m.
  ASSERT_EQ(set->size(), 45);
  std::set<std::tuple<double, double, double>> distinct;
  for (const Patch& p : set->patches) {
    const double a = glm::length(p.corners[1] - p.corners[0]);
    const double b = glm::length(p.corners[3] - p.corners[0]);
    EXPECT_LE(std::max(a, b) / std::min(a, b), 1.2);
    EXPECT_NEAR(p.area_m2, 2.0 / 45.0, 1e-12);
    EXPECT_NEAR(p.centre.x,
                0.25 * (p.corners[0].x + p.corners[1].x + p.corners[2].x + p.corners[3].x), 1e-12);
    for (int k = 0; k < 4; ++k) {
      distinct.insert({p.corners[k].x, p.corners[k].y, p.corners[k].z});
    }
  }
  // Neighbours share their corners exactly: (9 + 1) x (5 + 1) grid points, no near-duplicates.
  EXPECT_EQ(distinct.size(), 60u);
  // The face's corners come out exactly.
  EXPECT_TRUE(distinct.count({2.0, 1.0, 0.0}));
  EXPECT_TRUE(distinct.count({0.0, 0.0, 0.0}));
}

TEST(PatchesTest, SplitPatchConservesAreaAndCorners) {
  RoomMesh room;
  addRect(&room, {0, 0, 0}, {0.3, 0.1, 0}, {0.05, 0.2, 0}, 0, 0);    // a parallelogram
  addPolygon(&room, {{1, 0, 0}, {1.4, 0, 0}, {1.1, 0.3, 0}}, 1, 1);  // a triangle
  room.mesh.update_face_normals();
  PatchOptions options;
  options.max_area_m2 = 1.0;  // one patch per face
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok()) << set.error().message;
  ASSERT_EQ(set->size(), 2);
  for (const Patch& parent : set->patches) {
    const auto children = splitPatch(parent);
    double area = 0.0;
    dvec3 moment(0.0);
    std::set<std::tuple<double, double, double>> child_corners;
    for (const Patch& c : children) {
      EXPECT_EQ(c.level, parent.level + 1);
      EXPECT_EQ(c.corner_count, parent.corner_count);
      EXPECT_EQ(c.face, parent.face);
      EXPECT_EQ(c.material, parent.material);
      EXPECT_NEAR(c.area_m2, parent.area_m2 / 4.0, 1e-12);
      area += c.area_m2;
      moment += c.area_m2 * c.centre;
      for (int k = 0; k < c.corner_count; ++k) {
        child_corners.insert({c.corners[k].x, c.corners[k].y, c.corners[k].z});
      }
    }
    EXPECT_NEAR(area, parent.area_m2, 1e-14);
    EXPECT_NEAR(glm::length(moment / area - parent.centre), 0.0, 1e-12);
    // Every parent corner is a child corner, exactly.
    for (int k = 0; k < parent.corner_count; ++k) {
      EXPECT_TRUE(
          child_corners.count({parent.corners[k].x, parent.corners[k].y, parent.corners[k].z}));
    }
    // A quad gives 9 distinct points, a triangle 6.
    EXPECT_EQ(child_corners.size(), parent.corner_count == 4 ? 9u : 6u);
  }
}

TEST(PatchesTest, TrianglesAndPolygonsSubdivide) {
  RoomMesh room;
  // A right triangle of area 1 and a convex pentagon (with a collinear corner on one edge).
  addPolygon(&room, {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}}, 0, 3);
  addPolygon(&room, {{5, 0, 0}, {6, 0, 0}, {7, 0, 0}, {7.5, 1, 0}, {6, 2, 0}, {5, 1, 0}}, 1, 4);
  room.mesh.update_face_normals();
  PatchOptions options;
  options.max_area_m2 = 0.05;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok()) << set.error().message;
  double tri = 0.0, pent = 0.0;
  int tri_count = 0;
  for (const Patch& p : set->patches) {
    EXPECT_EQ(p.corner_count, 3);
    EXPECT_LE(p.area_m2, options.max_area_m2);
    EXPECT_GT(
        glm::dot(glm::cross(p.corners[1] - p.corners[0], p.corners[2] - p.corners[0]), p.normal),
        0.0);
    if (p.primitive == 3) {
      tri += p.area_m2;
      ++tri_count;
    } else {
      pent += p.area_m2;
    }
  }
  // 1 -> 0.25 -> 0.0625 -> 0.015625: three 4-to-1 splits, 64 triangles.
  EXPECT_EQ(tri_count, 64);
  EXPECT_NEAR(tri, 1.0, 1e-12);
  // The pentagon (5, 0) (7, 0) (7.5, 1) (6, 2) (5, 1): shoelace area 3.5.
  EXPECT_NEAR(pent, 3.5, 1e-12);
  EXPECT_NEAR(set->total_area_m2, 4.5, 1e-12);
}

TEST(PatchesTest, BadFacesAndTooManyPatchesAreErrors) {
  {
    RoomMesh room;
    addPolygon(&room, {{0, 0, 0}, {2, 0, 0}, {0.5, 0.5, 0}, {0, 2, 0}}, 0, 42);  // dart
    room.mesh.update_face_normals();
    Expected<PatchSet> set = subdivideFaces(room, PatchOptions{});
    ASSERT_FALSE(set.ok());
    EXPECT_NE(set.error().message.find("not convex"), std::string::npos);
    EXPECT_NE(set.error().message.find("face 0 (primitive 42)"), std::string::npos)
        << set.error().message;
  }
  {
    RoomMesh room;
    addPolygon(&room, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.2}, {0, 1, 0}}, 0, 8);  // twisted
    room.mesh.update_face_normals();
    Expected<PatchSet> set = subdivideFaces(room, PatchOptions{});
    ASSERT_FALSE(set.ok());
    EXPECT_NE(set.error().message.find("not planar"), std::string::npos) << set.error().message;
    EXPECT_NE(set.error().message.find("primitive 8"), std::string::npos);
  }
  {
    const RoomMesh room = makeRoom({});
    PatchOptions options;
    options.max_area_m2 = 1e-4;
    options.min_area_m2 = 1e-5;
    options.max_patches = 10000;
    Expected<PatchSet> set = subdivideFaces(room, options);
    ASSERT_FALSE(set.ok());
    EXPECT_NE(set.error().message.find("max_patches = 10000"), std::string::npos)
        << set.error().message;
  }
}

// --- Observation ---

TEST(PatchesTest, ConstantMapInAnEmptyRoom) {
  const RoomMesh room = makeRoom({});
  PatchOptions options;
  options.max_area_m2 = 0.25;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok());
  const glm::vec3 L(0.3f, 0.5f, 2.0f);
  const Observation o = observe(*set, constantMap(256, L), {1.0, 2.125, 1.0});
  expectFinite(o);
  double solid = 0.0;
  int seen = 0;
  for (int i = 0; i < set->size(); ++i) {
    const PatchObservation& p = o.patches[static_cast<size_t>(i)];
    solid += p.solid_angle_sr;
    EXPECT_EQ(p.visible_fraction, 1.0) << "patch " << i;  // convex and empty
    EXPECT_GT(p.view_cos, 0.0);
    if (p.seen()) {
      ++seen;
      EXPECT_NEAR(p.radiance.x, L.x, 1e-6);
      EXPECT_NEAR(p.radiance.y, L.y, 1e-6);
      EXPECT_NEAR(p.radiance.z, L.z, 1e-6);
      EXPECT_NEAR(p.luminance_cv, 0.0, 1e-6);
    }
  }
  EXPECT_GT(seen, set->size() * 9 / 10);
  EXPECT_NEAR(solid, 4.0 * kPi, 1e-3 * 4.0 * kPi);
  EXPECT_NEAR(o.missed_solid_angle_sr, 0.0, 1e-9);  // closed: no leak along shared edges
  EXPECT_NEAR(o.unused_solid_angle_sr, 0.0, 1e-12);
  EXPECT_TRUE(o.warnings.empty());
}

TEST(PatchesTest, NegativeRadianceIsClampedAndRotationIsApplied) {
  const RoomMesh room = makeRoom({});
  PatchOptions options;
  options.max_area_m2 = 1.0;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok());
  // Upper half of the map bright, lower half slightly negative (lossy EXR).
  EnvironmentMap map = constantMap(128, glm::vec3(1.0f));
  for (int y = 32; y < 64; ++y) {
    for (int x = 0; x < 128; ++x) map.radiance.at(x, y) = glm::vec3(-0.01f);
  }
  Expected<RayScene> scene = buildPatchScene(*set);
  ASSERT_TRUE(scene.ok());
  ProbePose pose;
  pose.centre_in_world = {2.0, 2.0, 1.25};
  Expected<Observation> o = observePatches(*set, *scene, map, pose, ObserveOptions{});
  ASSERT_TRUE(o.ok());
  // Upside down: the probe's upper hemisphere looks at the floor.
  pose.world_from_probe = glm::dmat3(1, 0, 0, 0, -1, 0, 0, 0, -1);
  Expected<Observation> flipped = observePatches(*set, *scene, map, pose, ObserveOptions{});
  ASSERT_TRUE(flipped.ok());
  for (int i = 0; i < set->size(); ++i) {
    const Patch& p = set->patches[static_cast<size_t>(i)];
    if (p.primitive == 1) {  // ceiling
      EXPECT_NEAR(o->patches[static_cast<size_t>(i)].radiance.x, 1.0, 1e-6);
      EXPECT_NEAR(flipped->patches[static_cast<size_t>(i)].radiance.x, 0.0, 1e-12);
    }
    if (p.primitive == 0) {  // floor
      EXPECT_NEAR(o->patches[static_cast<size_t>(i)].radiance.x, 0.0, 1e-12);
      EXPECT_NEAR(flipped->patches[static_cast<size_t>(i)].radiance.x, 1.0, 1e-6);
    }
  }
}

TEST(PatchesTest, SolidAngleWeightingMatchesTheAnalyticPatchAverage) {
  const RoomMesh room = makeRoom({});
  PatchOptions options;
  options.max_area_m2 = 0.5;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok());
  // L = 1 + z of the direction (probe frame = world frame here).
  const int width = 512, height = 256;
  EnvironmentMap map = constantMap(width, glm::vec3(0.0f));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float z = latlong::directionFromPixel(x, y, width, height).z;
      map.radiance.at(x, y) = glm::vec3(1.0f + z, 2.0f, 1.0f - z);
    }
  }
  const dvec3 eye(1.0, 2.125, 1.0);
  ObserveOptions observe_options;
  observe_options.pixel_supersampling = 2;
  const Observation o = observe(*set, map, eye, observe_options);
  expectFinite(o);
  double worst_radiance = 0.0, worst_solid = 0.0;
  for (int i = 0; i < set->size(); ++i) {
    const Patch& p = set->patches[static_cast<size_t>(i)];
    const PatchObservation& po = o.patches[static_cast<size_t>(i)];
    double omega = 0.0;
    dvec3 phi(0.0);
    patchIntegrals(p, eye, &omega, &phi);
    if (omega < 0.04) continue;  // under ~1000 sub-rays: edge quantisation dominates
    const double expected = 1.0 + phi.z / omega;
    worst_radiance = std::max(worst_radiance, std::abs(po.radiance.x - expected));
    worst_solid = std::max(worst_solid, std::abs(po.solid_angle_sr - omega) / omega);
    EXPECT_NEAR(po.radiance.y, 2.0, 1e-6);
    EXPECT_NEAR(po.radiance.z, 2.0 - expected, 3e-3);
  }
  // Edge quantisation at 512 x 256 with 2 x 2 sub-rays (a 1024 x 512 ray grid): a patch of
  // 0.04 sr holds about 1200 sub-rays, some 140 of them on its outline, whose in-or-out errors
  // mostly cancel; the mean of a smooth L is far less sensitive than the solid angle.
  EXPECT_LT(worst_solid, 0.03) << worst_solid;
  EXPECT_LT(worst_radiance, 3e-3) << worst_radiance;
}

TEST(PatchesTest, BoxCastsAnAnalyticShadowOnTheFloor) {
  // Probe at (1, 2.125, 1); a box x in [2, 2.5], y in [2.125, 3.125], 0.5 high. The box's side
  // y = 2.125 contains the probe, so the shadow's edge on the floor is the line y = 2.125, and
  // the line from any floor point with x in [2.5, 4] to the probe passes below the box top at
  // x = 2.5 (z = (x - 2.5) / (x - 1) <= 0.5): the floor behind the box is hidden for
  // y in [2.125, 3.125].
  BoxRoom r;
  r.box_lo = {2.0, 2.125, 0.0};
  r.box_hi = {2.5, 3.125, 0.5};
  const RoomMesh room = makeRoom(r);
  PatchOptions options;
  options.max_area_m2 = 0.0625;  // 0.25 m cells on the floor
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok());
  const dvec3 eye(1.0, 2.125, 1.0);
  ObserveOptions observe_options;
  observe_options.visibility_samples = 16;  // 4 x 4: sample rows at 1/8, 3/8, 5/8, 7/8
  const Observation o = observe(*set, constantMap(256, glm::vec3(1.0f)), eye, observe_options);
  expectFinite(o);
  int hidden = 0, half = 0, grazing = 0;
  for (int i = 0; i < set->size(); ++i) {
    const Patch& p = set->patches[static_cast<size_t>(i)];
    const PatchObservation& po = o.patches[static_cast<size_t>(i)];
    if (p.primitive == 0) {
      const double x = p.centre.x, y = p.centre.y;
      if (x > 2.5 && y > 2.25 && y < 3.0) {  // wholly behind the box
        EXPECT_EQ(po.visible_fraction, 0.0) << x << " " << y;
        EXPECT_FALSE(po.seen());
        EXPECT_EQ(po.pixels, 0);
        ++hidden;
      } else if (x > 2.5 && y > 2.0 && y < 2.25) {  // the shadow edge runs through its middle
        EXPECT_NEAR(po.visible_fraction, 0.5, 1e-12) << x << " " << y;
        ++half;
      } else if (x > 2.0 && x < 2.5 && y > 2.25 && y < 3.0) {  // under the box
        EXPECT_EQ(po.visible_fraction, 0.0);
        EXPECT_EQ(po.solid_angle_sr, 0.0);
      } else if (x < 2.0 || y < 2.0) {  // in front of the box, on the probe's side
        EXPECT_EQ(po.visible_fraction, 1.0) << x << " " << y;
      }
    }
    // The box's side in the probe's plane is seen only edge-on: view_cos 0, never NaN.
    if (p.primitive == 10 && std::abs(p.normal.y + 1.0) < 1e-12) {
      EXPECT_NEAR(po.view_cos, 0.0, 1e-12);
      EXPECT_EQ(po.visible_fraction, 0.0);
      ++grazing;
    }
    // No face of the box looks down (its bottom is not modelled).
    if (p.primitive == 10) {
      EXPECT_GT(p.normal.z, -0.5);
    }
  }
  EXPECT_EQ(hidden, 6 * 3);
  EXPECT_EQ(half, 6);
  EXPECT_GT(grazing, 0);
}

TEST(PatchesTest, ConfidenceZeroEverywhereLeavesEveryPatchUnseen) {
  const RoomMesh room = makeRoom({});
  PatchOptions options;
  options.max_area_m2 = 0.5;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok());
  const Observation o =
      observe(*set, constantMap(64, glm::vec3(1.0f), 0.0f), {1.0, 2.0, 1.0}, ObserveOptions{});
  expectFinite(o);
  EXPECT_NEAR(o.unused_solid_angle_sr, 4.0 * kPi, 1e-9);
  EXPECT_EQ(o.missed_solid_angle_sr, 0.0);
  for (const PatchObservation& p : o.patches) {
    EXPECT_FALSE(p.seen());
    EXPECT_EQ(p.pixels, 0);
    EXPECT_EQ(p.radiance, glm::dvec3(0.0));
    EXPECT_EQ(p.visible_fraction, 1.0);  // visibility does not depend on the pixels
  }
}

TEST(PatchesTest, ProbeOutsideTheRoomIsAClearError) {
  const RoomMesh room = makeRoom({});
  Expected<PatchSet> set = subdivideFaces(room, PatchOptions{});
  ASSERT_TRUE(set.ok());
  Expected<RayScene> scene = buildPatchScene(*set);
  ASSERT_TRUE(scene.ok());
  ProbePose pose;
  pose.centre_in_world = {-1.0, 2.0, 1.0};  // behind the wall x = 0
  Expected<Observation> o =
      observePatches(*set, *scene, constantMap(64, glm::vec3(1.0f)), pose, ObserveOptions{});
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.error().message.find("not inside the room"), std::string::npos) << o.error().message;
  EXPECT_NE(o.error().message.find("behind a wall"), std::string::npos);
  // An empty map.
  pose.centre_in_world = {1.0, 2.0, 1.0};
  Expected<Observation> empty = observePatches(*set, *scene, EnvironmentMap{}, pose, {});
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("empty"), std::string::npos);
}

TEST(PatchesTest, OpenRoomWarnsWithTheMissedFraction) {
  BoxRoom r;
  r.missing_wall_x_hi = true;
  const RoomMesh room = makeRoom(r);
  PatchOptions options;
  options.max_area_m2 = 0.5;
  Expected<PatchSet> set = subdivideFaces(room, options);
  ASSERT_TRUE(set.ok());
  const dvec3 eye(1.0, 2.0, 1.0);
  ObserveOptions observe_options;
  observe_options.pixel_supersampling = 2;
  const Observation o = observe(*set, constantMap(256, glm::vec3(1.0f)), eye, observe_options);
  expectFinite(o);
  // The missing wall's solid angle from the probe.
  Patch wall;
  wall.corner_count = 4;
  wall.corners = {dvec3(4, 0, 0), dvec3(4, 0, 2.5), dvec3(4, 4, 2.5), dvec3(4, 4, 0)};
  wall.centre = {4, 2, 1.25};
  double omega = 0.0;
  dvec3 phi;
  patchIntegrals(wall, eye, &omega, &phi);
  EXPECT_NEAR(o.missed_solid_angle_sr, omega, 0.01 * omega);
  ASSERT_FALSE(o.warnings.empty());
  EXPECT_NE(o.warnings[0].find("% of the probe's view hits no face"), std::string::npos)
      << o.warnings[0];
  // The warning starts with the percentage, to one decimal.
  EXPECT_NEAR(std::stod(o.warnings[0]), 100.0 * omega / (4.0 * kPi), 0.11) << o.warnings[0];
}

TEST(PatchesTest, CancelReturnsTheCancelledError) {
  const RoomMesh room = makeRoom({});
  const EnvironmentMap map = constantMap(128, glm::vec3(1.0f));
  ProbePose pose;
  pose.centre_in_world = {1.0, 2.0, 1.0};
  for (int stop_at : {0, 3}) {
    int calls = 0;
    const ProgressFn progress = [&](double fraction, std::string_view stage) {
      EXPECT_GE(fraction, 0.0);
      EXPECT_LE(fraction, 1.0);
      EXPECT_EQ(stage, "observing patches");
      return calls++ < stop_at;
    };
    Expected<ObservedPatches> o =
        subdivideAndObserve(room, map, pose, PatchOptions{}, ObserveOptions{}, progress);
    ASSERT_FALSE(o.ok());
    EXPECT_EQ(o.error().message, kCancelledMessage);
  }
  // Not cancelled: progress rises to 1.
  double last = -1.0;
  bool monotone = true;
  Expected<ObservedPatches> o = subdivideAndObserve(
      room, map, pose, PatchOptions{}, ObserveOptions{}, [&](double f, std::string_view) {
        monotone = monotone && f >= last;
        last = f;
        return true;
      });
  ASSERT_TRUE(o.ok()) << o.error().message;
  EXPECT_TRUE(monotone);
  EXPECT_EQ(last, 1.0);
}

TEST(PatchesTest, RefinementSplitsOnlyAroundALamp) {
  const RoomMesh room = makeRoom({});
  // A lamp on the wall x = 4: y in [1.9, 2.3], z in [1.6, 2.0], radiance 50; elsewhere 1.
  const dvec3 eye(1.0, 2.125, 1.0);
  const int width = 512, height = 256;
  EnvironmentMap map = constantMap(width, glm::vec3(1.0f));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const dvec3 d(latlong::directionFromPixel(x, y, width, height));
      if (d.x <= 0.0) continue;
      const dvec3 q = eye + d * ((4.0 - eye.x) / d.x);
      if (q.y >= 1.9 && q.y <= 2.3 && q.z >= 1.6 && q.z <= 2.0) {
        map.radiance.at(x, y) = glm::vec3(50.0f);
      }
    }
  }
  PatchOptions options;
  options.max_area_m2 = 0.0625;
  options.min_area_m2 = 0.003;
  options.max_refine_levels = 3;
  ProbePose pose;
  pose.centre_in_world = eye;
  Expected<ObservedPatches> o = subdivideAndObserve(room, map, pose, options, ObserveOptions{});
  ASSERT_TRUE(o.ok()) << o.error().message;
  expectFinite(o->observation);
  ASSERT_EQ(o->observation.patches.size(), o->patches.patches.size());
  std::map<int, int> levels;
  double area = 0.0;
  for (const Patch& p : o->patches.patches) {
    ++levels[p.level];
    area += p.area_m2;
    EXPECT_GE(p.area_m2, options.min_area_m2);
    if (p.level > 0) {
      // Only on the lamp's wall, and only near the lamp's outline.
      EXPECT_EQ(p.primitive, 3);
      EXPECT_NEAR(p.centre.y, 2.1, 0.45);
      EXPECT_NEAR(p.centre.z, 1.8, 0.45);
    }
  }
  EXPECT_NEAR(area, o->patches.total_area_m2, 1e-9 * area);
  EXPECT_GT(levels[1], 0);
  EXPECT_GT(levels[2], 0);
  EXPECT_GT(o->patches.refined, 0);
  // Each split turns one patch into four.
  const Expected<PatchSet> coarse = subdivideFaces(room, options);
  ASSERT_TRUE(coarse.ok());
  EXPECT_EQ(o->patches.size(), coarse->size() + 3 * o->patches.refined);
  // Patches wholly inside the lamp see 50, flat ones 1.
  for (int i = 0; i < o->patches.size(); ++i) {
    const PatchObservation& po = o->observation.patches[static_cast<size_t>(i)];
    if (po.seen() && po.luminance_cv < 1e-6) {
      EXPECT_TRUE(std::abs(po.radiance.x - 1.0) < 1e-5 || std::abs(po.radiance.x - 50.0) < 1e-4)
          << po.radiance.x;
    }
  }
  // The scene holds the refined patches (ids index them).
  const RayHit hit = o->scene.intersect(glm::vec3(eye), glm::vec3(3.0f, 0.175f, 0.8f));
  ASSERT_TRUE(hit.hit());
  EXPECT_LT(hit.id, o->patches.size());
  EXPECT_GT(o->patches.patches[static_cast<size_t>(hit.id)].level, 0);
}

}  // namespace
}  // namespace relume
