// An object's shadow proxy (object_mesh.h, makeShadowProxy): its welded surface decimated by
// quadric error with OpenMesh.
#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <glm/geometric.hpp>

#include "reconstruct/model/object_mesh.h"

namespace relume {
namespace {

struct ProxyTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
};
using ProxyMesh = OpenMesh::TriMesh_ArrayKernelT<ProxyTraits>;
using Decimater = OpenMesh::Decimater::DecimaterT<ProxyMesh>;
using Quadric = OpenMesh::Decimater::ModQuadricT<ProxyMesh>::Handle;
using Hausdorff = OpenMesh::Decimater::ModHausdorffT<ProxyMesh>::Handle;
using NormalFlipping = OpenMesh::Decimater::ModNormalFlippingT<ProxyMesh>::Handle;

/// One vertex per cell of a grid of `cell` metres (0: per distinct position), at the mean of its
/// points: `out` the vertices, `index` each point's.
void clusterCorners(const std::vector<glm::vec3>& points, float cell, std::vector<glm::vec3>* out,
                    std::vector<uint32_t>* index) {
  using Key = std::tuple<float, float, float>;
  const auto key = [&](uint32_t v) {
    const glm::vec3 p = cell > 0.0f ? glm::floor(points[v] / cell) : points[v];
    return Key(p.x, p.y, p.z);
  };
  std::vector<uint32_t> order(points.size());
  for (size_t v = 0; v < order.size(); ++v) order[v] = static_cast<uint32_t>(v);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  out->clear();
  index->assign(points.size(), 0);
  std::vector<int> counts;
  for (size_t k = 0; k < order.size(); ++k) {
    if (k == 0 || key(order[k]) != key(order[k - 1])) {
      out->emplace_back(0.0f);
      counts.push_back(0);
    }
    out->back() += points[order[k]];
    ++counts.back();
    (*index)[order[k]] = static_cast<uint32_t>(out->size() - 1);
  }
  for (size_t c = 0; c < out->size(); ++c) (*out)[c] /= static_cast<float>(counts[c]);
}

/// Collapses edges of `surface`, the least quadric error first, with no face turned over: while
/// every removed point stays within `tolerance` of the faces left (0: no bound), down to
/// `faces` (0: as far as the bound allows). Collects the garbage: n_faces() counts the faces
/// left.
void decimate(ProxyMesh& surface, double tolerance, int faces) {
  Decimater decimater(surface);
  Quadric quadric;
  Hausdorff hausdorff;
  NormalFlipping flipping;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  if (tolerance > 0.0) {
    decimater.add(hausdorff);
    decimater.module(hausdorff).set_tolerance(tolerance);
  }
  decimater.add(flipping);
  decimater.initialize();
  decimater.decimate_to_faces(0, static_cast<size_t>(faces));
  surface.garbage_collection();
}

}  // namespace

ShadowProxy makeShadowProxy(const ObjectMesh& mesh, const ShadowProxyOptions& options) {
  ShadowProxy proxy;
  // Welded corners: one vertex per distinct position.
  std::vector<uint32_t> welded;
  clusterCorners(mesh.positions, 0.0f, &proxy.positions, &welded);
  // Far more triangles than the cap (a scanned or subdivided mesh): first one vertex per cell of
  // a grid that leaves about the cap, so that the decimater starts from that many.
  double clustered_m = 0.0;
  if (mesh.triangles.size() > 4 * static_cast<size_t>(std::max(options.max_triangles, 1))) {
    double area = 0.0;
    for (const glm::uvec3& t : mesh.triangles) {
      if (t.x >= welded.size() || t.y >= welded.size() || t.z >= welded.size()) continue;
      const double a = 0.5 * glm::length(glm::cross(mesh.positions[t.y] - mesh.positions[t.x],
                                                    mesh.positions[t.z] - mesh.positions[t.x]));
      if (std::isfinite(a)) area += a;
    }
    const float cell =
        static_cast<float>(std::sqrt(2.0 * area / std::max(options.max_triangles, 1)));
    if (cell > 0.0f) {
      std::vector<glm::vec3> coarse;
      std::vector<uint32_t> to_coarse;
      clusterCorners(proxy.positions, cell, &coarse, &to_coarse);
      for (uint32_t& w : welded) w = to_coarse[w];
      proxy.positions = std::move(coarse);
      clustered_m = std::sqrt(3.0) * cell;  // a corner and its cell's mean
    }
  }
  ProxyMesh surface;
  std::vector<ProxyMesh::VertexHandle> handles;
  handles.reserve(proxy.positions.size());
  for (const glm::vec3& p : proxy.positions) {
    handles.push_back(surface.add_vertex(ProxyMesh::Point(p.x, p.y, p.z)));
  }
  std::vector<glm::uvec3> kept;  // faces the halfedge mesh refuses, as they are
  omerr().disable();             // its "complex edge" for each: they are kept, not an error
  // The welded faces, once each: a face the welding collapsed left out, a face the clustering
  // made twice (or the file had twice) kept where it first comes.
  std::vector<glm::uvec3> faces_welded;
  std::vector<std::array<uint32_t, 3>> corners;  // each face's, sorted
  faces_welded.reserve(mesh.triangles.size());
  corners.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) {
    if (t.x >= welded.size() || t.y >= welded.size() || t.z >= welded.size()) continue;
    const glm::uvec3 w(welded[t.x], welded[t.y], welded[t.z]);
    if (w.x == w.y || w.y == w.z || w.z == w.x) continue;
    std::array<uint32_t, 3> sorted = {w.x, w.y, w.z};
    std::sort(sorted.begin(), sorted.end());
    faces_welded.push_back(w);
    corners.push_back(sorted);
  }
  std::vector<uint32_t> by_corners(faces_welded.size());
  for (size_t f = 0; f < by_corners.size(); ++f) by_corners[f] = static_cast<uint32_t>(f);
  std::stable_sort(by_corners.begin(), by_corners.end(),
                   [&](uint32_t a, uint32_t b) { return corners[a] < corners[b]; });
  std::vector<char> keep(faces_welded.size(), 0);
  for (size_t k = 0; k < by_corners.size(); ++k) {
    if (k == 0 || corners[by_corners[k]] != corners[by_corners[k - 1]]) keep[by_corners[k]] = 1;
  }
  for (size_t f = 0; f < faces_welded.size(); ++f) {
    if (keep[f] == 0) continue;
    const glm::uvec3 w = faces_welded[f];
    if (!surface.add_face(handles[w.x], handles[w.y], handles[w.z]).is_valid()) kept.push_back(w);
  }
  omerr().enable();
  const int faces = static_cast<int>(surface.n_faces());
  const glm::vec3 extent = mesh.bounds_max - mesh.bounds_min;
  const double tolerance = options.tolerance_fraction * glm::length(glm::dvec3(extent));
  if (faces > 0 && tolerance > 0.0) {
    // The boundaries of an open mesh stay where they are: a flat panel's outline, a seat's rim.
    surface.request_vertex_status();
    for (const ProxyMesh::VertexHandle v : surface.vertices()) {
      if (surface.is_boundary(v)) surface.status(v).set_locked(true);
    }
    surface.request_face_normals();
    surface.update_face_normals();
    decimate(surface, tolerance, 0);
    proxy.error_m = std::max(tolerance, clustered_m);
    const int kept_count = static_cast<int>(kept.size());
    if (static_cast<int>(surface.n_faces()) + kept_count > options.max_triangles) {
      decimate(surface, 0.0, std::max(options.max_triangles - kept_count, 1));
      proxy.error_m = -1.0;  // set below from the surface that is left
    }
  }
  // Read the decimated surface back: its vertices (renumbered) and faces, then the kept faces.
  std::vector<glm::vec3> positions;
  positions.reserve(surface.n_vertices());
  for (const ProxyMesh::VertexHandle v : surface.vertices()) {
    const ProxyMesh::Point& p = surface.point(v);
    positions.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                           static_cast<float>(p[2]));
  }
  for (const ProxyMesh::FaceHandle f : surface.faces()) {
    glm::uvec3 t(0);
    int k = 0;
    for (const ProxyMesh::VertexHandle v : surface.fv_range(f)) {
      if (k < 3) t[k++] = static_cast<uint32_t>(v.idx());
    }
    if (k == 3) proxy.triangles.push_back(t);
  }
  // The kept faces index the welded positions, which garbage collection renumbered: append
  // their corners as vertices of their own.
  for (const glm::uvec3& t : kept) {
    const uint32_t first = static_cast<uint32_t>(positions.size());
    for (int k = 0; k < 3; ++k) positions.push_back(proxy.positions[t[k]]);
    proxy.triangles.emplace_back(first, first + 1, first + 2);
  }
  proxy.positions = std::move(positions);
  if (proxy.error_m < 0.0) {
    // Beyond the tolerance: an estimate, the largest distance from a sample of the original's
    // corners to the proxy's nearest vertex (at least their distance to its surface).
    double worst = 0.0;
    const size_t step = std::max<size_t>(mesh.positions.size() / 500, 1);
    for (size_t v = 0; v < mesh.positions.size(); v += step) {
      double nearest = 1e30;
      for (const glm::vec3& q : proxy.positions) {
        nearest = std::min(nearest, static_cast<double>(glm::distance(q, mesh.positions[v])));
      }
      worst = std::max(worst, nearest);
    }
    proxy.error_m = worst;
  }
  return proxy;
}

bool isClosedOutward(const ShadowProxy& proxy) {
  if (proxy.triangles.empty()) return false;
  // Each directed edge once, and its reverse once: sorted, every edge (a, b) with a < b must
  // come exactly twice, once each way.
  std::vector<std::tuple<uint32_t, uint32_t, int>> edges;  // low, high, +1 / -1 by direction
  edges.reserve(3 * proxy.triangles.size());
  // The connected pieces (a union-find over the corners): each must enclose a positive volume
  // (a piece turned inward would otherwise pass inside a larger one's sum).
  std::vector<uint32_t> parent(proxy.positions.size());
  for (size_t v = 0; v < parent.size(); ++v) parent[v] = static_cast<uint32_t>(v);
  const auto root = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const glm::uvec3& t : proxy.triangles) {
    if (t.x >= proxy.positions.size() || t.y >= proxy.positions.size() ||
        t.z >= proxy.positions.size()) {
      return false;
    }
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) return false;
      edges.emplace_back(std::min(a, b), std::max(a, b), a < b ? 1 : -1);
      parent[root(a)] = root(b);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t k = 0; k < edges.size(); k += 2) {
    if (k + 1 >= edges.size()) return false;
    const auto& [a0, b0, d0] = edges[k];
    const auto& [a1, b1, d1] = edges[k + 1];
    if (a0 != a1 || b0 != b1 || d0 == d1) return false;
    if (k + 2 < edges.size() && std::get<0>(edges[k + 2]) == a0 &&
        std::get<1>(edges[k + 2]) == b0) {
      return false;  // a third face on the edge
    }
  }
  // Six times each piece's signed volume (about its first corner: exact for a closed piece).
  std::vector<double> volume6(proxy.positions.size(), 0.0);
  for (const glm::uvec3& t : proxy.triangles) {
    const uint32_t r = root(t.x);
    const glm::dvec3 o(proxy.positions[r]);
    const glm::dvec3 p0 = glm::dvec3(proxy.positions[t.x]) - o;
    const glm::dvec3 p1 = glm::dvec3(proxy.positions[t.y]) - o;
    const glm::dvec3 p2 = glm::dvec3(proxy.positions[t.z]) - o;
    volume6[r] += glm::dot(p0, glm::cross(p1, p2));
  }
  for (const glm::uvec3& t : proxy.triangles) {
    if (!(volume6[root(t.x)] > 0.0)) return false;
  }
  return true;
}

}  // namespace relume
