// Reflectance estimation and hole filling (reconstruct/radiometry/reflectance.h) on rooms built by
// hand: patches, what the probe saw, and a form-factor matrix with a known radiosity solution B =
// Be + rho F B (solved exactly, by Gaussian elimination, from the very float matrix the estimator
// reads, so an exact input gives the reflectance back to rounding). A white furnace in the cube
// with its textbook form factors; closed enclosures with random reciprocal form factors (A_e F(e,s)
// symmetric, rows summing to 1) for hole filling and the hard cases.
#include "reconstruct/radiometry/reflectance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_support.h"

namespace relume {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

// A small dense square matrix (the tests link no Eigen: it is private to relume_reconstruct).
struct Dense {
  int n = 0;
  std::vector<double> a;
  explicit Dense(int size = 0) : n(size), a(static_cast<size_t>(size) * size, 0.0) {}
  double& operator()(int i, int j) { return a[static_cast<size_t>(i) * n + j]; }
  double operator()(int i, int j) const { return a[static_cast<size_t>(i) * n + j]; }
};

// Solves m x = b by Gaussian elimination with partial pivoting (m is well conditioned here:
// I - rho F with rho < 1 and row sums of F at most 1).
std::vector<double> solveDense(Dense m, std::vector<double> b) {
  const int n = m.n;
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i) {
      if (std::abs(m(i, k)) > std::abs(m(p, k))) p = i;
    }
    if (p != k) {
      for (int j = 0; j < n; ++j) std::swap(m(k, j), m(p, j));
      std::swap(b[static_cast<size_t>(k)], b[static_cast<size_t>(p)]);
    }
    for (int i = k + 1; i < n; ++i) {
      const double f = m(i, k) / m(k, k);
      for (int j = k; j < n; ++j) m(i, j) -= f * m(k, j);
      b[static_cast<size_t>(i)] -= f * b[static_cast<size_t>(k)];
    }
  }
  std::vector<double> x(static_cast<size_t>(n), 0.0);
  for (int i = n - 1; i >= 0; --i) {
    double sum = b[static_cast<size_t>(i)];
    for (int j = i + 1; j < n; ++j) sum -= m(i, j) * x[static_cast<size_t>(j)];
    x[static_cast<size_t>(i)] = sum / m(i, i);
  }
  return x;
}

// A room by hand: everything estimateReflectance reads, plus the truth.
struct Room {
  PatchSet patches;
  Observation observation;
  FormFactors form_factors;
  Dense f;                            // the float matrix's values, in double
  std::vector<glm::dvec3> rho;        // true reflectance per patch
  std::vector<glm::dvec3> emission;   // Be per patch
  std::vector<glm::dvec3> radiosity;  // exact B
  std::vector<glm::dvec3> material_rho;
  int material_count = 0;
};

Patch squarePatch(glm::dvec3 centre, double area, int material) {
  Patch p;
  const double h = 0.5 * std::sqrt(area);
  p.corners = {centre + glm::dvec3(-h, -h, 0), centre + glm::dvec3(h, -h, 0),
               centre + glm::dvec3(h, h, 0), centre + glm::dvec3(-h, h, 0)};
  p.centre = centre;
  p.area_m2 = area;
  p.material = material;
  return p;
}

// Stores the dense matrix as the estimator's float CSR and keeps its exact float values.
void setFormFactors(Room& room, const Dense& f) {
  const int n = f.n;
  SparseRows& m = room.form_factors.matrix;
  m = SparseRows{};
  m.rows = m.columns = n;
  room.f = Dense(n);
  for (int e = 0; e < n; ++e) {
    for (int s = 0; s < n; ++s) {
      const float v = static_cast<float>(f(e, s));
      if (v == 0.0f) continue;
      m.column.push_back(s);
      m.value.push_back(v);
      room.f(e, s) = v;
    }
    m.row_start.push_back(static_cast<int64_t>(m.column.size()));
  }
  room.form_factors.rays_per_patch = 256;
  room.form_factors.explicit_source.assign(static_cast<size_t>(n), 0);
  room.form_factors.escaped.assign(static_cast<size_t>(n), 0.0f);
}

// B = Be + diag(rho) F B per channel, exactly (LU), then every patch seen head on.
void solveAndObserve(Room& room) {
  const int n = room.f.n;
  room.radiosity.assign(static_cast<size_t>(n), glm::dvec3(0.0));
  for (int c = 0; c < 3; ++c) {
    Dense a(n);
    std::vector<double> be(static_cast<size_t>(n));
    for (int e = 0; e < n; ++e) {
      for (int s = 0; s < n; ++s) {
        a(e, s) = (e == s ? 1.0 : 0.0) - room.rho[static_cast<size_t>(e)][c] * room.f(e, s);
      }
      be[static_cast<size_t>(e)] = room.emission[static_cast<size_t>(e)][c];
    }
    const std::vector<double> b = solveDense(a, be);
    for (int e = 0; e < n; ++e)
      room.radiosity[static_cast<size_t>(e)][c] = b[static_cast<size_t>(e)];
  }
  room.observation.patches.assign(static_cast<size_t>(n), PatchObservation{});
  for (int e = 0; e < n; ++e) {
    PatchObservation& o = room.observation.patches[static_cast<size_t>(e)];
    o.visible_fraction = 1.0;
    o.pixels = 50;
    o.solid_angle_sr = 0.01;
    o.view_cos = 1.0;
    o.radiance = room.radiosity[static_cast<size_t>(e)] / kPi;
  }
}

void hide(Room& room, const std::vector<int>& which) {
  for (int i : which) {
    PatchObservation& o = room.observation.patches[static_cast<size_t>(i)];
    o.visible_fraction = 0.0;
    o.pixels = 0;
    o.radiance = glm::dvec3(0.0);
  }
}

// The cube's six unit faces with the exact form factors (adjacent 0.2000438, opposite 0.1998249),
// all of one material; the ceiling (face 1) emits.
Room cubeFurnace(glm::dvec3 rho, glm::dvec3 ceiling_emission) {
  Room room;
  room.material_count = 1;
  room.material_rho = {rho};
  for (int i = 0; i < 6; ++i) {
    room.patches.patches.push_back(squarePatch(glm::dvec3(i, 0, 0), 1.0, 0));
  }
  room.patches.total_area_m2 = 6.0;
  Dense f(6);
  for (int e = 0; e < 6; ++e) {
    for (int s = 0; s < 6; ++s) {
      f(e, s) = e == s ? 0.0 : (e / 2 == s / 2 ? 0.1998249 : 0.2000438);  // pairs (0,1),(2,3),(4,5)
    }
  }
  setFormFactors(room, f);
  room.rho.assign(6, rho);
  room.emission.assign(6, glm::dvec3(0.0));
  room.emission[1] = ceiling_emission;
  solveAndObserve(room);
  return room;
}

// A closed enclosure of n patches with random reciprocal form factors: K symmetric random,
// scaled symmetrically (Sinkhorn) so that G = D K D has row sums A_e; F(e,s) = G(e,s)/A_e.
// Material of patch i: i % materials, unless `material_of` says otherwise.
Room randomEnclosure(int n, const std::vector<glm::dvec3>& material_rho,
                     std::vector<int> material_of = {}, unsigned seed = 7) {
  Room room;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int materials = static_cast<int>(material_rho.size());
  room.material_count = materials;
  room.material_rho = material_rho;
  if (material_of.empty()) {
    for (int i = 0; i < n; ++i) material_of.push_back(i % materials);
  }
  std::vector<double> area(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    area[u] = 0.5 + unit(rng);
    room.patches.patches.push_back(squarePatch(glm::dvec3(3.0 * i, 0, 0), area[u], material_of[u]));
    room.patches.total_area_m2 += area[u];
  }
  Dense k(n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) k(i, j) = k(j, i) = 0.2 + unit(rng);
  }
  std::vector<double> d(static_cast<size_t>(n), 1.0);
  for (int it = 0; it < 500; ++it) {
    std::vector<double> kd(static_cast<size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) kd[static_cast<size_t>(i)] += k(i, j) * d[static_cast<size_t>(j)];
    }
    for (size_t u = 0; u < d.size(); ++u) d[u] = std::sqrt(d[u] * area[u] / kd[u]);
  }
  Dense f(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      f(i, j) = d[static_cast<size_t>(i)] * k(i, j) * d[static_cast<size_t>(j)] /
                area[static_cast<size_t>(i)];
    }
  }
  setFormFactors(room, f);
  room.rho.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    room.rho[static_cast<size_t>(i)] =
        material_rho[static_cast<size_t>(room.patches.patches[static_cast<size_t>(i)].material)];
  }
  room.emission.assign(static_cast<size_t>(n), glm::dvec3(0.0));
  return room;
}

ReflectanceResult estimate(const Room& room, ReflectanceOptions options = {}) {
  return estimateReflectance(room.patches, room.observation, room.form_factors, room.material_count,
                             options);
}

double maxError(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
  double worst = 0.0;
  for (size_t m = 0; m < a.size(); ++m) {
    const glm::dvec3 d = glm::abs(a[m] - b[m]);
    worst = std::max({worst, d.r, d.g, d.b});
  }
  return worst;
}

std::vector<glm::dvec3> materialReflectances(const ReflectanceResult& r) {
  std::vector<glm::dvec3> out;
  for (const MaterialReflectance& m : r.materials) out.push_back(m.reflectance);
  return out;
}

bool allFinite(const ReflectanceResult& r) {
  const auto ok = [](const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  for (const PatchRadiometry& p : r.patches) {
    if (!ok(p.radiosity) || !ok(p.irradiance) || !ok(p.irradiance_sigma) || !ok(p.reflectance) ||
        !ok(p.emitted_radiance)) {
      return false;
    }
  }
  for (const MaterialReflectance& m : r.materials) {
    if (!ok(m.reflectance) || !ok(m.spread) || !ok(m.standard_error)) return false;
  }
  return std::isfinite(r.final_change);
}

bool hasNote(const ReflectanceResult& r, const std::string& text) {
  return std::any_of(r.notes.begin(), r.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

const std::vector<glm::dvec3> kThreeMaterials = {{0.7, 0.6, 0.5}, {0.3, 0.4, 0.5}, {0.5, 0.5, 0.2}};

TEST(Reflectance, CubeFurnaceMatchesClosedForm) {
  // Sanity of the construction: uniform emission E0 everywhere, rows summing to 1 (to the
  // textbook values' 1e-7): B = E0 / (1 - rho).
  Room room = cubeFurnace(glm::dvec3(0.6), glm::dvec3(0.0));
  room.emission.assign(6, glm::dvec3(2.0));
  solveAndObserve(room);
  for (const glm::dvec3& b : room.radiosity) EXPECT_NEAR(b.r, 2.0 / (1.0 - 0.6), 1e-5);
}

TEST(Reflectance, CubeFurnaceRecoversReflectanceAndEmitter) {
  const glm::dvec3 rho(0.8, 0.6, 0.4);
  const glm::dvec3 be(10.0, 12.0, 8.0);
  const Room room = cubeFurnace(rho, be);
  const ReflectanceResult r = estimate(room);
  ASSERT_EQ(r.materials.size(), 1u);
  EXPECT_TRUE(r.materials[0].estimated);
  EXPECT_EQ(r.materials[0].voters, 5);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(r.materials[0].reflectance[c], rho[c], 1e-9);
    EXPECT_NEAR(r.materials[0].spread[c], 0.0, 1e-9);
  }
  ASSERT_EQ(r.emitters, std::vector<int>{1});
  EXPECT_EQ(r.patches[1].role, PatchRole::kEmitter);
  EXPECT_FALSE(r.patches[1].voted);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.patches[1].emitted_radiance[c], be[c] / kPi, 1e-9);
  for (int e : {0, 2, 3, 4, 5}) {
    EXPECT_EQ(r.patches[static_cast<size_t>(e)].role, PatchRole::kSeen);
    EXPECT_TRUE(r.patches[static_cast<size_t>(e)].voted);
    EXPECT_EQ(r.patches[static_cast<size_t>(e)].emitted_radiance, glm::dvec3(0.0));
  }
  // Nothing hidden: one iteration, converged.
  EXPECT_EQ(r.iterations.size(), 1u);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(hasNote(r, "no emitter"));
  EXPECT_TRUE(allFinite(r));
  EXPECT_STREQ(patchRoleName(PatchRole::kEmitter), "emitter");
  EXPECT_STREQ(patchRoleName(PatchRole::kHidden), "hidden");
  EXPECT_STREQ(patchRoleName(PatchRole::kSeen), "seen");
}

TEST(Reflectance, AllSeenEnclosureIsExact) {
  Room room = randomEnclosure(24, kThreeMaterials);
  room.emission[0] = room.emission[1] = glm::dvec3(30.0);
  solveAndObserve(room);
  const ReflectanceResult r = estimate(room);
  EXPECT_LE(maxError(materialReflectances(r), room.material_rho), 1e-9);
  EXPECT_EQ(r.emitters, (std::vector<int>{0, 1}));
  for (int e : {0, 1}) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(r.patches[static_cast<size_t>(e)].emitted_radiance[c], 30.0 / kPi, 1e-8);
    }
  }
  // irradiance_sigma is the gather's Monte Carlo error: positive where E comes from many patches.
  EXPECT_GT(r.patches[5].irradiance_sigma.g, 0.0);
}

TEST(Reflectance, HoleFillingConvergesToTruth) {
  Room room = randomEnclosure(24, kThreeMaterials);
  room.emission[0] = room.emission[1] = glm::dvec3(30.0);
  solveAndObserve(room);
  const std::vector<int> hidden = {4, 5, 9, 13, 18, 20, 22, 23};
  hide(room, hidden);
  ReflectanceOptions options;
  options.tolerance = 1e-10;
  options.max_iterations = 60;
  const ReflectanceResult r = estimate(room, options);

  ASSERT_GE(r.iterations.size(), 2u);
  // Iteration 1 (no filling) gathers too little irradiance at seen patches: rho too high.
  for (size_t m = 0; m < kThreeMaterials.size(); ++m) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(r.iterations[0].reflectance[m][c], kThreeMaterials[m][c] + 1e-3) << m << c;
    }
  }
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.final_change, options.tolerance);
  EXPECT_EQ(r.final_change, r.iterations.back().max_change);
  EXPECT_LE(maxError(materialReflectances(r), room.material_rho), 1e-6);
  // Table 1's rows approach the truth.
  double previous = 1e300;
  for (const HoleFillIteration& it : r.iterations) {
    const double error = maxError(it.reflectance, room.material_rho);
    EXPECT_LE(error, previous + 1e-12);
    previous = error;
  }
  // Hidden patches carry their material's reflectance and B = rho E of the truth.
  for (int h : hidden) {
    const PatchRadiometry& p = r.patches[static_cast<size_t>(h)];
    EXPECT_EQ(p.role, PatchRole::kHidden);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(p.radiosity[c], room.radiosity[static_cast<size_t>(h)][c],
                  1e-5 * room.radiosity[static_cast<size_t>(h)][c]);
    }
  }
  EXPECT_TRUE(hasNote(r, "of the room was never seen and is filled from material reflectances"));
  EXPECT_TRUE(allFinite(r));
  test::reportMeasured("hole_filling_iterations_24_patches",
                       static_cast<double>(r.iterations.size()));

  // max_iterations = 1 is the paper's first column only: not converged, with a note.
  options.max_iterations = 1;
  const ReflectanceResult first = estimate(room, options);
  EXPECT_EQ(first.iterations.size(), 1u);
  EXPECT_FALSE(first.converged);
  EXPECT_TRUE(hasNote(first, "hole filling stopped after 1 iterations"));
  EXPECT_LE(maxError(first.iterations[0].reflectance, r.iterations[0].reflectance), 1e-15);
}

TEST(Reflectance, RobustAverageIgnoresOutliers) {
  // Material 0's patches have reflectances 0.4 +- 0.02, and 3 of its 20 are outliers at 0.9
  // (a wrong radiance: still below the emitter threshold, so they vote).
  std::vector<int> material_of(40);
  for (int i = 0; i < 40; ++i) material_of[static_cast<size_t>(i)] = i < 20 ? 0 : 1;
  Room room = randomEnclosure(40, {{0.4, 0.4, 0.4}, {0.6, 0.5, 0.4}}, material_of, 11);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-0.02, 0.02);
  double mean = 0.0, weight = 0.0;
  for (int i = 0; i < 20; ++i) {
    const bool outlier = i == 3 || i == 8 || i == 15;
    room.rho[static_cast<size_t>(i)] = glm::dvec3(outlier ? 0.9 : 0.4 + noise(rng));
    const double w = room.patches.patches[static_cast<size_t>(i)].area_m2;
    mean += w * room.rho[static_cast<size_t>(i)].r;
    weight += w;
  }
  mean /= weight;
  room.emission[25] = glm::dvec3(40.0);
  solveAndObserve(room);
  const ReflectanceResult r = estimate(room);
  const MaterialReflectance& m = r.materials[0];
  EXPECT_EQ(m.voters, 20);
  EXPECT_GT(std::abs(mean - 0.4), 0.05);  // the plain mean is far off
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m.reflectance[c], 0.4, 0.01);
    EXPECT_GT(m.spread[c], 0.004);
    EXPECT_LT(m.spread[c], 0.03);
    EXPECT_GT(m.standard_error[c], 0.0);
    EXPECT_LT(m.standard_error[c], m.spread[c]);
  }
  EXPECT_LE(maxError({r.materials[1].reflectance}, {glm::dvec3(0.6, 0.5, 0.4)}), 1e-9);
}

TEST(Reflectance, NoVisibleLightSource) {
  // The light comes in from outside the model (a window the model lacks): every patch receives
  // an extra irradiance E_ext, B = rho (F B + E_ext), and nothing in the model emits.
  Room room = randomEnclosure(24, kThreeMaterials);
  const double e_ext = 0.5;
  for (size_t i = 0; i < room.rho.size(); ++i) room.emission[i] = room.rho[i] * e_ext;
  solveAndObserve(room);
  hide(room, {5, 6});
  const ReflectanceResult r = estimate(room);
  EXPECT_TRUE(r.emitters.empty());
  EXPECT_TRUE(hasNote(r, "no emitter was seen"));
  EXPECT_TRUE(allFinite(r));
  for (size_t m = 0; m < r.materials.size(); ++m) {
    EXPECT_TRUE(r.materials[m].estimated);
    // The light the model lacks makes every material look more reflective than it is.
    EXPECT_GT(r.materials[m].reflectance.g, kThreeMaterials[m].g + 0.05);
  }
}

TEST(Reflectance, GrazingPatchDoesNotVote) {
  Room room = randomEnclosure(24, kThreeMaterials);
  room.emission[0] = glm::dvec3(30.0);
  solveAndObserve(room);
  room.observation.patches[7].view_cos = 0.02;
  room.observation.patches[7].radiance *= 3.0;  // grazing pixels mixed with a bright neighbour
  const ReflectanceResult r = estimate(room);
  EXPECT_EQ(r.patches[7].role, PatchRole::kSeen);
  EXPECT_FALSE(r.patches[7].voted);
  EXPECT_TRUE(r.patches[6].voted);
  EXPECT_EQ(r.materials[1].voters, 7);  // patches 1, 4, ..., 22 less patch 7
  // Its wrong radiance changes the others' irradiance, so their estimate moves, but only a bit.
  EXPECT_NEAR(r.materials[1].reflectance.g, kThreeMaterials[1].g, 0.05);
  EXPECT_TRUE(allFinite(r));
}

TEST(Reflectance, MaterialNeverSeenUsesUnknownReflectance) {
  // Material 3's patches (20..23) are all hidden; its truth equals unknown_reflectance, so the
  // others still converge to their truth.
  std::vector<int> material_of(24);
  for (int i = 0; i < 24; ++i) material_of[static_cast<size_t>(i)] = i >= 20 ? 3 : i % 3;
  std::vector<glm::dvec3> rho = kThreeMaterials;
  rho.push_back(glm::dvec3(0.5));
  Room room = randomEnclosure(24, rho, material_of);
  room.emission[0] = glm::dvec3(30.0);
  solveAndObserve(room);
  hide(room, {20, 21, 22, 23});
  ReflectanceOptions options;
  options.tolerance = 1e-10;
  options.max_iterations = 60;
  const ReflectanceResult r = estimate(room, options);
  const MaterialReflectance& m = r.materials[3];
  EXPECT_FALSE(m.estimated);
  EXPECT_EQ(m.voters, 0);
  EXPECT_EQ(m.reflectance, options.unknown_reflectance);
  EXPECT_THAT(m.note, HasSubstr("material 3 has no patch the probe saw well enough (never seen"));
  EXPECT_TRUE(hasNote(r, "material 3 has no patch"));
  for (int i = 20; i < 24; ++i) {
    const PatchRadiometry& p = r.patches[static_cast<size_t>(i)];
    EXPECT_EQ(p.role, PatchRole::kHidden);
    EXPECT_EQ(p.reflectance, options.unknown_reflectance);
    EXPECT_NEAR(p.radiosity.r, room.radiosity[static_cast<size_t>(i)].r,
                1e-5 * room.radiosity[static_cast<size_t>(i)].r);
  }
  EXPECT_TRUE(r.converged);
  EXPECT_LE(maxError(materialReflectances(r), rho), 1e-6);
  EXPECT_TRUE(allFinite(r));
}

TEST(Reflectance, EmitterCoveringHalfTheCeiling) {
  // Material 3 is the ceiling, patches 16..23; 16..19 emit.
  std::vector<int> material_of(24);
  for (int i = 0; i < 24; ++i) material_of[static_cast<size_t>(i)] = i >= 16 ? 3 : i % 3;
  std::vector<glm::dvec3> rho = kThreeMaterials;
  rho.push_back(glm::dvec3(0.8, 0.8, 0.7));
  Room room = randomEnclosure(24, rho, material_of);
  for (int i = 16; i < 20; ++i) room.emission[static_cast<size_t>(i)] = glm::dvec3(15.0);
  solveAndObserve(room);
  const ReflectanceResult r = estimate(room);
  EXPECT_EQ(r.emitters, (std::vector<int>{16, 17, 18, 19}));
  EXPECT_EQ(r.materials[3].emitter_patches, 4);
  EXPECT_EQ(r.materials[3].voters, 4);
  EXPECT_LE(maxError(materialReflectances(r), rho), 1e-9);
  for (int i = 16; i < 20; ++i) {
    EXPECT_NEAR(r.patches[static_cast<size_t>(i)].emitted_radiance.r, 15.0 / kPi, 1e-8);
  }
}

TEST(Reflectance, LampMaterialIsALightSource) {
  // Patches 0 and 1 are a lamp of their own material (reflectance 0): every seen patch of it is
  // an emitter, so it gets reflectance 0 and its emitted radiance is all of its radiance.
  std::vector<int> material_of(24);
  for (int i = 0; i < 24; ++i) material_of[static_cast<size_t>(i)] = i < 2 ? 3 : i % 3;
  std::vector<glm::dvec3> rho = kThreeMaterials;
  rho.push_back(glm::dvec3(0.0));
  Room room = randomEnclosure(24, rho, material_of);
  room.emission[0] = room.emission[1] = glm::dvec3(25.0);
  solveAndObserve(room);
  const ReflectanceResult r = estimate(room);
  EXPECT_FALSE(r.materials[3].estimated);
  EXPECT_EQ(r.materials[3].reflectance, glm::dvec3(0.0));
  EXPECT_THAT(r.materials[3].note, HasSubstr("only emitters"));
  EXPECT_THAT(r.materials[3].note, HasSubstr("light source"));
  EXPECT_NEAR(r.patches[0].emitted_radiance.g, 25.0 / kPi, 1e-9);
  EXPECT_LE(maxError(materialReflectances(r), rho), 1e-9);
}

TEST(Reflectance, FalseEmitterIsDemotedOnceHolesFill) {
  // Patch 2 (S) is lit mostly by hidden patch 1 (H), which the lamp (0) lights: before filling,
  // S looks brighter than anything it receives (an emitter); once H is filled, it is a
  // reflector of material 0 like the voter 3 (V).
  Room room;
  room.material_count = 2;
  room.material_rho = {glm::dvec3(0.5), glm::dvec3(0.0)};
  const int material[4] = {1, 0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    room.patches.patches.push_back(squarePatch(glm::dvec3(3.0 * i, 0, 0), 1.0, material[i]));
  }
  Dense f(4);
  f(1, 0) = 0.5;   // H <- lamp
  f(2, 1) = 0.5;   // S <- H
  f(2, 0) = 0.02;  // S <- lamp, a little
  f(3, 0) = 0.5;   // V <- lamp
  f(0, 3) = 0.1;   // lamp <- V
  setFormFactors(room, f);
  room.rho = {glm::dvec3(0.0), glm::dvec3(0.5), glm::dvec3(0.5), glm::dvec3(0.5)};
  room.emission = {glm::dvec3(100.0), glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
  solveAndObserve(room);
  hide(room, {1});
  ReflectanceOptions options;
  options.tolerance = 1e-12;
  const ReflectanceResult r = estimate(room, options);
  EXPECT_EQ(r.emitters, std::vector<int>{0});
  EXPECT_EQ(r.patches[2].role, PatchRole::kSeen);
  EXPECT_TRUE(r.patches[2].voted);
  EXPECT_TRUE(hasNote(r, "1 patch (2) looked like emitters before hole filling"));
  EXPECT_TRUE(r.converged);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.materials[0].reflectance[c], 0.5, 1e-12);
  EXPECT_EQ(r.materials[0].voters, 2);
  EXPECT_NEAR(r.patches[1].radiosity.r, 25.0, 1e-9);
  EXPECT_NEAR(r.patches[0].emitted_radiance.r, 100.0 / kPi, 1e-9);
}

TEST(Reflectance, ZeroRadianceEverywhere) {
  Room room = randomEnclosure(24, kThreeMaterials);
  solveAndObserve(room);  // no emission: B = 0 everywhere
  hide(room, {3, 4});
  const ReflectanceResult r = estimate(room);
  EXPECT_TRUE(allFinite(r));
  EXPECT_TRUE(r.emitters.empty());
  EXPECT_TRUE(hasNote(r, "no emitter was seen"));
  for (size_t m = 0; m < r.materials.size(); ++m) {
    EXPECT_FALSE(r.materials[m].estimated);
    EXPECT_EQ(r.materials[m].reflectance, ReflectanceOptions{}.unknown_reflectance);
    EXPECT_THAT(r.materials[m].note, HasSubstr("with no irradiance"));
  }
  EXPECT_TRUE(hasNote(r, "receive almost no irradiance"));
  EXPECT_TRUE(r.converged);
}

TEST(Reflectance, EmptyFormFactorsAndBadInput) {
  // No form factors at all (every ray escaped): E = 0, seen patches bright with nothing lighting
  // them are emitters, nothing votes, nothing is NaN.
  Room room = randomEnclosure(6, kThreeMaterials);
  room.emission[0] = glm::dvec3(10.0);
  solveAndObserve(room);
  room.form_factors.matrix.column.clear();
  room.form_factors.matrix.value.clear();
  std::fill(room.form_factors.matrix.row_start.begin(), room.form_factors.matrix.row_start.end(),
            0);
  room.observation.patches[2].radiance = glm::dvec3(NAN, 0.0, 0.0);
  const ReflectanceResult r = estimate(room);
  EXPECT_TRUE(allFinite(r));
  EXPECT_EQ(r.emitters, std::vector<int>{0});
  EXPECT_EQ(r.patches[2].role, PatchRole::kHidden);
  EXPECT_TRUE(hasNote(r, "non-finite radiance"));

  ReflectanceOptions bad;
  bad.max_iterations = 0;
  EXPECT_FALSE(bad.check());
  EXPECT_THROW(estimate(room, bad), PreconditionError);
  EXPECT_TRUE(ReflectanceOptions{}.check());
  Room wrong = room;
  wrong.material_count = 2;  // patch 2 has material 2
  EXPECT_THROW(estimate(wrong), PreconditionError);
  wrong = room;
  wrong.observation.patches.pop_back();
  EXPECT_THROW(estimate(wrong), PreconditionError);
}

TEST(Reflectance, ThousandsOfPatches) {
  // 3000 patches, 100 form factors per row summing to 0.9 (an open room), 10% hidden, 37
  // materials (patch i has i % 37, so every material has seen patches); every 100th patch emits;
  // truth by fixed-point iteration of B = Be + rho F B.
  const int n = 3000, per_row = 100, materials = 37;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, n - 1);
  PatchSet patches;
  std::vector<glm::dvec3> material_rho;
  for (int m = 0; m < materials; ++m) {
    material_rho.push_back({0.2 + 0.6 * unit(rng), 0.2 + 0.6 * unit(rng), 0.2 + 0.6 * unit(rng)});
  }
  for (int i = 0; i < n; ++i) {
    patches.patches.push_back(squarePatch(glm::dvec3(i, 0, 0), 0.05, i % materials));
  }
  FormFactors ff;
  ff.matrix.rows = ff.matrix.columns = n;
  ff.rays_per_patch = 256;
  for (int e = 0; e < n; ++e) {
    std::vector<int> cols;
    while (static_cast<int>(cols.size()) < per_row) {
      const int s = pick(rng);
      if (s != e && std::find(cols.begin(), cols.end(), s) == cols.end()) cols.push_back(s);
    }
    std::sort(cols.begin(), cols.end());
    std::vector<double> w(cols.size());
    double sum = 0.0;
    for (double& v : w) sum += (v = unit(rng));
    for (size_t k = 0; k < cols.size(); ++k) {
      ff.matrix.column.push_back(cols[k]);
      ff.matrix.value.push_back(static_cast<float>(0.9 * w[k] / sum));
    }
    ff.matrix.row_start.push_back(static_cast<int64_t>(ff.matrix.column.size()));
  }
  std::vector<glm::dvec3> be(static_cast<size_t>(n), glm::dvec3(0.0)), b(be);
  for (int e = 0; e < n; e += 100) be[static_cast<size_t>(e)] = glm::dvec3(50.0);
  for (int it = 0; it < 200; ++it) {
    std::vector<glm::dvec3> fb;
    ff.matrix.multiply(b, fb);
    for (int e = 0; e < n; ++e) {
      b[static_cast<size_t>(e)] =
          be[static_cast<size_t>(e)] +
          material_rho[static_cast<size_t>(e % materials)] * fb[static_cast<size_t>(e)];
    }
  }
  Observation obs;
  obs.patches.assign(static_cast<size_t>(n), PatchObservation{});
  for (int e = 0; e < n; ++e) {
    PatchObservation& o = obs.patches[static_cast<size_t>(e)];
    if (e % 10 == 3) continue;  // hidden
    o.visible_fraction = 1.0;
    o.pixels = 20;
    o.view_cos = 0.8;
    o.radiance = b[static_cast<size_t>(e)] / kPi;
  }
  ReflectanceOptions options;
  options.tolerance = 1e-9;
  options.max_iterations = 60;
  const ReflectanceResult r = estimateReflectance(patches, obs, ff, materials, options);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(maxError(materialReflectances(r), material_rho), 1e-6);
  std::vector<int> lamps;  // every 100th patch (all seen)
  for (int e = 0; e < n; e += 100) lamps.push_back(e);
  EXPECT_EQ(r.emitters, lamps);
  EXPECT_TRUE(allFinite(r));
  test::reportMeasured("reflectance_3000_patches_300k_nonzeros_ms", r.milliseconds);
  test::reportMeasured("reflectance_3000_patches_iterations",
                       static_cast<double>(r.iterations.size()));
}

}  // namespace
}  // namespace relume
