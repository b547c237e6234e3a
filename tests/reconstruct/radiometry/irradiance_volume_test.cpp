// The irradiance volume (reconstruct/radiometry/irradiance_volume.h, paper section 4.1) on rooms
// whose irradiance is known: a white furnace (uniform radiosity B gives E = B for every normal), a
// small square lamp in an otherwise black room (against the exact order-2 SH projection of its
// radiance, computed here by a fine quadrature over the lamp, and against Lambert's polygon
// formula, which SH9 cannot match exactly: that error is reported), the important/unimportant
// split, trilinear lookup on a hand-made volume, points inside furniture, errors, cancel and
// determinism.
#include "reconstruct/radiometry/irradiance_volume.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "support/test_support.h"

namespace relume {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

// Triangles and their ids for RayScene::build.
struct Mesh {
  std::vector<glm::vec3> vertices;
  std::vector<int> ids;

  // A planar quad a, b, c, d (in order around it), facing `normal`.
  void quad(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 d, const glm::dvec3& normal,
            int id) {
    if (glm::dot(glm::cross(b - a, c - a), normal) < 0.0) std::swap(b, d);
    for (const glm::dvec3& v : {a, b, c, a, c, d}) vertices.emplace_back(v);
    ids.push_back(id);
    ids.push_back(id);
  }

  // An axis-aligned box; faces point inward (a room) or outward (furniture). Face ids are
  // first_id + 0..5 in the order -z, +z, -x, +x, -y, +y.
  void box(const glm::dvec3& lo, const glm::dvec3& hi, bool inward, int first_id) {
    const double s = inward ? 1.0 : -1.0;
    quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z}, {0, 0, s},
         first_id + 0);
    quad({lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}, {0, 0, -s},
         first_id + 1);
    quad({lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {lo.x, lo.y, hi.z}, {s, 0, 0},
         first_id + 2);
    quad({hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}, {-s, 0, 0},
         first_id + 3);
    quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}, {0, s, 0},
         first_id + 4);
    quad({lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}, {0, -s, 0},
         first_id + 5);
  }

  RayScene scene() const {
    Expected<RayScene> s = RayScene::build(vertices, ids);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return std::move(s).value();
  }
};

const glm::dvec3 kRoomMin(0.0, 0.0, 0.0), kRoomMax(3.0, 3.0, 2.5);

// The room's six faces get ids 0..5; a 0.5 m square lamp 1 cm below the ceiling's centre, facing
// down, gets id 6.
constexpr int kLampId = 6;
constexpr double kLampHalf = 0.25, kLampZ = 2.49;
const glm::dvec3 kLampCentre(1.5, 1.5, kLampZ);
std::array<glm::dvec3, 4> lampCorners() {
  return {kLampCentre + glm::dvec3(-kLampHalf, -kLampHalf, 0),
          kLampCentre + glm::dvec3(kLampHalf, -kLampHalf, 0),
          kLampCentre + glm::dvec3(kLampHalf, kLampHalf, 0),
          kLampCentre + glm::dvec3(-kLampHalf, kLampHalf, 0)};
}
Mesh roomWithLamp() {
  Mesh m;
  m.box(kRoomMin, kRoomMax, /*inward=*/true, 0);
  const auto c = lampCorners();
  m.quad(c[0], c[1], c[2], c[3], {0, 0, -1}, kLampId);
  return m;
}

// The real SH basis written out again here (not the code under test's): (l,m) order of the
// header.
std::array<double, 9> basis(const glm::dvec3& d) {
  return {0.5 * std::sqrt(1.0 / kPi),
          std::sqrt(3.0 / (4.0 * kPi)) * d.y,
          std::sqrt(3.0 / (4.0 * kPi)) * d.z,
          std::sqrt(3.0 / (4.0 * kPi)) * d.x,
          0.5 * std::sqrt(15.0 / kPi) * d.x * d.y,
          0.5 * std::sqrt(15.0 / kPi) * d.y * d.z,
          0.25 * std::sqrt(5.0 / kPi) * (3.0 * d.z * d.z - 1.0),
          0.5 * std::sqrt(15.0 / kPi) * d.x * d.z,
          0.25 * std::sqrt(15.0 / kPi) * (d.x * d.x - d.y * d.y)};
}
constexpr std::array<double, 9> kBand = {kPi,     2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4,
                                         kPi / 4, kPi / 4,     kPi / 4,     kPi / 4};

// The exact SH9 irradiance coefficients of the lamp (radiance L) seen from p: its radiance's
// projection by a 400x400 midpoint quadrature over the lamp's area (dw = dA cos / r^2), times the
// cosine's band factors. Returned for one channel (grey lamp).
std::array<double, 9> lampSH(const glm::dvec3& p, double radiance) {
  std::array<double, 9> c{};
  const int g = 400;
  const double cell = 2.0 * kLampHalf / g;
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      const glm::dvec3 q = kLampCentre + glm::dvec3(-kLampHalf + (i + 0.5) * cell,
                                                    -kLampHalf + (j + 0.5) * cell, 0.0);
      const glm::dvec3 d = q - p;
      const double r2 = glm::dot(d, d);
      const glm::dvec3 w = d / std::sqrt(r2);
      const double dw = cell * cell * w.z / r2;  // lamp normal (0,0,-1): cos = -(-w.z)
      const auto y = basis(w);
      for (size_t k = 0; k < 9; ++k) c[k] += radiance * y[k] * dw;
    }
  }
  for (size_t k = 0; k < 9; ++k) c[k] *= kBand[k];
  return c;
}
double evalSH(const std::array<double, 9>& c, const glm::dvec3& n) {
  const auto y = basis(n);
  double e = 0.0;
  for (size_t k = 0; k < 9; ++k) e += c[k] * y[k];
  return e;
}

// Lambert's formula for the irradiance from a uniformly emitting polygon lying entirely above the
// normal's horizon: E = L/2 |sum_i acos(v_i . v_i+1) n . normalize(v_i x v_i+1)|.
double polygonIrradiance(const glm::dvec3& p, const glm::dvec3& n, double radiance) {
  const auto c = lampCorners();
  double sum = 0.0;
  for (size_t i = 0; i < 4; ++i) {
    const glm::dvec3 a = glm::normalize(c[i] - p), b = glm::normalize(c[(i + 1) % 4] - p);
    sum += std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) *
           glm::dot(n, glm::normalize(glm::cross(a, b)));
  }
  return 0.5 * radiance * std::abs(sum);
}
bool lampAboveHorizon(const glm::dvec3& p, const glm::dvec3& n) {
  for (const glm::dvec3& c : lampCorners()) {
    if (glm::dot(c - p, n) <= 0.0) return false;
  }
  return true;
}

std::vector<glm::dvec3> testNormals() {
  std::vector<glm::dvec3> n = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},     {0, -1, 0},  {0, 0, 1},
                               {0, 0, -1}, {1, 1, 1},  {-1, 2, -0.5}, {0.3, -1, 2}};
  for (glm::dvec3& v : n) v = glm::normalize(v);
  return n;
}

IrradianceVolumeOptions smallOptions(int resolution, int rays) {
  IrradianceVolumeOptions o;
  o.resolution_x = o.resolution_y = o.resolution_z = resolution;
  o.rays_per_point = rays;
  return o;
}

TEST(IrradianceSH, BasisIsOrthonormalAndConstantRadianceGivesPiL) {
  // Orthonormality of evaluateIrradianceSH's basis (unit coefficient vectors) by a fine midpoint
  // quadrature over (cos theta, phi): checks all nine constants and their order.
  const int g = 200;
  double gram[9][9] = {};
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      const double ct = 1.0 - 2.0 * (i + 0.5) / g, st = std::sqrt(1.0 - ct * ct);
      const double phi = 2.0 * kPi * (j + 0.5) / g;
      const glm::dvec3 d(st * std::cos(phi), st * std::sin(phi), ct);
      double y[9];
      for (int k = 0; k < 9; ++k) {
        IrradianceSH e{};
        for (auto& c : e) c = glm::vec3(0.0f);
        e[static_cast<size_t>(k)] = glm::vec3(1.0f);
        y[k] = evaluateIrradianceSH(e, d).x;
        EXPECT_NEAR(y[k], basis(d)[static_cast<size_t>(k)], 1e-5);
      }
      for (int a = 0; a < 9; ++a) {
        for (int b = 0; b < 9; ++b) gram[a][b] += y[a] * y[b] * 4.0 * kPi / (g * g);
      }
    }
  }
  for (int a = 0; a < 9; ++a) {
    for (int b = 0; b < 9; ++b) EXPECT_NEAR(gram[a][b], a == b ? 1.0 : 0.0, 2e-3) << a << "," << b;
  }
  // Radiance L everywhere: E_00 = pi * 4 pi L Y_00, so E(n) = pi L for every normal.
  IrradianceSH sh{};
  for (auto& c : sh) c = glm::vec3(0.0f);
  const double radiance = 0.7;
  sh[0] = glm::vec3(static_cast<float>(kPi * 4.0 * kPi * radiance * basis({0, 0, 1})[0]));
  for (const glm::dvec3& n : testNormals()) {
    EXPECT_NEAR(evaluateIrradianceSH(sh, n).y, kPi * radiance, 1e-5);
  }
}

// A small source of radiance L and solid angle w: its irradiance max(cos, 0) L w projected on
// order 2 is L w (1/4 + 1/2 cos + 5/16 P2(cos)), P2(c) = (3 c^2 - 1) / 2: 17/16 L w facing it,
// 1/16 facing away, 1/4 - 5/32 sideways; two sources add.
TEST(IrradianceSH, ASmallSourceGivesItsOrderTwoCosine) {
  IrradianceSH sh{};
  for (auto& c : sh) c = glm::vec3(0.0f);
  const glm::dvec3 w = glm::normalize(glm::dvec3(0.3, -0.4, 0.8));
  const double lw = 0.05;
  addSmallSourceSH(w, glm::dvec3(lw), &sh);
  EXPECT_NEAR(evaluateIrradianceSH(sh, w).x, 17.0 / 16.0 * lw, 1e-6);
  EXPECT_NEAR(evaluateIrradianceSH(sh, -w).x, 1.0 / 16.0 * lw, 1e-6);
  const glm::dvec3 side = glm::normalize(glm::cross(w, glm::dvec3(1, 0, 0)));
  EXPECT_NEAR(evaluateIrradianceSH(sh, side).x, (0.25 - 5.0 / 32.0) * lw, 1e-6);
  addSmallSourceSH(-w, glm::dvec3(lw), &sh);
  EXPECT_NEAR(evaluateIrradianceSH(sh, w).x, 18.0 / 16.0 * lw, 1e-6);
}

TEST(IrradianceVolume, FurnaceGivesTheRadiosityForEveryNormal) {
  Mesh room;
  room.box(kRoomMin, kRoomMax, true, 0);
  const RayScene scene = room.scene();
  const glm::dvec3 b(2.0, 1.0, 0.5);
  const std::vector<glm::dvec3> radiosity(6, b);
  const Expected<IrradianceVolume> v =
      computeIrradianceVolume(scene, radiosity, {}, kRoomMin, kRoomMax, smallOptions(4, 1024));
  ASSERT_TRUE(v.ok()) << v.error().message;
  EXPECT_EQ(v->nx, 4);
  EXPECT_EQ(v->all.size(), 64u);
  EXPECT_EQ(v->rays_cast, 64 * 1024);
  EXPECT_TRUE(v->warnings.empty());
  double worst = 0.0;
  for (int z = 0; z < 4; ++z) {
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        EXPECT_EQ(v->invalid[static_cast<size_t>(v->index(x, y, z))], 0);
        for (const glm::dvec3& n : testNormals()) {
          for (bool unimportant : {false, true}) {
            const glm::dvec3 e(v->irradiance(v->point(x, y, z), n, unimportant));
            for (int c = 0; c < 3; ++c) {
              EXPECT_NEAR(e[c], b[c], 0.01 * b[c]) << "point " << x << y << z << " channel " << c;
              worst = std::max(worst, std::abs(e[c] / b[c] - 1.0));
            }
          }
        }
      }
    }
  }
  test::reportMeasured("furnace_worst_relative_error_4cubed_1024rays", worst);
  // An odd number of strata (31^2 rays: the middle row is not mirrored) is as good.
  const Expected<IrradianceVolume> odd =
      computeIrradianceVolume(scene, radiosity, {}, kRoomMin, kRoomMax, smallOptions(3, 950));
  ASSERT_TRUE(odd.ok());
  EXPECT_EQ(odd->rays_cast, 27 * 961);
  for (int i = 0; i < 27; ++i) {
    for (const glm::dvec3& n : testNormals()) {
      EXPECT_NEAR(odd->irradiance(odd->point(i % 3, (i / 3) % 3, i / 9), n).x, b.x, 0.015 * b.x);
    }
  }
  // The grid spans the room less the inset.
  EXPECT_NEAR(v->origin.x, 0.05, 1e-12);
  EXPECT_NEAR(v->point(3, 3, 3).z, 2.45, 1e-12);
}

// The lamp scene: only the lamp emits (B1), the room's faces are black.
struct LampCase {
  double b_lamp = 10.0;
  RayScene scene = roomWithLamp().scene();
  glm::dvec3 bounds_min{0.9, 0.9, 0.8}, bounds_max{2.1, 2.1, 1.8};
  IrradianceVolumeOptions options() const {
    IrradianceVolumeOptions o;
    o.resolution_x = 3;
    o.resolution_y = 3;
    o.resolution_z = 2;
    o.rays_per_point = 16384;
    o.inset_m = 0.0;
    return o;
  }
};

TEST(IrradianceVolume, SmallLampMatchesItsExactSHProjection) {
  const LampCase lamp;
  std::vector<glm::dvec3> radiosity(7, glm::dvec3(0.0));
  radiosity[kLampId] = glm::dvec3(lamp.b_lamp);
  const Expected<IrradianceVolume> v = computeIrradianceVolume(
      lamp.scene, radiosity, {}, lamp.bounds_min, lamp.bounds_max, lamp.options());
  ASSERT_TRUE(v.ok()) << v.error().message;
  const double radiance = lamp.b_lamp / kPi;
  double worst_mc = 0.0, worst_sh9_facing = 0.0, worst_sh9_any = 0.0, signed_sum = 0.0;
  int samples = 0;
  for (int z = 0; z < v->nz; ++z) {
    for (int y = 0; y < v->ny; ++y) {
      for (int x = 0; x < v->nx; ++x) {
        const glm::dvec3 p = v->point(x, y, z);
        const std::array<double, 9> exact_sh = lampSH(p, radiance);
        const glm::dvec3 facing = glm::normalize(kLampCentre - p);
        // The scale of this point's irradiance: what the normal facing the lamp receives.
        const double scale = polygonIrradiance(p, facing, radiance);
        std::vector<glm::dvec3> normals = testNormals();
        normals.push_back(facing);
        for (const glm::dvec3& n : normals) {
          const double e = v->irradiance(p, n).x;
          const double e_sh = std::max(0.0, evalSH(exact_sh, n));
          // Monte Carlo error of 16384 uniform stratified rays on a lamp of 0.07-0.25 sr
          // (~100-300 rays hit it; the error comes from the strata its outline cuts): measured
          // worst 5.8% of the lamp's irradiance here; the mean below shows no bias.
          EXPECT_NEAR(e, e_sh, 0.10 * scale)
              << "point " << x << y << z << " normal " << n.x << "," << n.y << "," << n.z;
          worst_mc = std::max(worst_mc, std::abs(e - e_sh) / scale);
          signed_sum += (e - e_sh) / scale;
          ++samples;
          if (lampAboveHorizon(p, n)) {
            const double exact = polygonIrradiance(p, n, radiance);
            worst_sh9_any = std::max(worst_sh9_any, std::abs(e_sh - exact) / scale);
          }
        }
        // SH9 against Lambert's exact formula for the normal facing the lamp: a small bright
        // source is beyond order 2 (a point source would read 4.25/4 = +6%); loose bound.
        const double exact = polygonIrradiance(p, facing, radiance);
        const double sh9 = evalSH(exact_sh, facing);
        EXPECT_NEAR(sh9, exact, 0.25 * exact);
        worst_sh9_facing = std::max(worst_sh9_facing, std::abs(sh9 / exact - 1.0));
        // And the volume against the exact formula, within the SH9 bound plus the MC error.
        EXPECT_NEAR(v->irradiance(p, facing).x, exact, 0.30 * exact);
      }
    }
  }
  EXPECT_LT(std::abs(signed_sum / samples), 0.01);  // unbiased: independent errors average out
  test::reportMeasured("lamp_volume_vs_exact_sh9_worst_relative_to_facing_E", worst_mc);
  test::reportMeasured("lamp_volume_vs_exact_sh9_mean_signed_relative_to_facing_E",
                       signed_sum / samples);
  test::reportMeasured("lamp_sh9_vs_lambert_worst_relative_error_facing_normal", worst_sh9_facing);
  test::reportMeasured("lamp_sh9_vs_lambert_worst_error_relative_to_facing_E_any_normal",
                       worst_sh9_any);
}

TEST(IrradianceVolume, UnimportantLeavesOutTheImportantLights) {
  const LampCase lamp;
  const double b0 = 1.0;
  std::vector<glm::dvec3> walls_and_lamp(7, glm::dvec3(b0));
  walls_and_lamp[kLampId] = glm::dvec3(lamp.b_lamp);
  std::vector<uint8_t> important(7, 0);
  important[kLampId] = 1;
  std::vector<glm::dvec3> walls_only = walls_and_lamp, lamp_only(7, glm::dvec3(0.0));
  walls_only[kLampId] = glm::dvec3(0.0);
  lamp_only[kLampId] = glm::dvec3(lamp.b_lamp);
  IrradianceVolumeOptions o = lamp.options();
  o.rays_per_point = 4096;
  const auto run = [&](const std::vector<glm::dvec3>& b, const std::vector<uint8_t>& imp) {
    Expected<IrradianceVolume> v =
        computeIrradianceVolume(lamp.scene, b, imp, lamp.bounds_min, lamp.bounds_max, o);
    EXPECT_TRUE(v.ok()) << v.error().message;
    return std::move(v).value();
  };
  const IrradianceVolume split = run(walls_and_lamp, important);
  const IrradianceVolume walls = run(walls_only, {});
  const IrradianceVolume lamp_alone = run(lamp_only, {});
  const double radiance = lamp.b_lamp / kPi;
  for (size_t i = 0; i < split.all.size(); ++i) {
    for (size_t k = 0; k < 9; ++k) {
      // The same rays (same seed): `unimportant` is exactly the walls-only volume, and `all` is
      // the sum of the two parts up to float rounding.
      EXPECT_EQ(split.unimportant[i][k], walls.all[i][k]);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(split.all[i][k][c], walls.all[i][k][c] + lamp_alone.all[i][k][c], 1e-4);
      }
    }
  }
  // Physically: the walls-only light is the furnace's B0 less the part of the ceiling the lamp
  // hides, i.e. B0 - (B0 / B1) * lamp irradiance (same solid angle), in SH9.
  for (int z = 0; z < split.nz; ++z) {
    for (int y = 0; y < split.ny; ++y) {
      for (int x = 0; x < split.nx; ++x) {
        const glm::dvec3 p = split.point(x, y, z);
        const std::array<double, 9> lamp_sh = lampSH(p, radiance);
        for (const glm::dvec3& n : testNormals()) {
          const double expected = b0 - (b0 / lamp.b_lamp) * evalSH(lamp_sh, n);
          EXPECT_NEAR(split.irradiance(p, n, true).x, expected, 0.01 * b0);
        }
        EXPECT_GT(split.irradiance(p, {0, 0, 1}, false).x,
                  split.irradiance(p, {0, 0, 1}, true).x + 0.1);
      }
    }
  }
}

// A volume filled by hand: coefficient 0 and 3 (the x-linear band-1 term) linear in position.
IrradianceVolume linearVolume() {
  IrradianceVolume v;
  v.origin = {1.0, 2.0, 3.0};
  v.spacing = {0.5, 1.0, 2.0};
  v.nx = 3;
  v.ny = 4;
  v.nz = 2;
  const size_t count = static_cast<size_t>(v.nx * v.ny * v.nz);
  v.all.resize(count);
  v.unimportant.resize(count);
  v.invalid.assign(count, 0);
  for (int z = 0; z < v.nz; ++z) {
    for (int y = 0; y < v.ny; ++y) {
      for (int x = 0; x < v.nx; ++x) {
        const glm::dvec3 p = v.point(x, y, z);
        IrradianceSH sh{};
        for (auto& c : sh) c = glm::vec3(0.0f);
        sh[0] = glm::vec3(10.0 + p.x + 2.0 * p.y - p.z, 20.0 - p.x, 5.0 + 0.5 * p.z);
        sh[3] = glm::vec3(0.5 * p.y, 1.0, 0.0);
        const size_t i = static_cast<size_t>(v.index(x, y, z));
        v.all[i] = sh;
        sh[0] *= 0.5f;
        v.unimportant[i] = sh;
      }
    }
  }
  return v;
}
glm::dvec3 linearIrradiance(const glm::dvec3& p, const glm::dvec3& n, bool unimportant) {
  const double y0 = 0.282095, y1 = 0.488603;
  const glm::dvec3 c0(10.0 + p.x + 2.0 * p.y - p.z, 20.0 - p.x, 5.0 + 0.5 * p.z);
  const glm::dvec3 c3(0.5 * p.y, 1.0, 0.0);
  return (unimportant ? 0.5 : 1.0) * c0 * y0 + c3 * (y1 * n.x);
}

TEST(IrradianceVolume, TrilinearLookupIsExactForLinearCoefficientsAndClampsToTheBox) {
  const IrradianceVolume v = linearVolume();
  const glm::dvec3 lo = v.origin, hi = v.point(v.nx - 1, v.ny - 1, v.nz - 1);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.6, -0.3, 0.7));
  uint64_t state = 12345;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 p = lo + (hi - lo) * glm::dvec3(next(), next(), next());
    for (bool unimportant : {false, true}) {
      const glm::dvec3 got(v.irradiance(p, n, unimportant));
      const glm::dvec3 want = linearIrradiance(p, n, unimportant);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-4 * std::abs(want[c]) + 1e-5);
    }
  }
  // On the grid's upper faces (the last cell's far corner) and outside: the clamped point.
  for (const glm::dvec3& p : {hi, hi + glm::dvec3(5.0, 1.0, 3.0), lo - glm::dvec3(1.0, 7.0, 0.5),
                              glm::dvec3(1.7, -10.0, 100.0)}) {
    const glm::dvec3 clamped = glm::clamp(p, lo, hi);
    const glm::dvec3 got(v.irradiance(p, n));
    const glm::dvec3 want = linearIrradiance(clamped, n, false);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-4 * std::abs(want[c]) + 1e-5);
  }
}

TEST(IrradianceVolume, NegativeSHRingingIsClampedToZero) {
  IrradianceVolume v = linearVolume();
  for (IrradianceSH& sh : v.all) {
    sh[0] = glm::vec3(1.0f);
    sh[3] = glm::vec3(10.0f);  // E = 0.28 + 4.9 n.x: negative for normals towards -x
  }
  const glm::vec3 e = v.irradiance(v.point(1, 1, 0), {-1, 0, 0});
  EXPECT_EQ(e, glm::vec3(0.0f));
  EXPECT_GT(v.irradiance(v.point(1, 1, 0), {1, 0, 0}).x, 5.0f);
}

TEST(IrradianceVolume, PointsInsideFurnitureAreFilledFromTheirNeighbours) {
  Mesh m;
  m.box(kRoomMin, kRoomMax, true, 0);
  // A 1.8 x 1.8 x 1.0 m box on the floor: with 8 x 8 x 4 points, a 4 x 4 x 2 block lies inside
  // it (the central 2 x 2 of its bottom layer touches no valid point, so filling takes passes).
  m.box({0.6, 0.6, 0.0}, {2.4, 2.4, 1.0}, false, 6);
  const RayScene scene = m.scene();
  std::vector<glm::dvec3> radiosity;
  for (int s = 0; s < 12; ++s) radiosity.emplace_back(0.2 + 0.1 * s, 1.0, 2.0 - 0.1 * s);
  IrradianceVolumeOptions o = smallOptions(8, 256);
  o.resolution_z = 4;
  const Expected<IrradianceVolume> v =
      computeIrradianceVolume(scene, radiosity, {}, kRoomMin, kRoomMax, o);
  ASSERT_TRUE(v.ok()) << v.error().message;
  const auto inside = [](const glm::dvec3& p) {
    return p.x > 0.6 && p.x < 2.4 && p.y > 0.6 && p.y < 2.4 && p.z < 1.0;
  };
  int invalid = 0;
  float valid_min = 1e30f, valid_max = -1e30f;
  for (int z = 0; z < v->nz; ++z) {
    for (int y = 0; y < v->ny; ++y) {
      for (int x = 0; x < v->nx; ++x) {
        const size_t i = static_cast<size_t>(v->index(x, y, z));
        EXPECT_EQ(v->invalid[i] != 0, inside(v->point(x, y, z))) << x << y << z;
        invalid += v->invalid[i];
        if (!v->invalid[i]) {
          valid_min = std::min(valid_min, v->all[i][0].x);
          valid_max = std::max(valid_max, v->all[i][0].x);
        }
      }
    }
  }
  EXPECT_EQ(invalid, 32);
  ASSERT_FALSE(v->warnings.empty());
  EXPECT_THAT(v->warnings[0], HasSubstr("32 of 256 grid points are invalid (32 inside furniture"));
  for (int z = 0; z < v->nz; ++z) {
    for (int y = 0; y < v->ny; ++y) {
      for (int x = 0; x < v->nx; ++x) {
        const size_t i = static_cast<size_t>(v->index(x, y, z));
        if (!v->invalid[i]) continue;
        for (size_t k = 0; k < 9; ++k) {
          for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(std::isfinite(v->all[i][k][c]) && std::isfinite(v->unimportant[i][k][c]));
          }
        }
        // Averages stay within the valid values.
        EXPECT_GE(v->all[i][0].x, valid_min - 1e-5f);
        EXPECT_LE(v->all[i][0].x, valid_max + 1e-5f);
        // A point touching valid points holds exactly their average.
        glm::vec3 sum(0.0f);
        int count = 0;
        const int nb[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z},
                              {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= v->nx || q[1] >= v->ny || q[2] >= v->nz)
            continue;
          const size_t j = static_cast<size_t>(v->index(q[0], q[1], q[2]));
          if (v->invalid[j]) continue;
          sum += v->all[j][0];
          ++count;
        }
        if (count > 0) {
          const glm::vec3 mean = sum / static_cast<float>(count);
          for (int c = 0; c < 3; ++c) EXPECT_NEAR(v->all[i][0][c], mean[c], 1e-5f);
        }
        // A lookup there reads no dark inside.
        EXPECT_GT(v->irradiance(v->point(x, y, z), {0, 0, 1}).y, 0.5f);
      }
    }
  }
}

TEST(IrradianceVolume, PointsOutsideTheRoomAreInvalidAndNoValidPointIsAnError) {
  Mesh room;
  room.box(kRoomMin, kRoomMax, true, 0);
  const RayScene scene = room.scene();
  const std::vector<glm::dvec3> radiosity(6, glm::dvec3(1.0));
  // A grid twice the room's width: the points beyond x = 3 see the walls' backs or nothing.
  IrradianceVolumeOptions o = smallOptions(4, 1024);
  const Expected<IrradianceVolume> v =
      computeIrradianceVolume(scene, radiosity, {}, kRoomMin, glm::dvec3(7.0, 3.0, 2.5), o);
  ASSERT_TRUE(v.ok()) << v.error().message;
  int invalid = 0;
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        const bool outside = v->point(x, y, z).x > 3.0;
        EXPECT_EQ(v->invalid[static_cast<size_t>(v->index(x, y, z))] != 0, outside);
        invalid += outside ? 1 : 0;
        // Filled from inside: the furnace's value.
        EXPECT_NEAR(v->irradiance(v->point(x, y, z), {1, 0, 0}).x, 1.0, 0.01);
      }
  EXPECT_EQ(invalid, 32);
  ASSERT_FALSE(v->warnings.empty());
  EXPECT_THAT(v->warnings[0], HasSubstr("invalid"));

  // Entirely outside: nothing to fill from.
  const Expected<IrradianceVolume> none = computeIrradianceVolume(
      scene, radiosity, {}, glm::dvec3(4.0, 0.0, 0.0), glm::dvec3(6.0, 3.0, 2.5), o);
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.error().message, HasSubstr("none of the 64 grid points"));
  // An empty scene: every ray escapes.
  const RayScene empty = RayScene::build({}, {}).value();
  const Expected<IrradianceVolume> open =
      computeIrradianceVolume(empty, {}, {}, kRoomMin, kRoomMax, o);
  ASSERT_FALSE(open.ok());
  EXPECT_THAT(open.error().message, HasSubstr("64 see mostly open space"));
}

TEST(IrradianceVolume, BadInputsAreErrors) {
  Mesh room;
  room.box(kRoomMin, kRoomMax, true, 0);
  const RayScene scene = room.scene();
  const std::vector<glm::dvec3> radiosity(6, glm::dvec3(1.0));
  const IrradianceVolumeOptions o = smallOptions(2, 16);
  const auto message = [&](const std::vector<glm::dvec3>& b, const std::vector<uint8_t>& imp,
                           const glm::dvec3& lo, const glm::dvec3& hi,
                           const IrradianceVolumeOptions& opt) {
    const Expected<IrradianceVolume> v = computeIrradianceVolume(scene, b, imp, lo, hi, opt);
    EXPECT_FALSE(v.ok());
    return v.ok() ? std::string() : v.error().message;
  };
  EXPECT_THAT(message(std::vector<glm::dvec3>(5, glm::dvec3(1.0)), {}, kRoomMin, kRoomMax, o),
              HasSubstr("5 radiosities for a scene whose largest patch id is 5"));
  EXPECT_THAT(message(radiosity, std::vector<uint8_t>(3, 0), kRoomMin, kRoomMax, o),
              HasSubstr("3 important-light flags for 6 patches"));
  EXPECT_THAT(message(radiosity, {}, kRoomMax, kRoomMin, o), HasSubstr("is empty"));
  // Strictly increasing after the inset: 0.1 m wide less 2 x 0.05 is nothing.
  EXPECT_THAT(message(radiosity, {}, kRoomMin, glm::dvec3(0.1, 3.0, 2.5), o),
              HasSubstr("is empty after the"));
  EXPECT_THAT(message(radiosity, {}, kRoomMin, glm::dvec3(NAN, 3.0, 2.5), o),
              HasSubstr("non-finite bounds"));
  std::vector<glm::dvec3> nan_radiosity = radiosity;
  nan_radiosity[4].y = NAN;
  EXPECT_THAT(message(nan_radiosity, {}, kRoomMin, kRoomMax, o),
              HasSubstr("patch 4 has a non-finite radiosity"));
  IrradianceVolumeOptions bad = o;
  bad.resolution_y = 1;
  EXPECT_FALSE(bad.check());
  EXPECT_THAT(message(radiosity, {}, kRoomMin, kRoomMax, bad), HasSubstr("bad options"));
  bad = o;
  bad.rays_per_point = 0;
  EXPECT_FALSE(bad.check());
  bad = o;
  bad.inset_m = -0.1;
  EXPECT_FALSE(bad.check());
  EXPECT_TRUE(o.check());
  EXPECT_TRUE(IrradianceVolumeOptions{}.check());
  // A lookup in an empty volume is a broken precondition.
  EXPECT_THROW(IrradianceVolume{}.irradiance({0, 0, 0}, {0, 0, 1}), PreconditionError);
}

TEST(IrradianceVolume, ProgressAndCancel) {
  Mesh room;
  room.box(kRoomMin, kRoomMax, true, 0);
  const RayScene scene = room.scene();
  const std::vector<glm::dvec3> radiosity(6, glm::dvec3(1.0));
  const IrradianceVolumeOptions o = smallOptions(3, 64);
  std::vector<double> fractions;
  const Expected<IrradianceVolume> v = computeIrradianceVolume(
      scene, radiosity, {}, kRoomMin, kRoomMax, o, [&](double f, std::string_view stage) {
        EXPECT_EQ(stage, "irradiance volume");
        fractions.push_back(f);
        return true;
      });
  ASSERT_TRUE(v.ok());
  ASSERT_GE(fractions.size(), 2u);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_EQ(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
  // Cancelled at once, and part-way (after the first slice).
  for (int allowed : {0, 1}) {
    int calls = 0;
    const Expected<IrradianceVolume> c =
        computeIrradianceVolume(scene, radiosity, {}, kRoomMin, kRoomMax, o,
                                [&](double, std::string_view) { return calls++ < allowed; });
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().message, kCancelledMessage);
    EXPECT_EQ(calls, allowed + 1);
  }
}

TEST(IrradianceVolume, SameSeedSameVolume) {
  const LampCase lamp;
  std::vector<glm::dvec3> radiosity(7, glm::dvec3(0.5));
  radiosity[kLampId] = glm::dvec3(10.0);
  std::vector<uint8_t> important(7, 0);
  important[kLampId] = 1;
  IrradianceVolumeOptions o = lamp.options();
  o.rays_per_point = 1000;  // rounded up to 32^2
  const auto run = [&](uint64_t seed) {
    o.seed = seed;
    return computeIrradianceVolume(lamp.scene, radiosity, important, lamp.bounds_min,
                                   lamp.bounds_max, o)
        .value();
  };
  const IrradianceVolume a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a.rays_cast, 18 * 1024);
  bool any_different = false;
  for (size_t i = 0; i < a.all.size(); ++i) {
    for (size_t k = 0; k < 9; ++k) {
      EXPECT_EQ(a.all[i][k], b.all[i][k]);
      EXPECT_EQ(a.unimportant[i][k], b.unimportant[i][k]);
      any_different = any_different || a.all[i][k] != c.all[i][k];
    }
  }
  EXPECT_TRUE(any_different);  // another seed, other rays
}

}  // namespace
}  // namespace relume

namespace relume {
namespace {

// With the patches' geometry given, the important lamp's part of the first set is integrated
// over its area: at 1024 rays per point it then matches the exact SH9 projection far better
// than sphere rays alone (which catch only ~6 rays of a 0.07-0.25 sr lamp).
TEST(IrradianceVolume, ImportantLampsByAreaSamplingBeatSphereRays) {
  const LampCase lamp;
  std::vector<glm::dvec3> radiosity(7, glm::dvec3(0.0));
  radiosity[kLampId] = glm::dvec3(lamp.b_lamp);
  std::vector<uint8_t> important(7, 0);
  important[kLampId] = 1;
  std::vector<Patch> patches(7);
  Patch& p = patches[kLampId];
  const auto corners = lampCorners();
  for (int k = 0; k < 4; ++k) p.corners[static_cast<size_t>(k)] = corners[static_cast<size_t>(k)];
  p.corner_count = 4;
  p.normal = {0.0, 0.0, -1.0};
  p.area_m2 = 4.0 * kLampHalf * kLampHalf;
  p.centre = kLampCentre;
  IrradianceVolumeOptions o = lamp.options();
  o.rays_per_point = 1024;
  o.important_samples = 64;
  const Expected<IrradianceVolume> area = computeIrradianceVolume(
      lamp.scene, radiosity, important, lamp.bounds_min, lamp.bounds_max, o, {}, &patches);
  const Expected<IrradianceVolume> sphere = computeIrradianceVolume(
      lamp.scene, radiosity, important, lamp.bounds_min, lamp.bounds_max, o);
  ASSERT_TRUE(area.ok()) << area.error().message;
  ASSERT_TRUE(sphere.ok()) << sphere.error().message;
  const double radiance = lamp.b_lamp / kPi;
  double worst_area = 0.0, worst_sphere = 0.0;
  for (int z = 0; z < area->nz; ++z) {
    for (int y = 0; y < area->ny; ++y) {
      for (int x = 0; x < area->nx; ++x) {
        const glm::dvec3 q = area->point(x, y, z);
        const std::array<double, 9> exact_sh = lampSH(q, radiance);
        const double scale = polygonIrradiance(q, glm::normalize(kLampCentre - q), radiance);
        for (const glm::dvec3& n : testNormals()) {
          const double e_sh = std::max(0.0, evalSH(exact_sh, n));
          worst_area = std::max(worst_area, std::abs(area->irradiance(q, n).x - e_sh) / scale);
          worst_sphere =
              std::max(worst_sphere, std::abs(sphere->irradiance(q, n).x - e_sh) / scale);
          // The second set leaves the lamp out either way.
          EXPECT_NEAR(area->irradiance(q, n, true).x, 0.0, 1e-6);
        }
      }
    }
  }
  test::reportMeasured("lamp_area_sampled_worst_relative_to_facing_E_1024_rays", worst_area);
  test::reportMeasured("lamp_sphere_rays_worst_relative_to_facing_E_1024_rays", worst_sphere);
  // Measured 0.5% with 64 samples on the lamp (3.2% with 16: it converges, so no bias) against
  // 61% for the sphere rays alone.
  EXPECT_LT(worst_area, 0.015);
  EXPECT_LT(worst_area, 0.1 * worst_sphere);
}

}  // namespace
}  // namespace relume
