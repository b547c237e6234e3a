// The built-in objects (a UV sphere, a flat-shaded box) and the bounds of an object mesh
// (object_mesh.h). The file import is object_import.cpp and object_mesh_build.cpp.
#include "reconstruct/model/object_mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace relume {
namespace {

// A built-in object at most this large (metres), as an imported one.
constexpr double kMaxBuiltInMetres = 100.0;

bool isAlbedo(glm::vec3 albedo) {
  for (int c = 0; c < 3; ++c) {
    if (!(albedo[c] >= 0.0f && albedo[c] <= 1.0f)) return false;
  }
  return true;
}

ObjectMaterial oneMaterial(const char* name, glm::vec3 albedo) {
  ObjectMaterial material;
  material.name = name;
  material.diffuse = albedo;
  return material;
}

}  // namespace

ObjectMesh makeSphereObject(double radius_m, glm::vec3 albedo, int segments) {
  RELUME_REQUIRE(std::isfinite(radius_m) && radius_m > 0.0 && 2.0 * radius_m <= kMaxBuiltInMetres,
                 "the radius must be > 0 and at most 50 m");
  RELUME_REQUIRE(segments >= 8 && segments <= 4096, "segments must be in [8, 4096]");
  RELUME_REQUIRE(isAlbedo(albedo), "the albedo must be in [0, 1]");
  const int rings = segments / 2;
  ObjectMesh mesh;
  // Rows of vertices from the north pole (theta 0) to the south pole (theta pi), each with the
  // seam twice (u 0 and 1); the poles are rows too, so every vertex has its own uv.
  // The poles and the seam are exact (sin(pi) is not 0 in floating point), so that copies of a
  // point are equal and the mesh is closed when welded by position.
  for (int i = 0; i <= rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    const double sin_theta = i == 0 || i == rings ? 0.0 : std::sin(theta);
    const double cos_theta = i == 0 ? 1.0 : i == rings ? -1.0 : std::cos(theta);
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * (j == segments ? 0 : j) / segments;
      const glm::dvec3 n(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta);
      mesh.positions.emplace_back(glm::dvec3(0.0, 0.0, radius_m) + radius_m * n);
      mesh.normals.emplace_back(n);
      mesh.uvs.emplace_back(float(j) / float(segments), 1.0f - float(i) / float(rings));
    }
  }
  // Quads (a, b, c, d) with a above b and d beside a towards +phi: (a, b, c) and (a, c, d) are
  // counter-clockwise seen from outside; at the poles one of them has no area and is left out.
  const auto at = [&](int i, int j) { return static_cast<unsigned>(i * (segments + 1) + j); };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const unsigned a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (i + 1 < rings) mesh.triangles.emplace_back(a, b, c);
      if (i > 0) mesh.triangles.emplace_back(a, c, d);
    }
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.materials.push_back(oneMaterial("sphere", albedo));
  updateObjectBounds(mesh);
  return mesh;
}

ObjectMesh makeBoxObject(glm::dvec3 size_m, glm::vec3 albedo) {
  for (int k = 0; k < 3; ++k) {
    RELUME_REQUIRE(std::isfinite(size_m[k]) && size_m[k] > 0.0 && size_m[k] <= kMaxBuiltInMetres,
                   "each side must be > 0 and at most 100 m");
  }
  RELUME_REQUIRE(isAlbedo(albedo), "the albedo must be in [0, 1]");
  // Each face: its outward normal n and two axes (u, v) with u x v = n, so the corners
  // -u-v, +u-v, +u+v, -u+v go counter-clockwise seen from outside.
  struct Face {
    glm::dvec3 n, u, v;
  };
  const Face faces[6] = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                         {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
                         {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}}};
  const glm::dvec3 half = 0.5 * size_m;
  const glm::dvec3 centre(0.0, 0.0, half.z);
  const double corner_u[4] = {-1, 1, 1, -1}, corner_v[4] = {-1, -1, 1, 1};
  ObjectMesh mesh;
  for (const Face& f : faces) {
    const auto first = static_cast<unsigned>(mesh.positions.size());
    for (int k = 0; k < 4; ++k) {
      mesh.positions.emplace_back(centre + half * (f.n + corner_u[k] * f.u + corner_v[k] * f.v));
      mesh.normals.emplace_back(f.n);
      mesh.uvs.emplace_back(0.5f * float(corner_u[k] + 1.0), 0.5f * float(corner_v[k] + 1.0));
    }
    mesh.triangles.emplace_back(first, first + 1, first + 2);
    mesh.triangles.emplace_back(first, first + 2, first + 3);
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.materials.push_back(oneMaterial("box", albedo));
  updateObjectBounds(mesh);
  return mesh;
}

void updateObjectBounds(ObjectMesh& mesh) {
  if (mesh.positions.empty()) {
    mesh.bounds_min = mesh.bounds_max = glm::vec3(0.0f);
    return;
  }
  mesh.bounds_min = mesh.bounds_max = mesh.positions.front();
  for (const glm::vec3& p : mesh.positions) {
    mesh.bounds_min = glm::min(mesh.bounds_min, p);
    mesh.bounds_max = glm::max(mesh.bounds_max, p);
  }
}

}  // namespace relume
