#pragma once
// Measures of an ObjectMesh for the object tests (reconstruct/model/object_mesh.h): area,
// enclosed volume, topology after welding by position, and a plain OBJ writer.
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "reconstruct/model/object_mesh.h"

namespace relume::test {

inline std::array<glm::dvec3, 3> trianglePoints(const ObjectMesh& mesh, size_t t) {
  const glm::uvec3 tri = mesh.triangles[t];
  return {glm::dvec3(mesh.positions[tri.x]), glm::dvec3(mesh.positions[tri.y]),
          glm::dvec3(mesh.positions[tri.z])};
}

/// Twice the area along the normal (right-handed, counter-clockwise).
inline glm::dvec3 triangleCross(const ObjectMesh& mesh, size_t t) {
  const auto p = trianglePoints(mesh, t);
  return glm::cross(p[1] - p[0], p[2] - p[0]);
}

inline double surfaceArea(const ObjectMesh& mesh) {
  double area = 0.0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    area += 0.5 * glm::length(triangleCross(mesh, t));
  return area;
}

/// The volume enclosed (divergence theorem): positive when the triangles face outwards.
inline double signedVolume(const ObjectMesh& mesh) {
  double volume = 0.0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto p = trianglePoints(mesh, t);
    volume += glm::dot(p[0], glm::cross(p[1], p[2])) / 6.0;
  }
  return volume;
}

/// For each position, the id of the first equal one (positions welded by equality).
inline std::vector<int> weldedIds(const ObjectMesh& mesh, int* count) {
  std::map<std::array<float, 3>, int> id_of;
  std::vector<int> id(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3& p = mesh.positions[i];
    id[i] = id_of.emplace(std::array<float, 3>{p.x, p.y, p.z}, static_cast<int>(id_of.size()))
                .first->second;
  }
  *count = static_cast<int>(id_of.size());
  return id;
}

/// Vertices, edges and faces once positions that are equal are one vertex.
struct WeldedTopology {
  int vertices = 0, edges = 0, faces = 0;
  int boundary_edges = 0, non_manifold_edges = 0;
  /// Edges whose two faces run along them in the same direction (an inconsistent winding).
  int misoriented_edges = 0;
  int eulerCharacteristic() const { return vertices - edges + faces; }
};

inline WeldedTopology weldedTopology(const ObjectMesh& mesh) {
  int vertices = 0;
  const std::vector<int> id = weldedIds(mesh, &vertices);
  // Per undirected edge: how many faces run along it forwards (low to high id) and backwards.
  std::map<std::pair<int, int>, std::array<int, 2>> uses;
  for (const glm::uvec3& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = id[t[k]], b = id[t[(k + 1) % 3]];
      ++uses[{std::min(a, b), std::max(a, b)}][a < b ? 0 : 1];
    }
  }
  WeldedTopology top;
  top.vertices = vertices;
  top.edges = static_cast<int>(uses.size());
  top.faces = mesh.triangleCount();
  for (const auto& [edge, n] : uses) {
    const int total = n[0] + n[1];
    top.boundary_edges += total == 1;
    top.non_manifold_edges += total > 2;
    top.misoriented_edges += total == 2 && n[0] != 1;
  }
  return top;
}

/// A connected part of a mesh (triangles that share a position, welded as above).
struct MeshPart {
  int triangles = 0;
  int boundary_edges = 0;
  double volume = 0.0;  // signed, as signedVolume: meaningful for a closed part
  double area = 0.0;
  bool closed() const { return boundary_edges == 0; }
};

inline std::vector<MeshPart> connectedParts(const ObjectMesh& mesh) {
  int vertices = 0;
  const std::vector<int> id = weldedIds(mesh, &vertices);
  std::vector<int> parent(static_cast<size_t>(vertices));
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  const auto root = [&](int i) {
    while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)];
    return i;
  };
  std::map<std::pair<int, int>, int> faces_of_edge;
  for (const glm::uvec3& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = id[t[k]], b = id[t[(k + 1) % 3]];
      parent[static_cast<size_t>(root(a))] = root(b);
      ++faces_of_edge[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::map<int, MeshPart> parts;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    MeshPart& part = parts[root(id[mesh.triangles[t].x])];
    const auto p = trianglePoints(mesh, t);
    ++part.triangles;
    part.volume += glm::dot(p[0], glm::cross(p[1], p[2])) / 6.0;
    part.area += 0.5 * glm::length(triangleCross(mesh, t));
  }
  for (const auto& [edge, n] : faces_of_edge) {
    if (n == 1) ++parts[root(edge.first)].boundary_edges;
  }
  std::vector<MeshPart> out;
  for (const auto& [r, part] : parts) out.push_back(part);
  return out;
}

/// Positions and faces only (no normals, uvs or materials), in the mesh's frame and units.
inline void writePlainObj(const ObjectMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  for (const glm::vec3& p : mesh.positions) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (const glm::uvec3& t : mesh.triangles) {
    out << "f " << t.x + 1 << ' ' << t.y + 1 << ' ' << t.z + 1 << '\n';
  }
}

}  // namespace relume::test
