// Form factors with visibility (form_factors.h; paper section 3.2, EQ3; issue 4 "Irradiance").
//
// Per patch e, one TBB task does all of e's work with its own random stream seeded from
// (seed, e), so the matrix does not depend on how TBB schedules the tasks:
//  1. the explicit pairs: for every listed bright source s far enough from e, F(e, s) by area
//     sampling with shadow rays;
//  2. the hemisphere: K = n^2 cosine-weighted rays, sample k taking direction cell k of an n x n
//     jittered grid (Malley's method: concentric disc, lifted to the hemisphere) and position
//     cell perm[k] of a second jittered grid (a random permutation, so where a ray starts and
//     where it goes are not correlated); a front hit on s adds 1/K to F(e, s) unless (e, s) is an
//     explicit pair, a miss or a back hit counts as escaped.
// Rows are assembled in patch order afterwards (sorted columns).
#include "reconstruct/radiometry/form_factors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "reconstruct/base/sampling.h"

namespace relume {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

bool FormFactorOptions::check() const {
  // The caps keep one patch's work (K rays, M shadow rays per source) within reason and the
  // square roots below within int.
  return rays_per_patch >= 1 && rays_per_patch <= (1 << 20) && source_samples >= 1 &&
         source_samples <= (1 << 16);
}

double parallelSquaresFormFactor(double side, double distance) {
  RELUME_REQUIRE(std::isfinite(distance) && distance > 0.0,
                 "the distance between the squares must be positive");
  RELUME_REQUIRE(std::isfinite(side) && side > 0.0, "the side of the squares must be positive");
  // Howell's catalogue C-11: directly opposed parallel rectangles a x b at distance c, with
  // X = a / c, Y = b / c:
  //   F = 2 / (pi X Y) [ ln sqrt((1 + X^2)(1 + Y^2) / (1 + X^2 + Y^2))
  //                      + X sqrt(1 + Y^2) atan(X / sqrt(1 + Y^2))
  //                      + Y sqrt(1 + X^2) atan(Y / sqrt(1 + X^2)) - X atan X - Y atan Y ].
  const double x = side / distance, y = side / distance;
  const double x2 = x * x, y2 = y * y;
  const double sx = std::sqrt(1.0 + x2), sy = std::sqrt(1.0 + y2);
  const double bracket = 0.5 * std::log((1.0 + x2) * (1.0 + y2) / (1.0 + x2 + y2)) +
                         x * sy * std::atan(x / sy) + y * sx * std::atan(y / sx) -
                         x * std::atan(x) - y * std::atan(y);
  return 2.0 / (kPi * x * y) * bracket;
}

namespace {

// One stream per patch, seeded from (seed, patch). irradiance_volume.cpp mixes (seed, index)
// differently; each keeps its own so fixed-seed results stay as they were.
SplitMix64 patchRng(uint64_t seed, int patch) {
  SplitMix64 mix{seed};
  SplitMix64 rng{mix.next() ^ (0xD1B54A32D192ED03ull * (static_cast<uint64_t>(patch) + 1))};
  rng.next();
  return rng;
}

void shuffle(std::vector<int>& cells, SplitMix64& rng) {
  std::iota(cells.begin(), cells.end(), 0);
  for (int i = static_cast<int>(cells.size()) - 1; i > 0; --i) {
    std::swap(cells[static_cast<size_t>(i)], cells[static_cast<size_t>(rng.below(i + 1))]);
  }
}

/// A jittered point in cell `cell` of an n x n grid over the unit square.
void jittered(int cell, int n, SplitMix64& rng, double& u, double& v) {
  u = (cell % n + rng.uniform()) / n;
  v = (cell / n + rng.uniform()) / n;
}

int ceilSqrt(int x) {
  int n = static_cast<int>(std::sqrt(static_cast<double>(x)));
  while (n * n < x) ++n;
  while (n > 1 && (n - 1) * (n - 1) >= x) --n;
  return std::max(n, 1);
}

/// An orthonormal basis around unit n (Duff et al. 2017, "Building an orthonormal basis,
/// revisited"): branchless and continuous except at n.z = 0's sign flip, no near-zero division.
void orthonormalBasis(const glm::dvec3& n, glm::dvec3& b1, glm::dvec3& b2) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  b1 = glm::dvec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
  b2 = glm::dvec3(b, sign + n.y * n.y * a, -n.y);
}

/// A cosine-weighted direction in the local frame (z up) from the unit square: Shirley and
/// Chiu's concentric map to the disc (keeps the strata compact), lifted to the hemisphere
/// (Malley's method).
glm::dvec3 cosineDirection(double u, double v) {
  const double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
  double x = 0.0, y = 0.0;
  if (a != 0.0 || b != 0.0) {
    double r, phi;
    if (std::abs(a) > std::abs(b)) {
      r = a;
      phi = (kPi / 4.0) * (b / a);
    } else {
      r = b;
      phi = (kPi / 2.0) - (kPi / 4.0) * (a / b);
    }
    x = r * std::cos(phi);
    y = r * std::sin(phi);
  }
  return {x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))};
}

/// A uniform point in a triangle from the unit square (the square-root warp).
glm::dvec3 trianglePoint(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, double u,
                         double v) {
  const double su = std::sqrt(u);
  return a * (1.0 - su) + b * (su * (1.0 - v)) + c * (su * v);
}

/// A uniform point on the patch from the unit square, keeping strata compact: a parallelogram
/// maps bilinearly (area-preserving there); another convex quad is split along u into its two
/// triangles in proportion to their areas.
glm::dvec3 patchPoint(const Patch& p, double u, double v) {
  const auto& c = p.corners;
  if (p.corner_count == 3) return trianglePoint(c[0], c[1], c[2], u, v);
  const glm::dvec3 skew = c[0] + c[2] - c[1] - c[3];
  const double scale = glm::length(c[2] - c[0]) + glm::length(c[3] - c[1]);
  if (glm::length(skew) <= 1e-9 * scale) return c[0] + u * (c[1] - c[0]) + v * (c[3] - c[0]);
  const double area_a = glm::length(glm::cross(c[1] - c[0], c[2] - c[0]));
  const double area_b = glm::length(glm::cross(c[2] - c[0], c[3] - c[0]));
  if (!(area_a + area_b > 0.0)) return c[0];
  const double split = area_a / (area_a + area_b);
  if (u < split) return trianglePoint(c[0], c[1], c[2], u / split, v);
  return trianglePoint(c[0], c[2], c[3], (u - split) / std::max(1.0 - split, 1e-300), v);
}

bool usable(const Patch& p) {
  return p.area_m2 > 0.0 && std::isfinite(p.area_m2) && std::isfinite(glm::length(p.normal)) &&
         std::abs(glm::length(p.normal) - 1.0) < 1e-3;
}

/// Whether every corner of `patch` lies on or behind the plane of `other` (no light passes).
bool behindPlane(const Patch& patch, const Patch& other) {
  for (int k = 0; k < patch.corner_count; ++k) {
    if (glm::dot(patch.corners[static_cast<size_t>(k)] - other.centre, other.normal) > 0.0) {
      return false;
    }
  }
  return true;
}

glm::vec3 toFloat(const glm::dvec3& v) { return glm::vec3(v); }

struct Context {
  const PatchSet* patches = nullptr;
  const RayScene* scene = nullptr;
  std::vector<int> sources;    // sorted, unique
  std::vector<double> radius;  // per patch, largest centre-to-corner distance
  int grid = 1;                // hemisphere strata per axis, K = grid^2
  int source_grid = 1;         // explicit strata per axis, M = source_grid^2
  double epsilon = 1e-4;       // ray origin offset
  uint64_t seed = 1;
};

struct PatchRow {
  std::vector<std::pair<int, float>> entries;  // sorted by column
  int escaped = 0;
  int64_t rays = 0;
};

/// (form_factors.h) F(e, s) = A_s / M sum_k cos_e cos_s / (pi r^2) V over M stratified point
/// pairs; only called for far pairs, so r > radius_e + radius_s > 0 and nothing blows up.
double explicitFormFactor(const Context& ctx, int e, int s, SplitMix64& rng, std::vector<int>& perm,
                          int64_t& rays) {
  const Patch& pe = ctx.patches->patches[static_cast<size_t>(e)];
  const Patch& ps = ctx.patches->patches[static_cast<size_t>(s)];
  const int m = ctx.source_grid, count = m * m;
  perm.resize(static_cast<size_t>(count));
  shuffle(perm, rng);
  double sum = 0.0;
  for (int k = 0; k < count; ++k) {
    double u, v;
    jittered(k, m, rng, u, v);
    const glm::dvec3 xe = patchPoint(pe, u, v);
    jittered(perm[static_cast<size_t>(k)], m, rng, u, v);
    const glm::dvec3 xs = patchPoint(ps, u, v);
    const glm::dvec3 d = xs - xe;
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0.0)) continue;
    const glm::dvec3 w = d / std::sqrt(r2);
    const double cos_e = glm::dot(pe.normal, w), cos_s = -glm::dot(ps.normal, w);
    if (cos_e <= 0.0 || cos_s <= 0.0) continue;
    // The shadow ray runs between the two points lifted off their surfaces, so neither patch
    // (nor a face meeting it at an edge) occludes its own ends.
    const glm::dvec3 from = xe + ctx.epsilon * pe.normal, to = xs + ctx.epsilon * ps.normal;
    ++rays;
    if (ctx.scene->occluded(toFloat(from), toFloat(to - from), 0.0f, 1.0f)) continue;
    sum += cos_e * cos_s / (kPi * r2);
  }
  return ps.area_m2 * sum / count;
}

void formFactorsOfPatch(const Context& ctx, int e, PatchRow& row) {
  const PatchSet& set = *ctx.patches;
  const Patch& pe = set.patches[static_cast<size_t>(e)];
  if (!usable(pe)) return;  // degenerate: no area to leave, an empty row
  SplitMix64 rng = patchRng(ctx.seed, e);
  std::vector<int> perm;

  // 1. Explicit pairs (sorted like ctx.sources).
  std::vector<int> explicit_columns;
  std::vector<std::pair<int, float>> explicit_entries;
  for (const int s : ctx.sources) {
    if (s == e) continue;
    const Patch& ps = set.patches[static_cast<size_t>(s)];
    const double distance = glm::length(ps.centre - pe.centre);
    if (!(distance >
          2.0 * (ctx.radius[static_cast<size_t>(e)] + ctx.radius[static_cast<size_t>(s)]))) {
      continue;  // a near pair: the hemisphere estimate keeps it
    }
    explicit_columns.push_back(s);
    if (!usable(ps) || behindPlane(ps, pe) || behindPlane(pe, ps)) continue;  // F = 0
    const double f = explicitFormFactor(ctx, e, s, rng, perm, row.rays);
    if (f > 0.0) explicit_entries.emplace_back(s, static_cast<float>(f));
  }

  // 2. Hemisphere rays.
  const int n = ctx.grid, count = n * n;
  glm::dvec3 t1, t2;
  orthonormalBasis(pe.normal, t1, t2);
  perm.resize(static_cast<size_t>(count));
  shuffle(perm, rng);
  std::vector<int> hits;
  hits.reserve(static_cast<size_t>(count));
  const int patch_count = set.size();
  for (int k = 0; k < count; ++k) {
    double u, v;
    jittered(k, n, rng, u, v);
    const glm::dvec3 local = cosineDirection(u, v);
    const glm::dvec3 dir = local.x * t1 + local.y * t2 + local.z * pe.normal;
    jittered(perm[static_cast<size_t>(k)], n, rng, u, v);
    const glm::dvec3 origin = patchPoint(pe, u, v) + ctx.epsilon * pe.normal;
    const RayHit hit = ctx.scene->intersect(toFloat(origin), toFloat(dir));
    // A planar patch cannot see itself: a self hit is a numerical leak, counted as escaped.
    if (!hit.hit() || !hit.front || hit.id == e || hit.id >= patch_count) {
      ++row.escaped;
    } else if (!std::binary_search(explicit_columns.begin(), explicit_columns.end(), hit.id)) {
      hits.push_back(hit.id);
    }  // else: this pair is counted by the area-sampled estimate
  }
  row.rays += count;

  std::sort(hits.begin(), hits.end());
  std::vector<std::pair<int, float>> entries;
  for (size_t i = 0; i < hits.size();) {
    size_t j = i;
    while (j < hits.size() && hits[j] == hits[i]) ++j;
    entries.emplace_back(hits[i], static_cast<float>(static_cast<double>(j - i) / count));
    i = j;
  }
  // The two lists have disjoint columns (explicit columns never enter `hits`).
  row.entries.resize(entries.size() + explicit_entries.size());
  std::merge(entries.begin(), entries.end(), explicit_entries.begin(), explicit_entries.end(),
             row.entries.begin());
}

}  // namespace

Expected<FormFactors> computeFormFactors(const PatchSet& patches, const RayScene& scene,
                                         const std::vector<int>& explicit_sources,
                                         const FormFactorOptions& options,
                                         const ProgressFn& progress) {
  RELUME_REQUIRE(options.check(), "FormFactorOptions out of range");
  const auto start = std::chrono::steady_clock::now();
  const int count = patches.size();
  if (count == 0) return Error{"form factors: there are no patches"};

  // The scene must be the patches' own: every triangle's id a patch index, every patch present.
  std::vector<uint8_t> covered(static_cast<size_t>(count), 0);
  for (int t = 0; t < scene.triangleCount(); ++t) {
    const int id = scene.triangleId(t);
    if (id < 0 || id >= count) {
      return Error{"form factors: ray scene triangle " + std::to_string(t) + " has id " +
                   std::to_string(id) + ", not a patch index (there are " + std::to_string(count) +
                   " patches)"};
    }
    covered[static_cast<size_t>(id)] = 1;
  }
  for (int e = 0; e < count; ++e) {
    if (!covered[static_cast<size_t>(e)]) {
      return Error{"form factors: patch " + std::to_string(e) +
                   " has no triangle in the ray scene (the scene was not built from these "
                   "patches)"};
    }
  }

  Context ctx;
  ctx.patches = &patches;
  ctx.scene = &scene;
  ctx.seed = options.seed;
  ctx.grid = ceilSqrt(options.rays_per_patch);
  ctx.source_grid = ceilSqrt(options.source_samples);
  ctx.sources = explicit_sources;
  std::sort(ctx.sources.begin(), ctx.sources.end());
  ctx.sources.erase(std::unique(ctx.sources.begin(), ctx.sources.end()), ctx.sources.end());
  for (const int s : ctx.sources) {
    if (s < 0 || s >= count) {
      return Error{"form factors: explicit source " + std::to_string(s) +
                   " is not a patch index (there are " + std::to_string(count) + " patches)"};
    }
  }

  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  ctx.radius.assign(static_cast<size_t>(count), 0.0);
  for (int e = 0; e < count; ++e) {
    const Patch& p = patches.patches[static_cast<size_t>(e)];
    double r = 0.0;
    for (int k = 0; k < p.corner_count; ++k) {
      const glm::dvec3& c = p.corners[static_cast<size_t>(k)];
      lo = glm::min(lo, c);
      hi = glm::max(hi, c);
      r = std::max(r, glm::length(c - p.centre));
    }
    ctx.radius[static_cast<size_t>(e)] = std::isfinite(r) ? r : 0.0;
  }
  const double extent = glm::length(hi - lo);
  ctx.epsilon = rayEpsilon(std::isfinite(extent) ? static_cast<float>(extent) : 1.0f);

  // Parallel over chunks of patches, from this thread, so progress calls stay serialised and a
  // cancel stops within one chunk.
  std::vector<PatchRow> rows(static_cast<size_t>(count));
  const int chunk = std::max(16, (count + 49) / 50);
  if (!reportProgress(progress, 0.0, "form factors")) return Error{kCancelledMessage};
  for (int begin = 0; begin < count; begin += chunk) {
    const int end = std::min(count, begin + chunk);
    tbb::parallel_for(tbb::blocked_range<int>(begin, end), [&](const tbb::blocked_range<int>& r) {
      for (int e = r.begin(); e != r.end(); ++e)
        formFactorsOfPatch(ctx, e, rows[static_cast<size_t>(e)]);
    });
    if (!reportProgress(progress, static_cast<double>(end) / count, "form factors")) {
      return Error{kCancelledMessage};
    }
  }

  FormFactors out;
  out.rays_per_patch = ctx.grid * ctx.grid;
  SparseRows& m = out.matrix;
  m.rows = m.columns = count;
  m.row_start.assign(1, 0);
  m.row_start.reserve(static_cast<size_t>(count) + 1);
  out.escaped.resize(static_cast<size_t>(count));
  out.explicit_source.assign(static_cast<size_t>(count), 0);
  for (const int s : ctx.sources) out.explicit_source[static_cast<size_t>(s)] = 1;
  double escaped_area = 0.0, area = 0.0;
  for (int e = 0; e < count; ++e) {
    const PatchRow& row = rows[static_cast<size_t>(e)];
    for (const auto& [column, value] : row.entries) {
      m.column.push_back(column);
      m.value.push_back(value);
    }
    m.row_start.push_back(static_cast<int64_t>(m.column.size()));
    const double escaped = static_cast<double>(row.escaped) / out.rays_per_patch;
    out.escaped[static_cast<size_t>(e)] = static_cast<float>(escaped);
    out.rays_cast += row.rays;
    const double a = patches.patches[static_cast<size_t>(e)].area_m2;
    if (a > 0.0 && std::isfinite(a)) {
      escaped_area += a * escaped;
      area += a;
    }
  }
  const double escaped_fraction = area > 0.0 ? escaped_area / area : 0.0;
  if (escaped_fraction > 0.01) {
    char text[64];
    std::snprintf(text, sizeof text, "%.1f%%", 100.0 * escaped_fraction);
    out.warnings.push_back(std::string(text) +
                           " of the hemisphere rays escape or hit a back face: the mesh is open "
                           "or has faces turned the wrong way");
  }
  out.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace relume
