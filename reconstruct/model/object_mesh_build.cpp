// An object file as read (object_mesh_internal.h, RawObject) to the ObjectMesh the renderer
// draws, in steps:
//   1. units and up axis: point_in_object = objectFromFile(metres_per_unit * point_in_file);
//      every point a face uses finite, the whole object at most 100 m across, and moved near the
//      origin before anything is computed from it (a chair 1 km from its file's origin keeps its
//      millimetres);
//   2. polygons to triangles (repeated corners dropped, zero-area polygons skipped and counted),
//      their corners welded by position (exact equality after step 1), so faces that meet share
//      edges; open and non-manifold edges are counted and warned about;
//   3. normals: the file's where a corner has one, else area-weighted smooth normals over the
//      faces around a vertex that meet across smooth edges (normals at most 60 degrees apart),
//      so a box keeps flat faces and a sphere is smooth; one output vertex per distinct
//      (position, uv, normal);
//   4. the origin at the centre of the bottom face of the bounding box.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "reconstruct/base/finite.h"
#include "reconstruct/model/mesh_file_internal.h"
#include "reconstruct/model/object_mesh_internal.h"

namespace relume::object_import {
namespace {

using mesh_file::formatNumber;

// The largest object, metres along any axis (a larger one is in the wrong units).
constexpr double kMaxObjectMetres = 100.0;
// Two faces meet across a smooth edge when their normals differ by at most 60 degrees.
constexpr double kSmoothCosine = 0.5;
// Texture coordinates beyond this are clamped (a float keeps no fraction of them anyway).
constexpr double kMaxUv = 1e6;

// Y up: file (x, y, z) -> (x, -z, y), a rotation by +90 degrees about X (determinant +1, so
// counter-clockwise faces stay counter-clockwise). Written out rather than as a matrix, so that
// an infinite coordinate stays in its own component (inf * 0 would make the others NaN).
glm::dvec3 objectFromFile(const glm::dvec3& v, UpAxis up) {
  return up == UpAxis::kY ? glm::dvec3(v.x, -v.z, v.y) : v;
}

// The centre of the bottom face of a box.
glm::dvec3 bottomCentre(const glm::dvec3& lo, const glm::dvec3& hi) {
  return {0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z};
}

std::string formatPoint(const glm::dvec3& p) {
  return "(" + formatNumber(p.x) + ", " + formatNumber(p.y) + ", " + formatNumber(p.z) + ")";
}

// The first place something was found, and how often.
struct Tally {
  int count = 0;
  std::string first;
  void add(const std::string& where) {
    if (count++ == 0) first = where;
  }
};

// 1. The points in the object frame, near its origin. Errors: a point a face uses that is not
// finite after scaling, an object larger than kMaxObjectMetres.
Expected<std::vector<glm::dvec3>> objectPoints(const std::string& file, const RawObject& raw,
                                               const ObjectImportOptions& options) {
  std::vector<glm::dvec3> points(raw.points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    points[i] = objectFromFile(options.metres_per_unit * raw.points[i], options.up);
  }
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (const RawPolygon& polygon : raw.polygons) {
    for (const RawCorner& c : polygon.corners) {
      const glm::dvec3& p = points[c.point];
      if (!isFinite(p)) {
        return Error{file + ": " + polygon.where + ": a vertex at " + formatPoint(p) +
                     " m is not finite (after scaling by " + formatNumber(options.metres_per_unit) +
                     ")"};
      }
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  const glm::dvec3 size = hi - lo;
  if (!(std::max({size.x, size.y, size.z}) <= kMaxObjectMetres)) {
    return Error{file + ": the object measures " + formatNumber(size.x) + " x " +
                 formatNumber(size.y) + " x " + formatNumber(size.z) + " m (at " +
                 formatNumber(options.metres_per_unit) +
                 " m per file unit), more than 100 m: check the units"};
  }
  const glm::dvec3 origin = bottomCentre(lo, hi);
  for (glm::dvec3& p : points) p -= origin;
  return points;
}

struct Triangle {
  std::array<RawCorner, 3> corners;
  std::array<int, 3> welded;  // vertex ids after welding by position
  glm::dvec3 normal;          // the cross product: twice the area along the normal
  glm::dvec3 unit;
  int material = 0;
  int polygon = 0;  // into RawObject::polygons, for messages
};

struct Triangulation {
  std::vector<Triangle> triangles;
  std::vector<glm::dvec3> welded_points;
  Tally degenerate, fell_back;
};

// 2. The triangles of every polygon with an area, their corners welded by position. Faces
// without a material get a default one, added to `materials`.
Triangulation triangulate(const RawObject& raw, const std::vector<glm::dvec3>& points,
                          std::vector<ObjectMaterial>* materials) {
  Triangulation out;
  std::map<std::array<double, 3>, int> welded_at;
  const auto weld = [&](const glm::dvec3& p) {
    const auto [it, added] = welded_at.emplace(std::array<double, 3>{p.x, p.y, p.z},
                                               static_cast<int>(out.welded_points.size()));
    if (added) out.welded_points.push_back(p);
    return it->second;
  };
  int default_material = -1;
  for (size_t f = 0; f < raw.polygons.size(); ++f) {
    const RawPolygon& polygon = raw.polygons[f];
    std::vector<glm::dvec3> all, at;
    for (const RawCorner& c : polygon.corners) all.push_back(points[c.point]);
    std::vector<RawCorner> corners;
    for (const int k : mesh_file::distinctCorners(all)) {
      corners.push_back(polygon.corners[k]);
      at.push_back(all[k]);
    }
    glm::dvec3 unit;
    bool fan = false;
    std::vector<Triangle> split;
    if (mesh_file::hasArea(at, &unit)) {
      for (const std::array<int, 3>& s : mesh_file::triangulatePolygon(at, unit, &fan)) {
        Triangle t;
        for (size_t k = 0; k < 3; ++k) {
          t.corners[k] = corners[s[k]];
          t.welded[k] = weld(at[s[k]]);
        }
        t.normal = glm::cross(at[s[1]] - at[s[0]], at[s[2]] - at[s[0]]);
        const double twice_area = glm::length(t.normal);
        if (!(twice_area > 0.0 && std::isfinite(twice_area))) continue;  // underflowed
        t.unit = t.normal / twice_area;
        t.polygon = static_cast<int>(f);
        split.push_back(t);
      }
    }
    if (split.empty()) {
      out.degenerate.add(polygon.where);
      continue;
    }
    if (fan) out.fell_back.add(polygon.where);
    int material = polygon.material;
    if (material < 0 || material >= static_cast<int>(materials->size())) {
      if (default_material < 0) {
        default_material = static_cast<int>(materials->size());
        materials->push_back(ObjectMaterial{});
        materials->back().name = "default";
      }
      material = default_material;
    }
    for (Triangle& t : split) {
      t.material = material;
      out.triangles.push_back(t);
    }
  }
  return out;
}

// 2. Open (one face) and non-manifold (more than two) edges: their counts, and a face of the
// first of each.
void countEdges(const RawObject& raw, const std::vector<Triangle>& triangles, Tally* open,
                Tally* non_manifold, int* non_manifold_edges) {
  std::unordered_map<uint64_t, int> faces_of_edge;
  const auto edge = [](const Triangle& t, size_t k) {
    const int a = t.welded[k], b = t.welded[(k + 1) % 3];
    return (uint64_t(std::min(a, b)) << 32) | uint32_t(std::max(a, b));
  };
  for (const Triangle& t : triangles) {
    for (size_t k = 0; k < 3; ++k) ++faces_of_edge[edge(t, k)];
  }
  for (const Triangle& t : triangles) {
    for (size_t k = 0; k < 3; ++k) {
      const int n = faces_of_edge[edge(t, k)];
      if (n == 1) open->add(raw.polygons[t.polygon].where);
      if (n > 2) non_manifold->add(raw.polygons[t.polygon].where);
    }
  }
  *non_manifold_edges = 0;
  for (const auto& [e, n] : faces_of_edge) *non_manifold_edges += n > 2 ? 1 : 0;
}

// Union-find over a vertex's faces (step 3).
int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// 3. For every corner (triangle * 3 + k), its smoothing group: the faces around its vertex
// joined across smooth edges, numbered from 0 over the whole mesh; and each group's unit normal,
// the area-weighted mean of its faces' (a group whose faces cancel out takes its first face's).
std::vector<int> smoothingGroups(const std::vector<Triangle>& triangles, size_t vertex_count,
                                 std::vector<glm::dvec3>* group_normal) {
  // The corners at each vertex (compressed rows).
  std::vector<int> start(vertex_count + 1, 0);
  for (const Triangle& t : triangles) {
    for (const int w : t.welded) ++start[w + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> corners(start.back());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (size_t k = 0; k < 3; ++k) corners[fill[triangles[t].welded[k]]++] = int(t * 3 + k);
  }
  std::vector<int> group(triangles.size() * 3, -1);
  int groups = 0;
  std::vector<std::pair<int, int>> edges;  // (the other vertex, the corner's index at this one)
  std::vector<int> parent, number;
  for (size_t w = 0; w < vertex_count; ++w) {
    const int first = start[w], n = start[w + 1] - first;
    edges.clear();
    parent.resize(n);
    for (int i = 0; i < n; ++i) {
      parent[i] = i;
      const int corner = corners[first + i];
      const Triangle& t = triangles[corner / 3];
      edges.emplace_back(t.welded[(corner + 1) % 3], i);
      edges.emplace_back(t.welded[(corner + 2) % 3], i);
    }
    // Faces that share an edge out of this vertex, with normals within 60 degrees.
    std::sort(edges.begin(), edges.end());
    for (size_t a = 0, b = 0; a < edges.size(); a = b) {
      while (b < edges.size() && edges[b].first == edges[a].first) ++b;
      for (size_t i = a; i < b; ++i) {
        for (size_t j = i + 1; j < b; ++j) {
          const glm::dvec3& ui = triangles[corners[first + edges[i].second] / 3].unit;
          const glm::dvec3& uj = triangles[corners[first + edges[j].second] / 3].unit;
          if (glm::dot(ui, uj) >= kSmoothCosine) {
            parent[findRoot(parent, edges[i].second)] = findRoot(parent, edges[j].second);
          }
        }
      }
    }
    number.assign(n, -1);
    for (int i = 0; i < n; ++i) {
      int& root_number = number[findRoot(parent, i)];
      if (root_number < 0) root_number = groups++;
      group[corners[first + i]] = root_number;
    }
  }
  group_normal->assign(groups, glm::dvec3(0.0));
  for (size_t c = 0; c < group.size(); ++c) (*group_normal)[group[c]] += triangles[c / 3].normal;
  std::vector<bool> normalised(groups, false);
  for (size_t c = 0; c < group.size(); ++c) {
    glm::dvec3& n = (*group_normal)[group[c]];
    if (normalised[group[c]]) continue;
    const double length = glm::length(n);
    n = length > 0.0 && std::isfinite(length) ? n / length : triangles[c / 3].unit;
    normalised[group[c]] = true;
  }
  return group;
}

// An output vertex: a welded position with one uv and one normal (the file's, or a group's).
struct VertexKey {
  int welded, uv, file_normal, group;
  bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (const int v : {k.welded, k.uv, k.file_normal, k.group}) {
      h = (h ^ static_cast<uint32_t>(v)) * 1099511628211ull;
    }
    return static_cast<size_t>(h);
  }
};

// 3. The output vertices and triangles.
void buildVertices(const RawObject& raw, const Triangulation& tri, const UpAxis up,
                   ObjectMesh* mesh, std::vector<glm::dvec3>* positions, int* clamped_uvs) {
  std::vector<glm::dvec3> group_normal;
  const std::vector<int> group =
      smoothingGroups(tri.triangles, tri.welded_points.size(), &group_normal);
  const auto uvOf = [&](const RawCorner& c) {
    return c.uv >= 0 && static_cast<size_t>(c.uv) < raw.uvs.size() ? c.uv : -1;
  };
  bool any_uv = false;
  for (const Triangle& t : tri.triangles) {
    for (const RawCorner& c : t.corners) any_uv = any_uv || uvOf(c) >= 0;
  }
  std::unordered_map<VertexKey, uint32_t, VertexKeyHash> vertex_of;
  for (size_t t = 0; t < tri.triangles.size(); ++t) {
    glm::uvec3 out;
    for (size_t k = 0; k < 3; ++k) {
      const RawCorner& c = tri.triangles[t].corners[k];
      const int uv = uvOf(c);
      glm::dvec3 normal = group_normal[group[t * 3 + k]];
      int file_normal = -1;
      if (c.normal >= 0 && static_cast<size_t>(c.normal) < raw.normals.size()) {
        const glm::dvec3 n = objectFromFile(raw.normals[c.normal], up);
        const double length = glm::length(n);
        if (length > 0.0 && std::isfinite(length)) {
          normal = n / length;
          file_normal = c.normal;
        }
      }
      const VertexKey key{tri.triangles[t].welded[k], uv, file_normal,
                          file_normal < 0 ? group[t * 3 + k] : -1};
      const auto [it, added] = vertex_of.emplace(key, static_cast<uint32_t>(positions->size()));
      if (added) {
        positions->push_back(tri.welded_points[key.welded]);
        mesh->normals.emplace_back(normal);
        if (any_uv) {
          const glm::dvec2 value = uv >= 0 ? raw.uvs[uv] : glm::dvec2(0.0);
          const glm::dvec2 kept = glm::clamp(value, -kMaxUv, kMaxUv);
          *clamped_uvs += kept != value;
          mesh->uvs.emplace_back(kept);
        }
      }
      out[static_cast<glm::length_t>(k)] = it->second;
    }
    mesh->triangles.push_back(out);
    mesh->triangle_material.push_back(tri.triangles[t].material);
  }
}

}  // namespace

Expected<ObjectMesh> buildObjectMesh(const std::string& file, RawObject raw,
                                     const ObjectImportOptions& options,
                                     ObjectImportReport* report) {
  ObjectImportReport& r = *report;
  Expected<std::vector<glm::dvec3>> points = objectPoints(file, raw, options);
  if (!points) return points.error();
  const Triangulation tri = triangulate(raw, *points, &raw.materials);
  r.degenerate_skipped = tri.degenerate.count;
  if (tri.triangles.empty()) {
    return Error{file + ": no faces with an area (" + std::to_string(tri.degenerate.count) +
                 " degenerate faces skipped)"};
  }
  Tally open, non_manifold;
  countEdges(raw, tri.triangles, &open, &non_manifold, &r.non_manifold_edges);
  r.boundary_edges = open.count;

  ObjectMesh mesh;
  std::vector<glm::dvec3> positions;
  int clamped_uvs = 0;
  buildVertices(raw, tri, options.up, &mesh, &positions, &clamped_uvs);
  mesh.materials = std::move(raw.materials);

  // 4. The origin at the centre of the bottom face of the bounding box (of what is left: a
  // degenerate face's point may have widened step 1's).
  glm::dvec3 lo = positions.front(), hi = positions.front();
  for (const glm::dvec3& p : positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::dvec3 origin = bottomCentre(lo, hi);
  mesh.positions.reserve(positions.size());
  for (const glm::dvec3& p : positions) mesh.positions.emplace_back(p - origin);
  updateObjectBounds(mesh);

  r.triangles = mesh.triangleCount();
  if (tri.degenerate.count > 0) {
    r.warnings.push_back(file + ": " + std::to_string(tri.degenerate.count) +
                         " degenerate faces skipped (the first at " + tri.degenerate.first + ")");
  }
  if (tri.fell_back.count > 0) {
    r.warnings.push_back(file + ": " + std::to_string(tri.fell_back.count) +
                         " self-intersecting polygons split as fans (the first at " +
                         tri.fell_back.first + ")");
  }
  if (r.boundary_edges > 0) {
    r.warnings.push_back(file + ": the mesh is not closed: " + std::to_string(r.boundary_edges) +
                         " open edges (the first at " + open.first +
                         "); it is drawn as it is, and may show its inside through the gaps");
  }
  if (r.non_manifold_edges > 0) {
    r.warnings.push_back(file + ": " + std::to_string(r.non_manifold_edges) +
                         " non-manifold edges, shared by more than two faces (the first at " +
                         non_manifold.first + ")");
  }
  if (clamped_uvs > 0) {
    r.warnings.push_back(file + ": " + std::to_string(clamped_uvs) +
                         " texture coordinates beyond 1e6 clamped");
  }
  return mesh;
}

}  // namespace relume::object_import
