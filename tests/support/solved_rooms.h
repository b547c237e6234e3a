#pragma once
// Rooms built by hand as if solved, for the tests of the room mesh and its import: each
// primitive stands both in the project (Primitive) and in the solution (SolvedPrimitive), so
// buildRoomMesh runs without a solve (header-only).
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/model/room_mesh.h"

namespace relume::test {

/// Adds primitive `id` of `kind` to `primitives` and its solved box lo..hi (with the wall axis
/// and plane offset of walls and ceilings) to `solution`.
inline void addSolvedPrimitive(RoomSolution* solution, std::vector<Primitive>* primitives, int id,
                               PrimitiveKind kind, int material, glm::dvec3 lo, glm::dvec3 hi,
                               SupportRef support = {}, Axis axis = Axis::kX, double offset = 0.0) {
  Primitive p;
  p.id = id;
  p.kind = kind;
  p.material = material;
  p.wall_axis = axis;
  p.support = support;
  primitives->push_back(p);
  SolvedPrimitive s;
  s.id = id;
  s.kind = kind;
  s.wall_axis = axis;
  s.offset.metres = offset;
  s.min = lo;
  s.max = hi;
  solution->primitives.push_back(s);
}

/// The area of a planar polygon face: half the norm of its vector area (the sum of the cross
/// products of consecutive corners).
inline double faceArea(const RoomPolyMesh& mesh, RoomPolyMesh::FaceHandle f) {
  std::vector<OpenMesh::Vec3d> p;
  for (const auto v : mesh.fv_range(f)) p.push_back(mesh.point(v));
  OpenMesh::Vec3d n(0, 0, 0);
  for (size_t i = 0; i < p.size(); ++i) n += OpenMesh::cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * n.norm();
}

}  // namespace relume::test
