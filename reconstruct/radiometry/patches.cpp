#include "reconstruct/radiometry/patches.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "reconstruct/probe/latlong.h"

namespace relume {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr const char* kObserveStage = "observing patches";

std::string fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

std::string pointString(const glm::dvec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", p.x, p.y, p.z);
  return buf;
}

glm::dvec3 toGlm(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }

// Area, area centroid of a planar convex polygon (a fan from corner 0), given its unit normal.
void finishPatch(Patch* patch) {
  const auto& c = patch->corners;
  double area = 0.0;
  glm::dvec3 weighted(0.0);
  for (int i = 1; i + 1 < patch->corner_count; ++i) {
    const double a = 0.5 * glm::dot(glm::cross(c[i] - c[0], c[i + 1] - c[0]), patch->normal);
    area += a;
    weighted += a * (c[0] + c[i] + c[i + 1]) / 3.0;
  }
  patch->area_m2 = std::max(area, 0.0);
  if (area > 0.0) {
    patch->centre = weighted / area;
  } else {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < patch->corner_count; ++i) sum += c[i];
    patch->centre = sum / static_cast<double>(patch->corner_count);
  }
}

Patch makePatch(const Patch& like, std::initializer_list<glm::dvec3> corners) {
  Patch out = like;
  out.corner_count = static_cast<int>(corners.size());
  out.corners = {};
  int i = 0;
  for (const glm::dvec3& p : corners) out.corners[i++] = p;
  finishPatch(&out);
  return out;
}

// How many times a triangle of this area must be split 4 to 1 to get under max_area.
int triangleLevels(double area, double max_area) {
  int levels = 0;
  while (area > max_area && levels < 30) {
    area *= 0.25;
    ++levels;
  }
  return levels;
}

void splitTriangleRecursive(const Patch& tri, int levels, std::vector<Patch>* out) {
  if (levels == 0) {
    out->push_back(tri);
    return;
  }
  for (const Patch& child : splitPatch(tri)) {
    Patch c = child;
    c.level = tri.level;  // subdivision, not refinement
    splitTriangleRecursive(c, levels - 1, out);
  }
}

std::string faceName(int face, int primitive) {
  std::string s = "face " + std::to_string(face);
  s += primitive >= 0 ? " (primitive " + std::to_string(primitive) + ")" : " (imported mesh)";
  return s;
}

}  // namespace

bool PatchOptions::check() const {
  return std::isfinite(max_area_m2) && max_area_m2 > 0.0 && std::isfinite(min_area_m2) &&
         min_area_m2 > 0.0 && min_area_m2 <= max_area_m2 && std::isfinite(refine_contrast) &&
         refine_contrast >= 0.0 && refine_min_pixels >= 2 && max_refine_levels >= 0 &&
         max_refine_levels <= 16 && max_patches > 0;
}

bool ObserveOptions::check() const {
  return visibility_samples >= 1 && visibility_samples <= 4096 && std::isfinite(min_confidence) &&
         pixel_supersampling >= 1 && pixel_supersampling <= 16;
}

Expected<PatchSet> subdivideFaces(const RoomMesh& mesh, const PatchOptions& options) {
  RELUME_REQUIRE(options.check(), "invalid PatchOptions");
  const RoomPolyMesh& m = mesh.mesh;
  PatchSet out;
  const auto tooMany = [&](int64_t count) {
    return Error{"patches: " + std::to_string(count) +
                 " patches would exceed max_patches = " + std::to_string(options.max_patches) +
                 " (max_area_m2 = " + fmt("%g", options.max_area_m2) +
                 " is too small for this room)"};
  };
  for (auto fh : m.faces()) {
    if (m.status(fh).deleted()) continue;
    const int face = fh.idx();
    const int material = m.property(mesh.material, fh);
    const int primitive = m.property(mesh.primitive, fh);
    std::vector<glm::dvec3> poly;
    for (auto vh : m.fv_range(fh)) poly.push_back(toGlm(m.point(vh)));
    if (poly.size() < 3) {
      return Error{"patches: " + faceName(face, primitive) + " has fewer than 3 corners"};
    }
    // Newell's normal: robust for any planar polygon; its orientation is OpenMesh's vertex order.
    glm::dvec3 newell(0.0);
    double diameter = 0.0;
    for (size_t i = 0; i < poly.size(); ++i) {
      const glm::dvec3& a = poly[i];
      const glm::dvec3& b = poly[(i + 1) % poly.size()];
      newell += glm::cross(a, b);
      for (const glm::dvec3& q : poly) diameter = std::max(diameter, glm::length(q - a));
    }
    const double twice_area = glm::length(newell);
    if (!(twice_area > 1e-12 * std::max(1.0, diameter * diameter))) {
      out.warnings.push_back("patches: " + faceName(face, primitive) +
                             " has no area and was left out");
      continue;
    }
    const glm::dvec3 normal = newell / twice_area;
    const double tol = 1e-6 + 1e-5 * diameter;
    // Planarity.
    double planarity = 0.0;
    for (const glm::dvec3& q : poly) {
      planarity = std::max(planarity, std::abs(glm::dot(q - poly[0], normal)));
    }
    if (planarity > tol) {
      return Error{"patches: " + faceName(face, primitive) + " is not planar (a corner lies " +
                   fmt("%.3g", planarity) + " m off its plane)"};
    }
    // Convexity; drop collinear corners (a neighbour's vertex on an edge) for the shape test.
    std::vector<glm::dvec3> corners;
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3& prev = poly[(i + n - 1) % n];
      const glm::dvec3& cur = poly[i];
      const glm::dvec3& next = poly[(i + 1) % n];
      const glm::dvec3 e0 = cur - prev, e1 = next - cur;
      const double turn = glm::dot(glm::cross(e0, e1), normal);
      const double scale = glm::length(e0) * glm::length(e1);
      if (turn < -1e-9 * scale - 1e-12) {
        return Error{"patches: " + faceName(face, primitive) + " is not convex (at corner " +
                     std::to_string(i) + ", " + pointString(cur) + ")"};
      }
      if (turn > 1e-9 * scale) corners.push_back(cur);
    }
    if (corners.size() < 3) {
      out.warnings.push_back("patches: " + faceName(face, primitive) +
                             " is degenerate and was left out");
      continue;
    }
    const double area = 0.5 * twice_area;
    out.total_area_m2 += area;
    Patch base;
    base.normal = normal;
    base.face = face;
    base.material = material;
    base.primitive = primitive;
    base.level = 0;

    const bool parallelogram = corners.size() == 4 && glm::length((corners[0] + corners[2]) -
                                                                  (corners[1] + corners[3])) <= tol;
    if (parallelogram) {
      // (1) A grid of near-square cells: side c with c^2 (la lb / A) = max area.
      const glm::dvec3 a = corners[1] - corners[0], b = corners[3] - corners[0];
      const double la = glm::length(a), lb = glm::length(b);
      const double c = std::sqrt(options.max_area_m2 * la * lb / area);
      int64_t na = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(la / c - 1e-9)));
      int64_t nb = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(lb / c - 1e-9)));
      if (na > options.max_patches || nb > options.max_patches) return tooMany(na * nb);
      while (area / static_cast<double>(na * nb) > options.max_area_m2) {
        if (la / na >= lb / nb) {
          ++na;
        } else {
          ++nb;
        }
      }
      const int64_t count = static_cast<int64_t>(out.patches.size()) + na * nb;
      if (count > options.max_patches) return tooMany(count);
      // Each grid vertex once, bilinear in the corners so the face's corners come out exact.
      std::vector<glm::dvec3> grid(static_cast<size_t>((na + 1) * (nb + 1)));
      for (int64_t j = 0; j <= nb; ++j) {
        const double t = static_cast<double>(j) / static_cast<double>(nb);
        for (int64_t i = 0; i <= na; ++i) {
          const double s = static_cast<double>(i) / static_cast<double>(na);
          glm::dvec3 p = (1.0 - s) * (1.0 - t) * corners[0] + s * (1.0 - t) * corners[1] +
                         s * t * corners[2] + (1.0 - s) * t * corners[3];
          if (i == 0 && j == 0) p = corners[0];
          if (i == na && j == 0) p = corners[1];
          if (i == na && j == nb) p = corners[2];
          if (i == 0 && j == nb) p = corners[3];
          grid[static_cast<size_t>(j * (na + 1) + i)] = p;
        }
      }
      const auto at = [&](int64_t i, int64_t j) {
        return grid[static_cast<size_t>(j * (na + 1) + i)];
      };
      for (int64_t j = 0; j < nb; ++j) {
        for (int64_t i = 0; i < na; ++i) {
          out.patches.push_back(
              makePatch(base, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}));
        }
      }
    } else {
      // (2) Fan triangles, each split 4 to 1 until under the threshold.
      int64_t count = static_cast<int64_t>(out.patches.size());
      std::vector<Patch> fan;
      for (size_t i = 1; i + 1 < corners.size(); ++i) {
        Patch tri = makePatch(base, {corners[0], corners[i], corners[i + 1]});
        const int levels = triangleLevels(tri.area_m2, options.max_area_m2);
        count += int64_t{1} << (2 * levels);
        if (count > options.max_patches) return tooMany(count);
        splitTriangleRecursive(tri, levels, &out.patches);
      }
    }
  }
  return out;
}

std::array<Patch, 4> splitPatch(const Patch& patch) {
  RELUME_REQUIRE(patch.corner_count == 3 || patch.corner_count == 4, "a patch has 3 or 4 corners");
  Patch like = patch;
  like.level = patch.level + 1;
  const auto& c = patch.corners;
  const auto mid = [](const glm::dvec3& a, const glm::dvec3& b) { return (a + b) * 0.5; };
  if (patch.corner_count == 3) {
    const glm::dvec3 m01 = mid(c[0], c[1]), m12 = mid(c[1], c[2]), m20 = mid(c[2], c[0]);
    return {makePatch(like, {c[0], m01, m20}), makePatch(like, {m01, c[1], m12}),
            makePatch(like, {m20, m12, c[2]}), makePatch(like, {m01, m12, m20})};
  }
  const glm::dvec3 m01 = mid(c[0], c[1]), m12 = mid(c[1], c[2]), m23 = mid(c[2], c[3]),
                   m30 = mid(c[3], c[0]);
  const glm::dvec3 centre = mid(m01, m23);  // the bilinear centre
  return {makePatch(like, {c[0], m01, centre, m30}), makePatch(like, {m01, c[1], m12, centre}),
          makePatch(like, {centre, m12, c[2], m23}), makePatch(like, {m30, centre, m23, c[3]})};
}

Expected<RayScene> buildPatchScene(const PatchSet& patches) {
  std::vector<glm::vec3> vertices;
  std::vector<int> ids;
  vertices.reserve(patches.patches.size() * 6);
  ids.reserve(patches.patches.size() * 2);
  for (int i = 0; i < patches.size(); ++i) {
    const Patch& p = patches.patches[static_cast<size_t>(i)];
    const auto& c = p.corners;
    // A quad splits along its 0-2 diagonal; both halves keep the counter-clockwise order.
    for (int k = 1; k + 1 < p.corner_count; ++k) {
      vertices.emplace_back(c[0]);
      vertices.emplace_back(c[k]);
      vertices.emplace_back(c[k + 1]);
      ids.push_back(i);
    }
  }
  return RayScene::build(vertices, ids);
}

namespace {

// Sums of one patch's pixels: solid angle, solid-angle weighted radiance and luminance moments.
struct PixelSums {
  double solid_angle = 0.0;
  glm::dvec3 radiance{0.0};
  double luminance = 0.0, luminance2 = 0.0;
  int pixels = 0;
};

struct RowEntry {
  int patch = -1;
  PixelSums sums;
};

struct RowResult {
  std::vector<RowEntry> entries;
  double missed = 0.0, back = 0.0, unused = 0.0;
};

double sceneExtent(const PatchSet& patches) {
  if (patches.patches.empty()) return 1.0;
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (const Patch& p : patches.patches) {
    for (int k = 0; k < p.corner_count; ++k) {
      lo = glm::min(lo, p.corners[k]);
      hi = glm::max(hi, p.corners[k]);
    }
  }
  return glm::length(hi - lo);
}

// Stratified point (s, t) in [0,1)^2 on a patch: a quad's bilinear grid, a triangle's warped
// square (area-uniform).
glm::dvec3 patchPoint(const Patch& p, double s, double t) {
  const auto& c = p.corners;
  if (p.corner_count == 3) {
    const double r = std::sqrt(s);
    return (1.0 - r) * c[0] + r * (1.0 - t) * c[1] + r * t * c[2];
  }
  return (1.0 - s) * (1.0 - t) * c[0] + s * (1.0 - t) * c[1] + s * t * c[2] + (1.0 - s) * t * c[3];
}

}  // namespace

Expected<Observation> observePatches(const PatchSet& patches, const RayScene& scene,
                                     const EnvironmentMap& map, const ProbePose& pose,
                                     const ObserveOptions& options, const ProgressFn& progress) {
  RELUME_REQUIRE(options.check(), "invalid ObserveOptions");
  const Image& radiance = map.radiance;
  if (radiance.empty() || radiance.pixels.size() != static_cast<size_t>(radiance.width) *
                                                        static_cast<size_t>(radiance.height)) {
    return Error{"observing patches: the environment map is empty"};
  }
  const int width = radiance.width, height = radiance.height;
  const bool has_confidence = !map.confidence.empty();
  if (has_confidence && (map.confidence.width != width || map.confidence.height != height ||
                         map.confidence.values.size() != static_cast<size_t>(width) * height)) {
    return Error{"observing patches: the confidence map is " +
                 std::to_string(map.confidence.width) + " x " +
                 std::to_string(map.confidence.height) + ", the radiance " + std::to_string(width) +
                 " x " + std::to_string(height)};
  }
  const int patch_count = patches.size();
  const glm::dvec3 probe = pose.centre_in_world;
  const glm::vec3 origin(probe);
  const glm::mat3 world_from_probe(pose.world_from_probe);
  const int n = options.pixel_supersampling;
  const double eps = rayEpsilon(static_cast<float>(sceneExtent(patches)));

  Observation out;
  out.patches.assign(static_cast<size_t>(patch_count), PatchObservation{});

  // (1) Pixels: one ray per (sub-)pixel from the probe centre; per-row sums, reduced in row
  // order afterwards, so the result does not depend on the threads' schedule.
  std::vector<RowResult> rows(static_cast<size_t>(height));
  tbb::enumerable_thread_specific<std::vector<int>> slots_tls(
      [&] { return std::vector<int>(static_cast<size_t>(patch_count), -1); });
  const auto processRow = [&](int y) {
    std::vector<int>& slot = slots_tls.local();
    RowResult& row = rows[static_cast<size_t>(y)];
    std::vector<int> pixel_ids;
    // The exact solid angle of each sub-row: the longitude width times the latitude band's
    // integral of cos(theta); the sub-rays of a pixel sum to latlong::pixelSolidAngle.
    std::vector<double> sub_solid(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      const double v0 = (y + static_cast<double>(j) / n) / height;
      const double v1 = (y + static_cast<double>(j + 1) / n) / height;
      sub_solid[static_cast<size_t>(j)] = (2.0 * kPi / (static_cast<double>(width) * n)) *
                                          (std::sin(kPi * (0.5 - v0)) - std::sin(kPi * (0.5 - v1)));
    }
    const double pixel_solid = latlong::pixelSolidAngle(y, width, height);
    for (int x = 0; x < width; ++x) {
      if (has_confidence && !(map.confidence.at(x, y) >= options.min_confidence)) {
        row.unused += pixel_solid;
        continue;
      }
      // Lossy EXR can leave small negative values: radiance is clamped at 0 before use.
      const glm::dvec3 rgb = glm::max(glm::dvec3(radiance.at(x, y)), glm::dvec3(0.0));
      const double lum = std::isfinite(rgb.x + rgb.y + rgb.z)
                             ? 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b
                             : 0.0;
      const glm::dvec3 rgb_ok = std::isfinite(rgb.x + rgb.y + rgb.z) ? rgb : glm::dvec3(0.0);
      pixel_ids.clear();
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const glm::vec2 uv(static_cast<float>((x + (i + 0.5) / n) / width),
                             static_cast<float>((y + (j + 0.5) / n) / height));
          const glm::vec3 dir = world_from_probe * latlong::directionFromUv(uv);
          const double sa = sub_solid[static_cast<size_t>(j)];
          const RayHit hit = scene.intersect(origin, dir, 0.0f);
          if (!hit.hit()) {
            row.missed += sa;
            continue;
          }
          if (!hit.front) {
            row.back += sa;
            continue;
          }
          const int id = hit.id;
          if (id < 0 || id >= patch_count) continue;  // a scene of other ids: not ours
          int& s = slot[static_cast<size_t>(id)];
          if (s < 0) {
            s = static_cast<int>(row.entries.size());
            row.entries.push_back(RowEntry{id, {}});
          }
          PixelSums& sums = row.entries[static_cast<size_t>(s)].sums;
          sums.solid_angle += sa;
          sums.radiance += sa * rgb_ok;
          sums.luminance += sa * lum;
          sums.luminance2 += sa * lum * lum;
          if (std::find(pixel_ids.begin(), pixel_ids.end(), id) == pixel_ids.end()) {
            pixel_ids.push_back(id);
            ++sums.pixels;
          }
        }
      }
    }
    for (const RowEntry& e : row.entries) slot[static_cast<size_t>(e.patch)] = -1;
  };

  // Rows in blocks, so progress and cancel are checked from this thread between blocks.
  constexpr double kPixelShare = 0.8;
  const int block = std::max(8, height / 32);
  for (int y0 = 0; y0 < height; y0 += block) {
    if (!reportProgress(progress, kPixelShare * y0 / height, kObserveStage)) {
      return Error{kCancelledMessage};
    }
    const int y1 = std::min(height, y0 + block);
    tbb::parallel_for(tbb::blocked_range<int>(y0, y1), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y < r.end(); ++y) processRow(y);
    });
  }
  std::vector<PixelSums> sums(static_cast<size_t>(patch_count));
  double missed = 0.0, back = 0.0, unused = 0.0;
  for (const RowResult& row : rows) {
    missed += row.missed;
    back += row.back;
    unused += row.unused;
    for (const RowEntry& e : row.entries) {
      PixelSums& s = sums[static_cast<size_t>(e.patch)];
      s.solid_angle += e.sums.solid_angle;
      s.radiance += e.sums.radiance;
      s.luminance += e.sums.luminance;
      s.luminance2 += e.sums.luminance2;
      s.pixels += e.sums.pixels;
    }
  }
  rows.clear();
  rows.shrink_to_fit();
  out.missed_solid_angle_sr = missed + back;
  out.unused_solid_angle_sr = unused;

  const double used = 4.0 * kPi - unused;
  if (used > 1e-9 && out.missed_solid_angle_sr > 0.5 * used) {
    return Error{
        "observing patches: the probe centre " + pointString(probe) +
        " is not inside the room: " + fmt("%.0f", 100.0 * out.missed_solid_angle_sr / used) +
        "% of its view hits no face or hits faces from behind (is it behind a wall or "
        "inside a box?)"};
  }

  for (int i = 0; i < patch_count; ++i) {
    const PixelSums& s = sums[static_cast<size_t>(i)];
    PatchObservation& o = out.patches[static_cast<size_t>(i)];
    o.solid_angle_sr = s.solid_angle;
    o.pixels = s.pixels;
    if (s.solid_angle > 0.0) {
      o.radiance = s.radiance / s.solid_angle;
      const double mean = s.luminance / s.solid_angle;
      const double var = std::max(0.0, s.luminance2 / s.solid_angle - mean * mean);
      o.luminance_cv = (s.pixels >= 2 && mean > 1e-12) ? std::sqrt(var) / mean : 0.0;
    }
  }

  // (2) Visibility: stratified points on each patch with a shadow ray to the probe centre.
  const int k = static_cast<int>(
      std::ceil(std::sqrt(static_cast<double>(options.visibility_samples)) - 1e-9));
  const int vis_block = std::max(256, patch_count / 16);
  for (int p0 = 0; p0 < patch_count; p0 += vis_block) {
    if (!reportProgress(progress, kPixelShare + (1.0 - kPixelShare) * p0 / patch_count,
                        kObserveStage)) {
      return Error{kCancelledMessage};
    }
    const int p1 = std::min(patch_count, p0 + vis_block);
    tbb::parallel_for(tbb::blocked_range<int>(p0, p1), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i < r.end(); ++i) {
        const Patch& p = patches.patches[static_cast<size_t>(i)];
        PatchObservation& o = out.patches[static_cast<size_t>(i)];
        const glm::dvec3 to_probe = probe - p.centre;
        const double dist = glm::length(to_probe);
        o.view_cos = dist > 0.0 ? glm::dot(p.normal, to_probe) / dist : 0.0;
        int visible = 0;
        for (int b = 0; b < k; ++b) {
          for (int a = 0; a < k; ++a) {
            const glm::dvec3 q = patchPoint(p, (a + 0.5) / k, (b + 0.5) / k);
            if (!(glm::dot(p.normal, probe - q) > 0.0)) continue;  // the probe is behind it
            // Start a little off the surface along the normal as well as along the ray, so a
            // grazing ray does not strike its own patch through float rounding.
            const glm::dvec3 start = q + eps * p.normal;
            const glm::dvec3 d = probe - start;
            const double len = glm::length(d);
            if (len <= 2.0 * eps) {
              ++visible;
              continue;
            }
            const float tfar = static_cast<float>(1.0 - eps / len);
            if (!scene.occluded(glm::vec3(start), glm::vec3(d), 0.0f, tfar)) ++visible;
          }
        }
        o.visible_fraction = static_cast<double>(visible) / (k * k);
      }
    });
  }
  if (!reportProgress(progress, 1.0, kObserveStage)) return Error{kCancelledMessage};

  if (used > 1e-9) {
    const double miss_fraction = missed / used, back_fraction = back / used;
    if (miss_fraction > 0.005) {
      out.warnings.push_back(fmt("%.1f", 100.0 * miss_fraction) +
                             "% of the probe's view hits no face: the mesh is open there (a "
                             "missing wall or ceiling?)");
    }
    if (back_fraction > 0.005) {
      out.warnings.push_back(fmt("%.1f", 100.0 * back_fraction) +
                             "% of the probe's view hits faces from behind: some faces are "
                             "oriented the wrong way");
    }
  }
  return out;
}

Expected<ObservedPatches> subdivideAndObserve(const RoomMesh& mesh, const EnvironmentMap& map,
                                              const ProbePose& pose,
                                              const PatchOptions& patch_options,
                                              const ObserveOptions& observe_options,
                                              const ProgressFn& progress) {
  RELUME_REQUIRE(patch_options.check(), "invalid PatchOptions");
  RELUME_REQUIRE(observe_options.check(), "invalid ObserveOptions");
  Expected<PatchSet> subdivided = subdivideFaces(mesh, patch_options);
  if (!subdivided) return subdivided.error();
  ObservedPatches out;
  out.patches = std::move(subdivided).value();

  // Progress over the whole thing: round r of at most R + 1 takes [r, r + 1] / (R + 1).
  const int rounds = patch_options.max_refine_levels + 1;
  for (int round = 0; round < rounds; ++round) {
    Expected<RayScene> scene = buildPatchScene(out.patches);
    if (!scene) return scene.error();
    out.scene = std::move(scene).value();
    ProgressFn scaled;
    if (progress) {
      scaled = [&, round](double f, std::string_view stage) {
        return progress((round + f) / rounds, stage);
      };
    }
    Expected<Observation> observed =
        observePatches(out.patches, out.scene, map, pose, observe_options, scaled);
    if (!observed) return observed.error();
    out.observation = std::move(observed).value();
    if (round + 1 == rounds) break;

    // Refinement (paper 3.3, issue 4): split the seen patches whose pixels vary.
    std::vector<Patch> next;
    next.reserve(out.patches.patches.size());
    int split = 0;
    for (int i = 0; i < out.patches.size(); ++i) {
      const Patch& p = out.patches.patches[static_cast<size_t>(i)];
      const PatchObservation& o = out.observation.patches[static_cast<size_t>(i)];
      const bool refine = o.seen() && o.pixels >= patch_options.refine_min_pixels &&
                          o.luminance_cv > patch_options.refine_contrast &&
                          p.area_m2 / 4.0 >= patch_options.min_area_m2;
      if (refine) {
        for (const Patch& c : splitPatch(p)) next.push_back(c);
        ++split;
      } else {
        next.push_back(p);
      }
    }
    if (split == 0) break;
    if (static_cast<int64_t>(next.size()) > patch_options.max_patches) {
      out.patches.warnings.push_back("patches: refinement stopped at " +
                                     std::to_string(out.patches.size()) +
                                     " patches (another round would exceed max_patches = " +
                                     std::to_string(patch_options.max_patches) + ")");
      break;
    }
    out.patches.patches = std::move(next);
    out.patches.refined += split;
  }
  if (!reportProgress(progress, 1.0, kObserveStage)) return Error{kCancelledMessage};
  return out;
}

}  // namespace relume
