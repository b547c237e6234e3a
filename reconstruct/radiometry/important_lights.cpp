// Important lights (important_lights.h; paper section 3.3, issue 4 "Important lights").
//
// The paper picks the N patches of highest flux phi = B A, as progressive refinement radiosity
// shoots from them. Here a light is ranked by what it delivers, sum_e A_e F(e, s) B_s over its
// patches s (by reciprocity this is the flux B_s A_s times the fraction of it that lands on the
// model, so a lamp facing a wall of the model outranks an equal one half of whose light escapes
// through an open side). The column sums sum_e A_e F(e, s) come from one scan of the CSR matrix;
// radiosity is weighed by its luminance.
//
// Clustering: candidates of one material that share a corner (positions within kCornerEps) are
// merged by union-find; corners are bucketed on a grid of cell 2 kCornerEps, so two corners
// within kCornerEps lie in the same or adjacent cells along each axis and only 27 cells are
// searched per corner.
#include "reconstruct/radiometry/important_lights.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>
#include <vector>

#include <glm/matrix.hpp>

#include "reconstruct/base/result.h"

namespace relume {
namespace {

constexpr double kCornerEps = 1e-6;  // metres

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

std::string format(const char* fmt, auto... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<size_t>(n)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};

CellKey cellOf(const glm::dvec3& p) {
  const double cell = 2.0 * kCornerEps;
  return {static_cast<int64_t>(std::llround(p.x / cell)),
          static_cast<int64_t>(std::llround(p.y / cell)),
          static_cast<int64_t>(std::llround(p.z / cell))};
}

// Merges candidates (indices into `candidates`) of one material that share a corner.
void clusterByCorners(const PatchSet& patches, const std::vector<int>& candidates, UnionFind& uf) {
  struct Corner {
    glm::dvec3 p;
    int candidate;
  };
  std::unordered_map<CellKey, std::vector<Corner>, CellHash> grid;
  for (size_t c = 0; c < candidates.size(); ++c) {
    const Patch& patch = patches.patches[static_cast<size_t>(candidates[c])];
    const int corners = std::clamp(patch.corner_count, 0, 4);
    for (int k = 0; k < corners; ++k) {
      const glm::dvec3& p = patch.corners[static_cast<size_t>(k)];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const CellKey key = cellOf(p);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find({key.x + dx, key.y + dy, key.z + dz});
            if (it == grid.end()) continue;
            for (const Corner& other : it->second) {
              const Patch& q = patches.patches[static_cast<size_t>(
                  candidates[static_cast<size_t>(other.candidate)])];
              if (q.material != patch.material) continue;
              const glm::dvec3 d = other.p - p;
              if (d.x * d.x + d.y * d.y + d.z * d.z <= kCornerEps * kCornerEps) {
                uf.unite(static_cast<int>(c), other.candidate);
              }
            }
          }
        }
      }
      grid[key].push_back({p, static_cast<int>(c)});
    }
  }
}

}  // namespace

bool LightOptions::check() const {
  return count >= 0 && std::isfinite(flux_fraction) && flux_fraction > 0.0 &&
         flux_fraction <= 1.0 && max_count >= 1;
}

ImportantLights findImportantLights(const PatchSet& patches, const ReflectanceResult& reflectance,
                                    const FormFactors& form_factors, const LightOptions& options) {
  RELUME_REQUIRE(options.check(), "LightOptions out of range");
  const int n = patches.size();
  RELUME_REQUIRE(static_cast<int>(reflectance.patches.size()) == n,
                 "the reflectance result has " + std::to_string(reflectance.patches.size()) +
                     " patches, the patch set " + std::to_string(n));
  const SparseRows& f = form_factors.matrix;
  RELUME_REQUIRE(f.rows == n && f.columns == n, "the form factors are " + std::to_string(f.rows) +
                                                    " x " + std::to_string(f.columns) +
                                                    ", the patch set has " + std::to_string(n) +
                                                    " patches");

  ImportantLights result;
  result.patch_is_important.assign(static_cast<size_t>(n), 0);

  // Candidates: the emitters, else every patch with some radiosity.
  std::vector<int> candidates;
  bool from_emitters = false;
  for (int e : reflectance.emitters) {
    RELUME_REQUIRE(e >= 0 && e < n, "emitter index " + std::to_string(e) + " out of range");
    if (luminance(reflectance.patches[static_cast<size_t>(e)].radiosity) > 0.0) {
      candidates.push_back(e);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  from_emitters = !candidates.empty();
  if (!from_emitters) {
    for (int i = 0; i < n; ++i) {
      if (luminance(reflectance.patches[static_cast<size_t>(i)].radiosity) > 0.0) {
        candidates.push_back(i);
      }
    }
    result.notes.push_back(
        candidates.empty() ? std::string("no patch has any radiosity: there is no light to choose")
                           : std::string("no emitter was found: lights are the brightest patches"));
  }
  if (candidates.empty()) return result;

  // Column sums of the area-weighted form factors: sum_e A_e F(e, s), one CSR scan.
  std::vector<double> delivered(static_cast<size_t>(n), 0.0);
  for (int e = 0; e < n; ++e) {
    const double area = patches.patches[static_cast<size_t>(e)].area_m2;
    for (int64_t k = f.row_start[static_cast<size_t>(e)];
         k < f.row_start[static_cast<size_t>(e) + 1]; ++k) {
      delivered[static_cast<size_t>(f.column[static_cast<size_t>(k)])] +=
          area * static_cast<double>(f.value[static_cast<size_t>(k)]);
    }
  }
  std::vector<double> power(candidates.size(), 0.0);
  double total = 0.0;
  for (size_t c = 0; c < candidates.size(); ++c) {
    const size_t s = static_cast<size_t>(candidates[c]);
    power[c] = luminance(reflectance.patches[s].radiosity) * std::max(0.0, delivered[s]);
    total += power[c];
  }
  if (!(total > 0.0)) {
    // No candidate reaches any patch (empty form factors): rank by flux phi = B A (paper 3.3).
    total = 0.0;
    for (size_t c = 0; c < candidates.size(); ++c) {
      const size_t s = static_cast<size_t>(candidates[c]);
      power[c] = luminance(reflectance.patches[s].radiosity) * patches.patches[s].area_m2;
      total += power[c];
    }
    result.notes.push_back(
        "no candidate's light reaches a patch through the form factors: lights are ranked by "
        "flux B A");
  }

  UnionFind uf(static_cast<int>(candidates.size()));
  if (options.cluster) clusterByCorners(patches, candidates, uf);

  std::vector<ImportantLight> clusters;
  std::vector<int> cluster_of(candidates.size(), -1);
  std::vector<double> cluster_power;
  for (size_t c = 0; c < candidates.size(); ++c) {
    const size_t root = static_cast<size_t>(uf.find(static_cast<int>(c)));
    if (cluster_of[root] < 0) {
      cluster_of[root] = static_cast<int>(clusters.size());
      clusters.emplace_back();
      cluster_power.push_back(0.0);
    }
    const size_t k = static_cast<size_t>(cluster_of[root]);
    ImportantLight& light = clusters[k];
    const size_t s = static_cast<size_t>(candidates[c]);
    const Patch& patch = patches.patches[s];
    light.patches.push_back(candidates[c]);
    light.flux += reflectance.patches[s].radiosity * patch.area_m2;
    light.centroid += patch.centre * patch.area_m2;
    light.normal = light.patches.size() == 1 ? patch.normal * patch.area_m2
                                             : light.normal + patch.normal * patch.area_m2;
    light.area_m2 += patch.area_m2;
    light.material = patch.material;
    light.emitter = from_emitters;
    cluster_power[k] += power[c];
  }
  for (size_t k = 0; k < clusters.size(); ++k) {
    ImportantLight& light = clusters[k];
    const Patch& first = patches.patches[static_cast<size_t>(light.patches.front())];
    light.centroid = light.area_m2 > 0.0 ? light.centroid / light.area_m2 : first.centre;
    const double length = std::sqrt(glm::dot(light.normal, light.normal));
    light.normal = length > 1e-12 ? light.normal / length : first.normal;
    light.share = total > 0.0 ? cluster_power[k] / total : 0.0;
  }
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const ImportantLight& a, const ImportantLight& b) { return a.share > b.share; });
  result.candidates = static_cast<int>(clusters.size());

  // Choose N.
  const int available = static_cast<int>(clusters.size());
  int chosen = 0;
  if (options.count > 0) {
    chosen = std::min({options.count, available, options.max_count});
    if (options.count > options.max_count && available > options.max_count) {
      result.notes.push_back(format("%d lights were asked for; at most %d are used", options.count,
                                    options.max_count));
    }
  } else {
    double cumulative = 0.0;
    // A relative slack so that rounding in the shares does not add a light.
    const double target = options.flux_fraction * (1.0 - 1e-12);
    while (chosen < available && cumulative < target) {
      cumulative += clusters[static_cast<size_t>(chosen)].share;
      ++chosen;
    }
    if (chosen > options.max_count) {
      const int needed = chosen;
      chosen = options.max_count;
      double carried = 0.0;
      for (int k = 0; k < chosen; ++k) carried += clusters[static_cast<size_t>(k)].share;
      result.notes.push_back(
          format("%d lights would carry %.0f%% of the direct irradiance; the cap of %d carries "
                 "%.1f%%",
                 needed, 100.0 * options.flux_fraction, options.max_count, 100.0 * carried));
    }
  }
  clusters.resize(static_cast<size_t>(chosen));
  double cumulative = 0.0;
  for (ImportantLight& light : clusters) {
    cumulative += light.share;
    light.cumulative_share = std::min(1.0, cumulative);
    for (int p : light.patches) result.patch_is_important[static_cast<size_t>(p)] = 1;
  }
  result.carried_share = clusters.empty() ? 0.0 : clusters.back().cumulative_share;
  result.lights = std::move(clusters);
  return result;
}

std::string lightPlace(const ImportantLight& light, const ProbePose& pose) {
  const char* surface = light.normal.z < -0.7 ? "ceiling" : light.normal.z > 0.7 ? "floor" : "wall";
  const glm::dvec3 offset = light.centroid - pose.centre_in_world;
  // The direction in the probe's frame (+Y ahead, +X right), levelled.
  const glm::dvec3 in_probe = glm::transpose(pose.world_from_probe) * offset;
  const double horizontal = std::hypot(offset.x, offset.y);
  char text[160];
  if (horizontal < 0.1) {
    std::snprintf(text, sizeof text, "%s, straight %s, %.1f m", surface,
                  offset.z >= 0.0 ? "above" : "below", std::abs(offset.z));
    return text;
  }
  static const char* const kSectors[] = {"ahead",  "ahead right", "right", "behind right",
                                         "behind", "behind left", "left",  "ahead left"};
  // Clockwise from ahead: atan2(x, y) is 0 ahead, 90 degrees right.
  const double degrees = std::atan2(in_probe.x, in_probe.y) * 180.0 / 3.14159265358979323846;
  const int sector =
      static_cast<int>(std::lround((degrees < 0.0 ? degrees + 360.0 : degrees) / 45.0)) % 8;
  std::snprintf(text, sizeof text, "%s, %s, %.1f m away, %.1f m %s the probe", surface,
                kSectors[sector], horizontal, std::abs(offset.z),
                offset.z >= 0.0 ? "above" : "below");
  return text;
}

}  // namespace relume
