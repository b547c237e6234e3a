// The irradiance volume (irradiance_volume.h; paper section 4.1 after Greger et al. 1998): per
// grid point, gather the radiance of the patches by stratified rays over the sphere, project it
// onto order-2 spherical harmonics and convolve with the clamped cosine (Ramamoorthi and Hanrahan
// 2001), twice (all patches; all but the important lights). Points inside furniture or outside
// the room are filled from their valid neighbours.
#include "reconstruct/radiometry/irradiance_volume.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "reconstruct/base/finite.h"
#include "reconstruct/base/sampling.h"

namespace relume {

namespace {

constexpr double kPi = std::numbers::pi;
// A point is invalid when more than this fraction of its rays hit a back face (it lies inside a
// box) or escape (it lies outside the room, or the mesh has a large gap there). A valid point
// near a gap loses a little light; a point inside furniture reads nearly all back faces.
constexpr double kInvalidFraction = 0.25;
// Limits that keep the grid's and the rays' counts far from overflow and the memory sane.
constexpr int kMaxResolution = 512;
constexpr int kMaxRaysPerPoint = 1 << 20;

// The real SH basis of order 2 at a unit direction, in the header's (l,m) order.
std::array<double, 9> shBasis(const glm::dvec3& d) {
  return {0.282095,
          0.488603 * d.y,
          0.488603 * d.z,
          0.488603 * d.x,
          1.092548 * d.x * d.y,
          1.092548 * d.y * d.z,
          0.315392 * (3.0 * d.z * d.z - 1.0),
          1.092548 * d.x * d.z,
          0.546274 * (d.x * d.x - d.y * d.y)};
}

// The clamped cosine's SH coefficients per band (Ramamoorthi and Hanrahan 2001, eq. 8):
// E_lm = A_l L_lm with A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4.
constexpr std::array<double, 9> kCosineBand = {
    kPi,       2.0 * kPi / 3.0, 2.0 * kPi / 3.0, 2.0 * kPi / 3.0, kPi / 4.0,
    kPi / 4.0, kPi / 4.0,       kPi / 4.0,       kPi / 4.0};

// Each grid point seeds its own stream from (seed, index), so the result does not depend on how
// TBB splits the work.
SplitMix64 pointRng(uint64_t seed, int64_t index) {
  SplitMix64 mix{seed};
  const uint64_t a = mix.next();
  SplitMix64 mix_index{a ^ static_cast<uint64_t>(index) * 0xD1B54A32D192ED03ull};
  return SplitMix64{mix_index.next()};
}

std::string str(const glm::dvec3& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "(%.4g, %.4g, %.4g)", v.x, v.y, v.z);
  return buffer;
}

// What one grid point's rays found.
struct PointResult {
  IrradianceSH all{};
  IrradianceSH unimportant{};
  int back = 0;    // rays that struck a back face
  int escape = 0;  // rays that left the scene
};

/// The important lights integrated over their area (see the header): each patch's samples are
/// stratified points with their share of its area, each visible one adding L dA cos_s / r^2.
/// A point and a light patch are a far pair when the point lies farther from the patch's centre
/// than kFarPairRadii times its radius: there the area estimate is sharp, while near a lamp its
/// 1/r^2 makes it noisy and the sphere rays (which see a near lamp as a large solid angle) are
/// the better estimator. Each (point, patch) pair uses exactly one of them, so nothing is
/// counted twice or left out (the form factors' rule, form_factors.h).
constexpr double kFarPairRadii = 1.5;

struct ExplicitLights {
  std::vector<const Patch*> patches;  // the important patches
  std::vector<int> ids;               // their indices (for the radiosity)
  std::vector<double> radius;         // each patch's largest centre-to-corner distance
  std::vector<int> light_of_patch;    // patch id -> index into `patches`, -1 when not important
  int samples_per_axis = 0;           // samples per patch = samples_per_axis^2
  float epsilon = 1e-4f;
  bool enabled() const { return samples_per_axis > 0 && !patches.empty(); }
  bool farPair(size_t light, const glm::dvec3& point) const {
    const double d = glm::length(point - patches[light]->centre);
    return d > kFarPairRadii * radius[light];
  }
};

/// A point of a patch for (u, v) in [0,1)^2 and the area it stands for per unit (u, v) square:
/// triangles by the square-root warp (uniform, weight = area), quads bilinearly with the
/// bilinear map's Jacobian as weight (exact for any planar quad).
glm::dvec3 patchPoint(const Patch& patch, double u, double v, double* area_weight) {
  const auto& c = patch.corners;
  if (patch.corner_count == 3) {
    const double su = std::sqrt(u);
    *area_weight = patch.area_m2;
    return c[0] * (1.0 - su) + c[1] * (su * (1.0 - v)) + c[2] * (su * v);
  }
  const glm::dvec3 du = (c[1] - c[0]) * (1.0 - v) + (c[2] - c[3]) * v;
  const glm::dvec3 dv = (c[3] - c[0]) * (1.0 - u) + (c[2] - c[1]) * u;
  *area_weight = glm::length(glm::cross(du, dv));
  return c[0] * ((1.0 - u) * (1.0 - v)) + c[1] * (u * (1.0 - v)) + c[2] * (u * v) +
         c[3] * ((1.0 - u) * v);
}

PointResult gatherPoint(const RayScene& scene, const std::vector<glm::dvec3>& radiosity,
                        const std::vector<uint8_t>& important, const glm::dvec3& point, int strata,
                        SplitMix64 rng, const ExplicitLights& lights) {
  std::array<glm::dvec3, 9> sum_all{}, sum_unimportant{};
  for (auto& c : sum_all) c = glm::dvec3(0.0);
  for (auto& c : sum_unimportant) c = glm::dvec3(0.0);
  PointResult out;
  const glm::vec3 origin(point);
  const auto cast = [&](const glm::dvec3& dir) {
    const RayHit hit = scene.intersect(origin, glm::vec3(dir));
    if (!hit.hit()) {
      ++out.escape;
      return;
    }
    if (!hit.front) {
      ++out.back;
      return;
    }
    const size_t s = static_cast<size_t>(hit.id);
    const glm::dvec3 radiance = radiosity[s] / kPi;  // L = B / pi (diffuse patches)
    const std::array<double, 9> y = shBasis(dir);
    const bool skip = !important.empty() && important[s] != 0;
    // With explicit lights, the important patches' directions belong to their area estimate.
    const bool in_all = !(skip && lights.enabled() &&
                          lights.farPair(static_cast<size_t>(lights.light_of_patch[s]), point));
    for (size_t k = 0; k < 9; ++k) {
      const glm::dvec3 term = radiance * y[k];
      if (in_all) sum_all[k] += term;
      if (!skip) sum_unimportant[k] += term;
    }
  };
  const auto direction = [&](int i, int j) {
    const double cos_theta = 1.0 - 2.0 * (i + rng.uniform()) / strata;
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double phi = 2.0 * kPi * (j + rng.uniform()) / strata;
    return glm::dvec3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta);
  };
  // Jittered strata on (cos theta, phi): uniform in solid angle over the whole sphere, each ray
  // weighted 4 pi / K. The lower half of the strata takes the antipodes of the upper half's rays
  // (for an even m, -d of stratum (i, j) lies in stratum (m-1-i, j+m/2), so still one ray per
  // stratum; every ray stays uniform in its region, so the estimate stays unbiased). The odd bands
  // of a uniform room then cancel exactly: the worst furnace error of a 4^3 grid at 1024 rays went
  // from 1.0% to 0.7%. An odd m leaves its middle row independently jittered.
  for (int i = 0; i < strata / 2; ++i) {
    for (int j = 0; j < strata; ++j) {
      const glm::dvec3 dir = direction(i, j);
      cast(dir);
      cast(-dir);
    }
  }
  if (strata % 2 == 1) {
    for (int j = 0; j < strata; ++j) cast(direction(strata / 2, j));
  }
  const double weight = 4.0 * kPi / (static_cast<double>(strata) * strata);
  std::array<glm::dvec3, 9> sum_direct{};
  for (auto& c : sum_direct) c = glm::dvec3(0.0);
  if (lights.enabled()) {
    const int m = lights.samples_per_axis;
    const double cell = 1.0 / m;
    for (size_t l = 0; l < lights.patches.size(); ++l) {
      if (!lights.farPair(l, point)) continue;  // the sphere rays count this one
      const Patch& patch = *lights.patches[l];
      const glm::dvec3 radiance = radiosity[static_cast<size_t>(lights.ids[l])] / kPi;
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) {
          double area_weight = 0.0;
          const glm::dvec3 q = patchPoint(patch, (i + rng.uniform()) * cell,
                                          (j + rng.uniform()) * cell, &area_weight);
          const glm::dvec3 d = q - point;
          const double r2 = glm::dot(d, d);
          if (!(r2 > 1e-12)) continue;
          const double r = std::sqrt(r2);
          const double cos_light = -glm::dot(patch.normal, d) / r;
          if (cos_light <= 0.0) continue;  // the point is behind the lamp
          // A shadow ray up to just short of the lamp (t in units of d).
          const float slack = lights.epsilon / static_cast<float>(r);
          if (scene.occluded(origin, glm::vec3(d), slack, 1.0f - slack)) continue;
          const double solid_angle = area_weight * cell * cell * cos_light / r2;
          const std::array<double, 9> y = shBasis(d / r);
          for (size_t k = 0; k < 9; ++k) sum_direct[k] += radiance * (solid_angle * y[k]);
        }
      }
    }
  }
  for (size_t k = 0; k < 9; ++k) {
    out.all[k] = glm::vec3((sum_all[k] * weight + sum_direct[k]) * kCosineBand[k]);
    out.unimportant[k] = glm::vec3(sum_unimportant[k] * (weight * kCosineBand[k]));
  }
  return out;
}

// Fills the invalid points from their valid 6-neighbours: each pass gives every unfilled point
// that touches a filled one the average of those (read from the previous pass, so the result does
// not depend on the scan order), until all are filled. False when no point is valid.
bool fillInvalid(IrradianceVolume& volume) {
  const int nx = volume.nx, ny = volume.ny, nz = volume.nz;
  std::vector<uint8_t> filled(volume.invalid.size());
  size_t remaining = 0;
  for (size_t i = 0; i < filled.size(); ++i) {
    filled[i] = volume.invalid[i] ? 0 : 1;
    remaining += volume.invalid[i] ? 1 : 0;
  }
  if (remaining == filled.size()) return false;
  struct Update {
    int index;
    IrradianceSH all, unimportant;
  };
  std::vector<Update> updates;
  while (remaining > 0) {
    updates.clear();
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
          const int p = volume.index(x, y, z);
          if (filled[static_cast<size_t>(p)]) continue;
          const int neighbours[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z},
                                        {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
          Update u{p, {}, {}};
          for (size_t k = 0; k < 9; ++k) u.all[k] = u.unimportant[k] = glm::vec3(0.0f);
          int count = 0;
          for (const auto& q : neighbours) {
            if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= nx || q[1] >= ny || q[2] >= nz) {
              continue;
            }
            const size_t n = static_cast<size_t>(volume.index(q[0], q[1], q[2]));
            if (!filled[n]) continue;
            for (size_t k = 0; k < 9; ++k) {
              u.all[k] += volume.all[n][k];
              u.unimportant[k] += volume.unimportant[n][k];
            }
            ++count;
          }
          if (count == 0) continue;
          for (size_t k = 0; k < 9; ++k) {
            u.all[k] /= static_cast<float>(count);
            u.unimportant[k] /= static_cast<float>(count);
          }
          updates.push_back(u);
        }
      }
    }
    // The grid is connected, so every pass fills at least one point while any is valid.
    RELUME_ASSERT(!updates.empty());
    if (updates.empty()) return false;
    for (const Update& u : updates) {
      const size_t p = static_cast<size_t>(u.index);
      volume.all[p] = u.all;
      volume.unimportant[p] = u.unimportant;
      filled[p] = 1;
    }
    remaining -= updates.size();
  }
  return true;
}

}  // namespace

glm::vec3 evaluateIrradianceSH(const IrradianceSH& sh, const glm::dvec3& normal) {
  const std::array<double, 9> y = shBasis(normal);
  glm::dvec3 e(0.0);
  for (size_t k = 0; k < 9; ++k) e += glm::dvec3(sh[k]) * y[k];
  return glm::vec3(e);
}

void addSmallSourceSH(const glm::dvec3& direction, const glm::dvec3& radiance_solid_angle,
                      IrradianceSH* sh) {
  const std::array<double, 9> y = shBasis(direction);
  for (size_t k = 0; k < 9; ++k) {
    (*sh)[k] += glm::vec3(radiance_solid_angle * (y[k] * kCosineBand[k]));
  }
}

bool IrradianceVolumeOptions::check() const {
  const auto resolution_ok = [](int n) { return n >= 2 && n <= kMaxResolution; };
  return resolution_ok(resolution_x) && resolution_ok(resolution_y) &&
         resolution_ok(resolution_z) && rays_per_point >= 1 && rays_per_point <= kMaxRaysPerPoint &&
         std::isfinite(inset_m) && inset_m >= 0.0 && important_samples >= 0 &&
         important_samples <= 1024;
}

glm::vec3 IrradianceVolume::irradiance(const glm::dvec3& point_in_world, const glm::dvec3& normal,
                                       bool unimportant_only) const {
  RELUME_REQUIRE(isFinite(normal), "non-finite normal");
  // Order-2 SH cannot follow a sharp lamp exactly: its ringing can make the irradiance slightly
  // negative for normals facing away from a bright source. Irradiance is never negative, so clamp.
  return glm::max(evaluateIrradianceSH(coefficients(point_in_world, unimportant_only), normal),
                  glm::vec3(0.0f));
}

IrradianceSH IrradianceVolume::coefficients(const glm::dvec3& point_in_world,
                                            bool unimportant_only) const {
  const std::vector<IrradianceSH>& set = unimportant_only ? unimportant : all;
  RELUME_REQUIRE(
      nx >= 1 && ny >= 1 && nz >= 1 &&
          set.size() == static_cast<size_t>(nx) * static_cast<size_t>(ny) * static_cast<size_t>(nz),
      "the volume's grid and its coefficients disagree (or it is empty)");
  RELUME_REQUIRE(isFinite(point_in_world), "non-finite point");
  // Continuous grid coordinates, clamped to the grid's box: a lookup outside reads the nearest
  // face of the box (the volume spans the room, so that is the nearest wall's inset).
  const glm::ivec3 n(nx, ny, nz);
  glm::ivec3 cell(0);
  glm::dvec3 frac(0.0);
  for (int a = 0; a < 3; ++a) {
    if (n[a] < 2) continue;  // one point on this axis: constant along it
    RELUME_REQUIRE(spacing[a] > 0.0, "grid spacing must be positive");
    const double f = std::clamp((point_in_world[a] - origin[a]) / spacing[a], 0.0,
                                static_cast<double>(n[a] - 1));
    cell[a] = std::min(static_cast<int>(std::floor(f)), n[a] - 2);
    frac[a] = f - cell[a];
  }
  // Trilinear in the coefficients (the evaluation is linear in them, so this is trilinear in the
  // irradiance too).
  IrradianceSH sh{};
  for (auto& c : sh) c = glm::vec3(0.0f);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::ivec3 offset(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
    double w = 1.0;
    glm::ivec3 q = cell;
    for (int a = 0; a < 3; ++a) {
      if (n[a] < 2) {
        if (offset[a]) w = 0.0;
        continue;
      }
      w *= offset[a] ? frac[a] : 1.0 - frac[a];
      q[a] += offset[a];
    }
    if (w == 0.0) continue;
    const IrradianceSH& c = set[static_cast<size_t>(index(q.x, q.y, q.z))];
    for (size_t k = 0; k < 9; ++k) sh[k] += static_cast<float>(w) * c[k];
  }
  return sh;
}

Expected<IrradianceVolume> computeIrradianceVolume(
    const RayScene& scene, const std::vector<glm::dvec3>& radiosity,
    const std::vector<uint8_t>& important, const glm::dvec3& bounds_min,
    const glm::dvec3& bounds_max, const IrradianceVolumeOptions& options,
    const ProgressFn& progress, const std::vector<Patch>* patches) {
  const auto start = std::chrono::steady_clock::now();
  const char* kStage = "irradiance volume";
  // 1. Check the inputs.
  if (!options.check()) {
    return Error{
        "irradiance volume: bad options (resolution " + std::to_string(options.resolution_x) + "x" +
        std::to_string(options.resolution_y) + "x" + std::to_string(options.resolution_z) +
        " must be 2.." + std::to_string(kMaxResolution) + " per axis, rays per point " +
        std::to_string(options.rays_per_point) + " must be 1.." + std::to_string(kMaxRaysPerPoint) +
        ", inset " + std::to_string(options.inset_m) + " m must be >= 0)"};
  }
  int max_id = -1;
  for (int i = 0; i < scene.triangleCount(); ++i) max_id = std::max(max_id, scene.triangleId(i));
  if (static_cast<int64_t>(radiosity.size()) < static_cast<int64_t>(max_id) + 1) {
    return Error{"irradiance volume: " + std::to_string(radiosity.size()) +
                 " radiosities for a scene whose largest patch id is " + std::to_string(max_id)};
  }
  if (!important.empty() && important.size() != radiosity.size()) {
    return Error{"irradiance volume: " + std::to_string(important.size()) +
                 " important-light flags for " + std::to_string(radiosity.size()) + " patches"};
  }
  for (size_t s = 0; s < radiosity.size(); ++s) {
    if (!isFinite(radiosity[s])) {
      return Error{"irradiance volume: patch " + std::to_string(s) + " has a non-finite radiosity"};
    }
  }
  if (!isFinite(bounds_min) || !isFinite(bounds_max)) {
    return Error{"irradiance volume: non-finite bounds " + str(bounds_min) + " .. " +
                 str(bounds_max)};
  }
  const glm::dvec3 lo = bounds_min + options.inset_m;
  const glm::dvec3 hi = bounds_max - options.inset_m;
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z)) {
    return Error{"irradiance volume: the box " + str(bounds_min) + " .. " + str(bounds_max) +
                 " is empty after the " + std::to_string(options.inset_m) + " m inset"};
  }

  // 2. The grid.
  IrradianceVolume volume;
  volume.nx = options.resolution_x;
  volume.ny = options.resolution_y;
  volume.nz = options.resolution_z;
  volume.origin = lo;
  volume.spacing = (hi - lo) / glm::dvec3(volume.nx - 1, volume.ny - 1, volume.nz - 1);
  const size_t count = static_cast<size_t>(volume.nx) * volume.ny * volume.nz;
  volume.all.resize(count);
  volume.unimportant.resize(count);
  volume.invalid.assign(count, 0);
  std::vector<int> back(count, 0), escape(count, 0);
  const int strata =
      static_cast<int>(std::ceil(std::sqrt(static_cast<double>(options.rays_per_point)) - 1e-9));
  const int rays = strata * strata;

  // The important lights by area, when their geometry is given.
  ExplicitLights lights;
  if (patches && !important.empty() && options.important_samples > 0) {
    if (patches->size() != radiosity.size()) {
      return Error{"irradiance volume: " + std::to_string(patches->size()) + " patches for " +
                   std::to_string(radiosity.size()) + " radiosities"};
    }
    for (size_t s = 0; s < important.size(); ++s) {
      if (important[s]) {
        const Patch& patch = (*patches)[s];
        double radius = 0.0;
        for (int k = 0; k < patch.corner_count; ++k) {
          radius =
              std::max(radius, glm::length(patch.corners[static_cast<size_t>(k)] - patch.centre));
        }
        lights.light_of_patch.resize(radiosity.size(), -1);
        lights.light_of_patch[s] = static_cast<int>(lights.patches.size());
        lights.patches.push_back(&patch);
        lights.ids.push_back(static_cast<int>(s));
        lights.radius.push_back(radius);
      }
    }
    // Samples per patch: the option, fewer when the lights have many patches (at least one).
    int per_axis =
        static_cast<int>(std::ceil(std::sqrt(static_cast<double>(options.important_samples))));
    while (per_axis > 1 && static_cast<double>(per_axis) * per_axis * lights.patches.size() >
                               2.0 * options.rays_per_point) {
      --per_axis;
    }
    lights.samples_per_axis = per_axis;
    lights.epsilon = rayEpsilon(static_cast<float>(glm::length(bounds_max - bounds_min)));
  }

  // 3. Gather, one z-slice at a time in parallel, reporting (and checking for cancel) between
  // slices from this thread.
  const int slice = volume.nx * volume.ny;
  for (int z = 0; z < volume.nz; ++z) {
    if (!reportProgress(progress, static_cast<double>(z) / volume.nz, kStage)) {
      return Error{kCancelledMessage};
    }
    tbb::parallel_for(tbb::blocked_range<int>(0, slice), [&](const tbb::blocked_range<int>& r) {
      for (int k = r.begin(); k < r.end(); ++k) {
        const int x = k % volume.nx, y = k / volume.nx;
        const int p = volume.index(x, y, z);
        const PointResult result = gatherPoint(scene, radiosity, important, volume.point(x, y, z),
                                               strata, pointRng(options.seed, p), lights);
        const size_t i = static_cast<size_t>(p);
        volume.all[i] = result.all;
        volume.unimportant[i] = result.unimportant;
        back[i] = result.back;
        escape[i] = result.escape;
        volume.invalid[i] = result.back + result.escape > kInvalidFraction * rays ? 1 : 0;
      }
    });
  }
  volume.rays_cast =
      static_cast<int64_t>(count) * (rays + static_cast<int64_t>(lights.patches.size()) *
                                                lights.samples_per_axis * lights.samples_per_axis);

  // 4. Points inside furniture or outside the room take their neighbours' values.
  int64_t inside = 0, outside = 0, valid_escaped_rays = 0, valid_with_escapes = 0;
  for (size_t i = 0; i < count; ++i) {
    if (volume.invalid[i]) {
      (back[i] >= escape[i] ? inside : outside) += 1;
    } else if (escape[i] > 0) {
      ++valid_with_escapes;
      valid_escaped_rays += escape[i];
    }
  }
  if (!fillInvalid(volume)) {
    return Error{"irradiance volume: none of the " + std::to_string(count) +
                 " grid points is inside the room (" + std::to_string(inside) +
                 " see mostly back faces, " + std::to_string(outside) +
                 " see mostly open space): is the box " + str(bounds_min) + " .. " +
                 str(bounds_max) + " the room's, and do its faces point inward?"};
  }
  if (inside + outside > 0) {
    volume.warnings.push_back(
        "irradiance volume: " + std::to_string(inside + outside) + " of " + std::to_string(count) +
        " grid points are invalid (" + std::to_string(inside) + " inside furniture, " +
        std::to_string(outside) + " outside the room or by a gap); filled from their neighbours");
  }
  if (valid_with_escapes > 0) {
    volume.warnings.push_back("irradiance volume: " + std::to_string(valid_escaped_rays) +
                              " rays from " + std::to_string(valid_with_escapes) +
                              " valid grid points left the room (the mesh has gaps; that light "
                              "is missing)");
  }
  if (!reportProgress(progress, 1.0, kStage)) return Error{kCancelledMessage};
  volume.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return volume;
}

}  // namespace relume
