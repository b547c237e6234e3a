// Form factors with visibility (reconstruct/radiometry/form_factors.h) against closed forms: two
// opposed parallel squares (Howell C-11), a closed cube (rows sum to exactly one, face-to-face
// values from C-11 and the summation rule), a small lamp integrated by area sampling (agrees with a
// dense hemisphere estimate and the closed form, far less noisy at equal rays, shadowed by a
// box), the furnace (uniform B gives E = B), open and inside-out meshes (escaped rays and the
// warning), determinism, cancellation and bad input. Patch sets are built by hand here.
#include "reconstruct/radiometry/form_factors.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace relume {
namespace {

struct Scene {
  PatchSet set;
  std::vector<glm::vec3> vertices;
  std::vector<int> ids;
};

/// Adds one patch (corners counter-clockwise seen from the front) and its two triangles.
int addPatch(Scene& scene, const std::array<glm::dvec3, 4>& corners, int face) {
  Patch p;
  p.corners = corners;
  p.corner_count = 4;
  p.centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  // Any planar convex quad: half the cross product of the diagonals.
  const glm::dvec3 cross = glm::cross(corners[2] - corners[0], corners[3] - corners[1]);
  p.area_m2 = 0.5 * glm::length(cross);
  p.normal = p.area_m2 > 0.0 ? glm::normalize(cross) : glm::dvec3(0.0, 0.0, 1.0);
  p.face = face;
  const int id = scene.set.size();
  scene.set.patches.push_back(p);
  scene.set.total_area_m2 += p.area_m2;
  for (const int k : {0, 1, 2, 0, 2, 3}) scene.vertices.push_back(glm::vec3(corners[k]));
  scene.ids.insert(scene.ids.end(), {id, id});
  return id;
}

/// Adds a triangle patch (corners counter-clockwise seen from the front).
int addTriangle(Scene& scene, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                int face) {
  Patch p;
  p.corners = {a, b, c, c};
  p.corner_count = 3;
  p.centre = (a + b + c) / 3.0;
  const glm::dvec3 cross = glm::cross(b - a, c - a);
  p.area_m2 = 0.5 * glm::length(cross);
  p.normal = glm::normalize(cross);
  p.face = face;
  const int id = scene.set.size();
  scene.set.patches.push_back(p);
  scene.set.total_area_m2 += p.area_m2;
  scene.vertices.insert(scene.vertices.end(), {glm::vec3(a), glm::vec3(b), glm::vec3(c)});
  scene.ids.push_back(id);
  return id;
}

/// A parallelogram origin + [0,1] eu + [0,1] ev split into nu x nv patches, front on the side
/// of eu x ev. Returns the first patch's index; cell (i, j) is first + j * nu + i.
int addGrid(Scene& scene, glm::dvec3 origin, glm::dvec3 eu, glm::dvec3 ev, int nu, int nv,
            int face) {
  const int first = scene.set.size();
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const glm::dvec3 a = origin + (double(i) / nu) * eu + (double(j) / nv) * ev;
      const glm::dvec3 du = eu / double(nu), dv = ev / double(nv);
      addPatch(scene, {a, a + du, a + du + dv, a + dv}, face);
    }
  }
  return first;
}

enum Face : int { kFloor = 0, kCeiling, kWestX0, kEastX1, kSouthY0, kNorthY1, kFaceCount };

/// The six faces of the box [lo, hi], each an n x n grid (walls wall_n x wall_n when given),
/// facing in (a room) or out (a solid box). `skip` leaves a face out (an open room). Returns each
/// face's first patch index.
std::array<int, kFaceCount> addBox(Scene& scene, glm::dvec3 lo, glm::dvec3 hi, int n, bool inward,
                                   int skip = -1, int face_offset = 0, int wall_n = -1) {
  if (wall_n < 0) wall_n = n;
  const glm::dvec3 s = hi - lo;
  const glm::dvec3 x(s.x, 0, 0), y(0, s.y, 0), z(0, 0, s.z);
  // (origin, eu, ev) with eu x ev pointing into the box.
  const std::array<std::array<glm::dvec3, 3>, kFaceCount> faces = {{
      {lo, x, y},
      {glm::dvec3(lo.x, lo.y, hi.z), y, x},
      {lo, y, z},
      {glm::dvec3(hi.x, lo.y, lo.z), z, y},
      {lo, z, x},
      {glm::dvec3(lo.x, hi.y, lo.z), x, z},
  }};
  std::array<int, kFaceCount> first{};
  first.fill(-1);
  for (int f = 0; f < kFaceCount; ++f) {
    if (f == skip) continue;
    const auto& [o, eu, ev] = faces[static_cast<size_t>(f)];
    const int g = f == kFloor || f == kCeiling ? n : wall_n;
    first[static_cast<size_t>(f)] = inward ? addGrid(scene, o, eu, ev, g, g, face_offset + f)
                                           : addGrid(scene, o, ev, eu, g, g, face_offset + f);
  }
  return first;
}

RayScene buildScene(const Scene& scene) {
  Expected<RayScene> built = RayScene::build(scene.vertices, scene.ids);
  EXPECT_TRUE(built.ok()) << (built.ok() ? "" : built.error().message);
  return std::move(built).value();
}

FormFactors compute(const Scene& scene, const RayScene& rays, const FormFactorOptions& options,
                    const std::vector<int>& sources = {}) {
  Expected<FormFactors> f = computeFormFactors(scene.set, rays, sources, options);
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().message);
  return std::move(f).value();
}

double entry(const SparseRows& m, int row, int column) {
  for (int64_t k = m.row_start[static_cast<size_t>(row)];
       k < m.row_start[static_cast<size_t>(row) + 1]; ++k) {
    if (m.column[static_cast<size_t>(k)] == column) return m.value[static_cast<size_t>(k)];
  }
  return 0.0;
}

/// The area-weighted form factor from the patches of one face to those of another:
/// F(A, B) = sum_{e in A} A_e sum_{s in B} F(e, s) / A_A.
double faceFormFactor(const Scene& scene, const SparseRows& m, int face_a, int face_b) {
  double sum = 0.0, area = 0.0;
  for (int e = 0; e < scene.set.size(); ++e) {
    const Patch& pe = scene.set.patches[static_cast<size_t>(e)];
    if (pe.face != face_a) continue;
    area += pe.area_m2;
    for (int64_t k = m.row_start[static_cast<size_t>(e)];
         k < m.row_start[static_cast<size_t>(e) + 1]; ++k) {
      const int s = m.column[static_cast<size_t>(k)];
      if (scene.set.patches[static_cast<size_t>(s)].face == face_b) {
        sum += pe.area_m2 * m.value[static_cast<size_t>(k)];
      }
    }
  }
  return sum / area;
}

/// The binomial standard error of a hemisphere estimate of F from `rays` rays (stratification
/// only makes the true error smaller, so this is a safe bound).
double binomialSigma(double f, double rays) { return std::sqrt(f * (1.0 - f) / rays); }

void expectStructure(const FormFactors& f, int patches) {
  const SparseRows& m = f.matrix;
  ASSERT_EQ(m.rows, patches);
  ASSERT_EQ(m.columns, patches);
  ASSERT_EQ(m.row_start.size(), static_cast<size_t>(patches) + 1);
  ASSERT_EQ(m.column.size(), m.value.size());
  ASSERT_EQ(f.escaped.size(), static_cast<size_t>(patches));
  ASSERT_EQ(f.explicit_source.size(), static_cast<size_t>(patches));
  for (int r = 0; r < patches; ++r) {
    for (int64_t k = m.row_start[static_cast<size_t>(r)];
         k < m.row_start[static_cast<size_t>(r) + 1]; ++k) {
      const float v = m.value[static_cast<size_t>(k)];
      ASSERT_TRUE(std::isfinite(v) && v > 0.0f && v <= 1.0f) << "row " << r << " value " << v;
      ASSERT_NE(m.column[static_cast<size_t>(k)], r) << "a patch sees itself";
      if (k > m.row_start[static_cast<size_t>(r)]) {
        ASSERT_LT(m.column[static_cast<size_t>(k) - 1], m.column[static_cast<size_t>(k)]);
      }
    }
    ASSERT_TRUE(std::isfinite(f.escaped[static_cast<size_t>(r)]));
  }
}

TEST(ParallelSquares, ClosedFormKnownValues) {
  // Unit squares at unit distance: 0.1998250 (the cube's opposite faces; Howell C-11 tables).
  EXPECT_NEAR(parallelSquaresFormFactor(1.0, 1.0), 0.1998250, 1e-6);
  // Scale invariance, and the limits: far apart ~ A / (pi d^2), very close -> 1.
  EXPECT_NEAR(parallelSquaresFormFactor(2.0, 2.0), parallelSquaresFormFactor(1.0, 1.0), 1e-12);
  EXPECT_NEAR(parallelSquaresFormFactor(1.0, 100.0), 1.0 / (M_PI * 1e4), 1e-8);
  EXPECT_GT(parallelSquaresFormFactor(1.0, 1e-3), 0.99);
  EXPECT_THROW(parallelSquaresFormFactor(1.0, 0.0), PreconditionError);
  EXPECT_THROW(parallelSquaresFormFactor(1.0, -1.0), PreconditionError);
}

TEST(FormFactorOptions, Check) {
  EXPECT_TRUE(FormFactorOptions{}.check());
  FormFactorOptions bad;
  bad.rays_per_patch = 0;
  EXPECT_FALSE(bad.check());
  bad = {};
  bad.source_samples = 0;
  EXPECT_FALSE(bad.check());
}

// Two unit squares facing each other at distance d, single patches and 4 x 4 grids.
class ParallelSquaresTest : public ::testing::TestWithParam<double> {};

TEST_P(ParallelSquaresTest, MatchesClosedFormAndReciprocity) {
  const double d = GetParam();
  const double analytic = parallelSquaresFormFactor(1.0, d);
  for (const int n : {1, 4}) {
    SCOPED_TRACE("grid " + std::to_string(n) + " x " + std::to_string(n));
    Scene scene;
    addGrid(scene, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, n, n, 0);  // facing +z
    addGrid(scene, {0, 0, d}, {0, 1, 0}, {1, 0, 0}, n, n, 1);  // facing -z
    const RayScene rays = buildScene(scene);
    FormFactorOptions options;
    options.rays_per_patch = n == 1 ? 4096 : 1024;
    const FormFactors f = compute(scene, rays, options);
    expectStructure(f, scene.set.size());
    EXPECT_EQ(f.rays_per_patch, options.rays_per_patch);
    EXPECT_EQ(f.rays_cast, int64_t{options.rays_per_patch} * scene.set.size());

    const double total_rays = double(options.rays_per_patch) * n * n;
    const double sigma = binomialSigma(analytic, total_rays);
    const double bottom_to_top = faceFormFactor(scene, f.matrix, 0, 1);
    const double top_to_bottom = faceFormFactor(scene, f.matrix, 1, 0);
    // 4 binomial sigmas, and at most 0.01 absolute (stratification keeps the error far below).
    EXPECT_NEAR(bottom_to_top, analytic, std::min(4.0 * sigma, 0.01));
    EXPECT_NEAR(top_to_bottom, analytic, std::min(4.0 * sigma, 0.01));

    // Reciprocity per patch pair: A_e F(e, s) = A_s F(s, e), within both estimates' errors.
    const int half = n * n;
    for (int e = 0; e < half; ++e) {
      for (int s = half; s < 2 * half; ++s) {
        const double fes = entry(f.matrix, e, s), fse = entry(f.matrix, s, e);
        const double mean = 0.5 * (fes + fse);
        const double pair_sigma =
            std::sqrt(2.0) * binomialSigma(std::max(mean, 1e-3), options.rays_per_patch);
        ASSERT_NEAR(fes, fse, 4.0 * pair_sigma) << "pair " << e << ", " << s;
      }
    }
    // Everything not seen by the other square escapes (the two squares alone are open).
    for (int e = 0; e < scene.set.size(); ++e) {
      EXPECT_NEAR(f.matrix.rowSum(e) + f.escaped[static_cast<size_t>(e)], 1.0, 1e-5);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Distances, ParallelSquaresTest, ::testing::Values(0.5, 1.0, 2.0));

TEST(FormFactors, ErrorShrinksWithRayCount) {
  // Mean absolute error of F(bottom, top) over seeds against C-11, unit squares at distance 1.
  Scene scene;
  addGrid(scene, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 0);
  addGrid(scene, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 1, 1, 1);
  const RayScene rays = buildScene(scene);
  const double analytic = parallelSquaresFormFactor(1.0, 1.0);
  std::vector<double> errors;
  for (const int k : {16, 64, 256, 1024, 4096}) {
    double error = 0.0;
    const int seeds = 16;
    for (int seed = 1; seed <= seeds; ++seed) {
      FormFactorOptions options;
      options.rays_per_patch = k;
      options.seed = static_cast<uint64_t>(seed);
      error += std::abs(entry(compute(scene, rays, options).matrix, 0, 1) - analytic);
    }
    errors.push_back(error / seeds);
    std::printf("parallel squares d=1: K=%5d  mean |F - F_exact| = %.2e  (binomial sigma %.2e)\n",
                k, errors.back(), binomialSigma(analytic, k));
  }
  // Each 16x more rays at least halves the error (Monte Carlo's 1/sqrt(K) gives 4x: whether a ray
  // hits depends on its start and direction together, which stratifying each apart does not
  // capture, so stratification gains a constant factor here, not a better rate).
  EXPECT_LT(errors[2], 0.5 * errors[0]);
  EXPECT_LT(errors[4], 0.5 * errors[2]);
  EXPECT_LT(errors[4], binomialSigma(analytic, 4096));
}

TEST(FormFactors, TrianglesAndTrapezoidsAreSampledUniformly) {
  // Reciprocity A_e F(e, s) = A_s F(s, e) between a unit square (z = 0.3, facing down, over the
  // narrow end) and, below it, a trapezoid (a quad that is no parallelogram) or the same trapezoid
  // as two triangles: sampling points non-uniformly over e would bias F(e, s) and break it.
  const glm::dvec3 a(0, 0, 0), b(2, 0, 0), c(1.5, 1, 0), d(0.5, 1, 0);
  for (const bool triangles : {false, true}) {
    SCOPED_TRACE(triangles ? "two triangles" : "trapezoid");
    Scene scene;
    const int square = addGrid(scene, {0.5, 0.6, 0.3}, {0, 1, 0}, {1, 0, 0}, 1, 1, 0);
    if (triangles) {
      addTriangle(scene, a, b, c, 1);
      addTriangle(scene, a, c, d, 1);
    } else {
      addPatch(scene, {a, b, c, d}, 1);
      ASSERT_NEAR(scene.set.patches.back().area_m2, 1.5, 1e-12);
    }
    const RayScene rays = buildScene(scene);
    FormFactorOptions options;
    options.rays_per_patch = 16384;
    const FormFactors f = compute(scene, rays, options);
    expectStructure(f, scene.set.size());
    for (int e = 1; e < scene.set.size(); ++e) {
      const Patch& pe = scene.set.patches[static_cast<size_t>(e)];
      const double forward = pe.area_m2 * entry(f.matrix, e, square);
      const double back = entry(f.matrix, square, e);  // the square's area is 1
      const double sigma = std::hypot(pe.area_m2 * binomialSigma(forward / pe.area_m2, 16384),
                                      binomialSigma(back, 16384));
      EXPECT_GT(back, 0.1);
      EXPECT_NEAR(forward, back, 4.0 * sigma) << "patch " << e;
    }
  }
}

TEST(FormFactors, ClosedCubeRowsSumToOneAndMatchClosedForms) {
  Scene scene;
  addBox(scene, {0, 0, 0}, {1, 1, 1}, 2, true);
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 1000;  // rounded up to 32^2
  const FormFactors f = compute(scene, rays, options);
  expectStructure(f, scene.set.size());
  ASSERT_EQ(f.rays_per_patch, 1024);
  EXPECT_TRUE(f.warnings.empty());
  for (int e = 0; e < scene.set.size(); ++e) {
    EXPECT_EQ(f.escaped[static_cast<size_t>(e)], 0.0f) << "patch " << e;
    EXPECT_NEAR(f.matrix.rowSum(e), 1.0, 1e-5) << "patch " << e;
  }
  // Opposite faces from C-11; the four adjacent ones share the rest (the summation rule).
  const double opposite = parallelSquaresFormFactor(1.0, 1.0);
  const double adjacent = (1.0 - opposite) / 4.0;
  EXPECT_NEAR(opposite, 0.1998250, 1e-6);
  EXPECT_NEAR(adjacent, 0.2000438, 1e-6);
  const double rays_per_face = 4.0 * f.rays_per_patch;
  for (int a = 0; a < kFaceCount; ++a) {
    for (int b = 0; b < kFaceCount; ++b) {
      const double measured = faceFormFactor(scene, f.matrix, a, b);
      if (a == b) {
        EXPECT_EQ(measured, 0.0);
        continue;
      }
      const bool opposed = (a / 2) == (b / 2);
      const double expected = opposed ? opposite : adjacent;
      EXPECT_NEAR(measured, expected, 4.0 * binomialSigma(expected, rays_per_face))
          << "face " << a << " to face " << b;
    }
  }
}

TEST(FormFactors, FurnaceGivesUniformIrradiance) {
  Scene scene;
  addBox(scene, {-1, -2, 0}, {2, 1, 2.5}, 3, true);
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 64;
  const FormFactors f = compute(scene, rays, options);
  const glm::dvec3 b(0.5, 1.0, 2.0);
  std::vector<glm::dvec3> radiosity(static_cast<size_t>(scene.set.size()), b), sigma;
  const std::vector<glm::dvec3> e = gatherIrradiance(f, radiosity, &sigma);
  ASSERT_EQ(e.size(), radiosity.size());
  for (size_t i = 0; i < e.size(); ++i) {
    EXPECT_EQ(f.escaped[i], 0.0f);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(e[i][c], b[c] * (1.0 - f.escaped[i]), 1e-5 * b[c]) << "patch " << i;
      EXPECT_LT(sigma[i][c], 1e-3 * b[c]);  // every ray sees the same B: no spread
    }
  }
}

TEST(FormFactors, OpenRoomEscapesAndWarns) {
  Scene scene;
  addBox(scene, {0, 0, 0}, {1, 1, 1}, 2, true, kCeiling);
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 256;
  const FormFactors f = compute(scene, rays, options);
  expectStructure(f, scene.set.size());
  double mean = 0.0;
  for (int e = 0; e < scene.set.size(); ++e) {
    const float esc = f.escaped[static_cast<size_t>(e)];
    EXPECT_GT(esc, 0.0f);
    EXPECT_NEAR(f.matrix.rowSum(e) + esc, 1.0, 1e-5);
    mean += esc / scene.set.size();
  }
  // Each face loses what it would have sent to the ceiling: about 0.2.
  EXPECT_NEAR(mean, 0.2, 0.02);
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings[0].find("escape or hit a back face"), std::string::npos) << f.warnings[0];
  EXPECT_NE(f.warnings[0].find("%"), std::string::npos);
}

TEST(FormFactors, InsideOutFaceCountsAsEscapedAndDegeneratePatchIsHarmless) {
  Scene scene;
  addBox(scene, {0, 0, 0}, {1, 1, 1}, 1, true, kCeiling);
  // The ceiling wound the wrong way (facing out of the room).
  const int ceiling = addGrid(scene, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 1, 1, kCeiling);
  // A zero-area patch (as a bad mesh might have), also listed as a source.
  const glm::dvec3 p(0.5, 0.5, 0.5);
  const int degenerate = addPatch(scene, {p, p, p, p}, 7);
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 256;
  const FormFactors f = compute(scene, rays, options, {degenerate, ceiling});
  expectStructure(f, scene.set.size());
  EXPECT_EQ(f.escaped[static_cast<size_t>(ceiling)], 1.0f);  // it faces the void
  EXPECT_NEAR(f.escaped[0], parallelSquaresFormFactor(1.0, 1.0),
              4.0 * binomialSigma(0.2, 256));  // the floor hits the ceiling's back
  EXPECT_EQ(f.matrix.rowSum(degenerate), 0.0);
  EXPECT_EQ(f.escaped[static_cast<size_t>(degenerate)], 0.0f);
  for (int e = 0; e < scene.set.size(); ++e) EXPECT_EQ(entry(f.matrix, e, degenerate), 0.0);
  EXPECT_FALSE(f.warnings.empty());
}

// A 2 m cube room, floor and ceiling in 5 x 5 patches of 0.4 m, each wall one patch (T-junctions
// along the wall bottoms and tops, still closed); the lamp is the ceiling's central patch.
struct LampRoom {
  Scene scene;
  int lamp = -1, floor_centre = -1, floor_corner = -1;
  std::array<int, kFaceCount> room{};
  explicit LampRoom(bool with_box) {
    room = addBox(scene, {0, 0, 0}, {2, 2, 2}, 5, true, -1, 0, 1);
    lamp = room[kCeiling] + 12;
    floor_centre = room[kFloor] + 12;
    floor_corner = room[kFloor];
    // A box straight under the lamp, as wide as it: it hides the lamp from the floor centre.
    if (with_box) addBox(scene, {0.8, 0.8, 0.8}, {1.2, 1.2, 1.0}, 1, false, -1, 10);
  }
};

TEST(FormFactors, ExplicitSourceAgreesWithDenseHemisphereAndIsLessNoisy) {
  const LampRoom room(false);
  const Scene& scene = room.scene;
  const RayScene rays = buildScene(scene);
  const auto& lamp_patch = scene.set.patches[static_cast<size_t>(room.lamp)];
  ASSERT_NEAR(lamp_patch.centre.x, 1.0, 1e-12);
  ASSERT_NEAR(lamp_patch.centre.y, 1.0, 1e-12);
  ASSERT_NEAR(lamp_patch.centre.z, 2.0, 1e-12);
  const double analytic = parallelSquaresFormFactor(0.4, 2.0);  // floor centre to lamp

  // Hemisphere only, dense.
  FormFactorOptions dense;
  dense.rays_per_patch = 16384;
  const FormFactors hemi = compute(scene, rays, dense);
  const double f_hemi = entry(hemi.matrix, room.floor_centre, room.lamp);
  const double sigma_hemi = binomialSigma(analytic, dense.rays_per_patch);
  EXPECT_NEAR(f_hemi, analytic, 4.0 * sigma_hemi);

  // Explicit, over seeds; and hemisphere-only with the same rays per receiver (256 + 16 -> 289).
  const int seeds = 8;
  std::vector<double> explicit_f, hemisphere_f;
  for (int seed = 1; seed <= seeds; ++seed) {
    FormFactorOptions options;
    options.rays_per_patch = 256;
    options.source_samples = 16;
    options.seed = static_cast<uint64_t>(seed);
    const FormFactors f = compute(scene, rays, options, {room.lamp});
    if (seed == 1) {
      expectStructure(f, scene.set.size());
      EXPECT_EQ(f.explicit_source[static_cast<size_t>(room.lamp)], 1);
      EXPECT_EQ(f.explicit_source[static_cast<size_t>(room.floor_centre)], 0);
      EXPECT_GT(f.rays_cast, int64_t{256} * scene.set.size());
    }
    explicit_f.push_back(entry(f.matrix, room.floor_centre, room.lamp));
    options.rays_per_patch = 256 + 16;
    hemisphere_f.push_back(
        entry(compute(scene, rays, options).matrix, room.floor_centre, room.lamp));
  }
  auto meanAndSpread = [](const std::vector<double>& v, double& mean, double& sd) {
    mean = 0.0;
    for (const double x : v) mean += x / v.size();
    double var = 0.0;
    for (const double x : v) var += (x - mean) * (x - mean) / (v.size() - 1);
    sd = std::sqrt(var);
  };
  double mean_explicit, sd_explicit, mean_hemisphere, sd_hemisphere;
  meanAndSpread(explicit_f, mean_explicit, sd_explicit);
  meanAndSpread(hemisphere_f, mean_hemisphere, sd_hemisphere);
  std::printf(
      "floor centre to lamp: exact %.5f, hemisphere K=16384 %.5f; over %d seeds: "
      "explicit %.5f +- %.5f, hemisphere-only K=289 %.5f +- %.5f\n",
      analytic, f_hemi, seeds, mean_explicit, sd_explicit, mean_hemisphere, sd_hemisphere);
  for (const double x : explicit_f) {
    EXPECT_NEAR(x, f_hemi, 4.0 * std::hypot(sigma_hemi, sd_explicit));
    EXPECT_NEAR(x, analytic, 0.03 * analytic);  // area sampling of a far pair: within 3%
  }
  EXPECT_LT(3.0 * sd_explicit, sd_hemisphere);
}

TEST(FormFactors, ExplicitPairsAreCountedOnce) {
  // Rows of the floor still sum to one when the lamp's share comes from area sampling and the
  // hemisphere rays that hit it are dropped (counting both would add F(e, lamp) ~ 0.01).
  const LampRoom room(false);
  const RayScene rays = buildScene(room.scene);
  FormFactorOptions options;
  options.rays_per_patch = 4096;
  const FormFactors f = compute(room.scene, rays, options, {room.lamp});
  double mean = 0.0, lamp_share = 0.0;
  for (int k = 0; k < 25; ++k) {
    const int e = room.room[kFloor] + k;
    EXPECT_EQ(f.escaped[static_cast<size_t>(e)], 0.0f);
    mean += f.matrix.rowSum(e) / 25.0;
    lamp_share += entry(f.matrix, e, room.lamp) / 25.0;
  }
  EXPECT_GT(lamp_share, 0.005);
  EXPECT_NEAR(mean, 1.0, 0.002);
}

TEST(FormFactors, BoxShadowsTheLamp) {
  const LampRoom open_room(false), shadowed(true);
  const RayScene rays_open = buildScene(open_room.scene), rays_box = buildScene(shadowed.scene);
  FormFactorOptions options;
  options.rays_per_patch = 256;
  const FormFactors without = compute(open_room.scene, rays_open, options, {open_room.lamp});
  const FormFactors with = compute(shadowed.scene, rays_box, options, {shadowed.lamp});
  expectStructure(with, shadowed.scene.set.size());
  EXPECT_GT(entry(without.matrix, open_room.floor_centre, open_room.lamp), 0.01);
  EXPECT_EQ(entry(with.matrix, shadowed.floor_centre, shadowed.lamp), 0.0);
  // The floor's corner patch sees all of the lamp past the box: the same area samples, so the
  // same value.
  EXPECT_NEAR(entry(with.matrix, shadowed.floor_corner, shadowed.lamp),
              entry(without.matrix, open_room.floor_corner, open_room.lamp), 1e-7);
  EXPECT_GT(entry(with.matrix, shadowed.floor_corner, shadowed.lamp), 0.0);
  // The box's top is near the lamp (1 m): a hemisphere pair, matching C-11 at distance 1.
  const int box_top = open_room.scene.set.size() + kCeiling;  // the outward box's upper face
  ASSERT_NEAR(shadowed.scene.set.patches[static_cast<size_t>(box_top)].normal.z, 1.0, 1e-12);
  const double expected = parallelSquaresFormFactor(0.4, 1.0);
  EXPECT_NEAR(entry(with.matrix, box_top, shadowed.lamp), expected,
              4.0 * binomialSigma(expected, 256));
  for (size_t e = 0; e < with.escaped.size(); ++e) EXPECT_EQ(with.escaped[e], 0.0f);
}

TEST(FormFactors, SameSeedSameMatrix) {
  const LampRoom room(true);
  const RayScene rays = buildScene(room.scene);
  FormFactorOptions options;
  options.rays_per_patch = 64;
  options.seed = 42;
  const FormFactors a = compute(room.scene, rays, options, {room.lamp});
  const FormFactors b = compute(room.scene, rays, options, {room.lamp});
  EXPECT_EQ(a.matrix.row_start, b.matrix.row_start);
  EXPECT_EQ(a.matrix.column, b.matrix.column);
  EXPECT_EQ(a.matrix.value, b.matrix.value);
  EXPECT_EQ(a.escaped, b.escaped);
  EXPECT_EQ(a.rays_cast, b.rays_cast);
  options.seed = 43;
  const FormFactors c = compute(room.scene, rays, options, {room.lamp});
  EXPECT_NE(a.matrix.value, c.matrix.value);
}

TEST(FormFactors, ProgressAndCancel) {
  Scene scene;
  addBox(scene, {0, 0, 0}, {1, 1, 1}, 6, true);  // 216 patches: several chunks
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 16;
  std::vector<double> fractions;
  Expected<FormFactors> done = computeFormFactors(scene.set, rays, {}, options,
                                                  [&](double fraction, std::string_view stage) {
                                                    EXPECT_EQ(stage, "form factors");
                                                    fractions.push_back(fraction);
                                                    return true;
                                                  });
  ASSERT_TRUE(done.ok());
  ASSERT_GE(fractions.size(), 3u);
  EXPECT_EQ(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
  for (size_t i = 1; i < fractions.size(); ++i) EXPECT_GT(fractions[i], fractions[i - 1]);

  int calls = 0;
  Expected<FormFactors> cancelled = computeFormFactors(
      scene.set, rays, {}, options, [&](double, std::string_view) { return ++calls < 2; });
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(cancelled.error().message, kCancelledMessage);
  EXPECT_EQ(calls, 2);
}

TEST(FormFactors, BadInputIsAnError) {
  Scene scene;
  addBox(scene, {0, 0, 0}, {1, 1, 1}, 1, true);
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 16;

  Expected<FormFactors> empty = computeFormFactors(PatchSet{}, rays, {}, options);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("no patches"), std::string::npos);

  // A scene from another, larger patch set: ids beyond these patches.
  Scene bigger = scene;
  addGrid(bigger, {0.2, 0.2, 0.5}, {0.5, 0, 0}, {0, 0.5, 0}, 1, 1, 9);
  const RayScene other = buildScene(bigger);
  Expected<FormFactors> mismatch = computeFormFactors(scene.set, other, {}, options);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().message.find("has id 6"), std::string::npos)
      << mismatch.error().message;
  // A scene missing a patch.
  Expected<FormFactors> missing = computeFormFactors(bigger.set, rays, {}, options);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("patch 6"), std::string::npos);

  Expected<FormFactors> bad_source = computeFormFactors(scene.set, rays, {17}, options);
  ASSERT_FALSE(bad_source.ok());
  EXPECT_NE(bad_source.error().message.find("explicit source 17"), std::string::npos);

  options.rays_per_patch = 0;
  EXPECT_THROW((void)computeFormFactors(scene.set, rays, {}, options), PreconditionError);
}

TEST(FormFactors, ThousandPatchRoomIsClosed) {
  // 6 x 13^2 = 1014 patches, 256 rays each: every row sums to one; reports the time.
  Scene scene;
  addBox(scene, {0, 0, 0}, {4, 3, 2.5}, 13, true);
  const RayScene rays = buildScene(scene);
  FormFactorOptions options;
  options.rays_per_patch = 256;
  const FormFactors f = compute(scene, rays, options);
  EXPECT_EQ(f.rays_cast, int64_t{256} * scene.set.size());
  double worst = 0.0;
  for (int e = 0; e < scene.set.size(); ++e) {
    worst = std::max(worst, std::abs(f.matrix.rowSum(e) + f.escaped[static_cast<size_t>(e)] - 1.0));
  }
  EXPECT_LT(worst, 1e-5);
  std::printf("%d patches x %d rays: %.1f ms, %.2f M rays/s, %lld non-zeros, escaped area %g\n",
              scene.set.size(), f.rays_per_patch, f.milliseconds,
              f.rays_cast / (f.milliseconds * 1e3), static_cast<long long>(f.matrix.nonZeros()),
              static_cast<double>(std::accumulate(f.escaped.begin(), f.escaped.end(), 0.0f)));
}

}  // namespace
}  // namespace relume
