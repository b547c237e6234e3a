#pragma once
// The room model as a mesh (DESIGN.md section 2: RoomModel): an OpenMesh PolyMesh built from a
// solved room (room_solve.h), with a material group and a primitive id on every face.
//
// Model only what the scene needs:
//  - the room shell (floor, ceiling, walls) faces inwards, towards the probe; boxes face out;
//  - faces nothing can see or light are left out: a box's bottom on its support, a box side
//    flush with a wall, the part of the floor under a box and of a wall behind a flush box side;
//  - coplanar neighbours share edges: a door in a wall, a box's footprint on the floor, a
//    rectangle on a box top are cut into their support face (the support is split along the
//    rectangle's lines), so the mesh has no T-junctions and every interior edge has two faces.
// Where walls are missing the floor and ceiling end at the bounds of the other primitives and
// the picks, plus a margin, and the open side has no wall.
#include <filesystem>
#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "reconstruct/result.h"
#include "reconstruct/room_model.h"
#include "reconstruct/room_solve.h"

namespace relume {

struct RoomMeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
};
using RoomPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<RoomMeshTraits>;

struct RoomMesh {
  RoomPolyMesh mesh;  // world metres; face normals set
  /// Face properties: index into the project's materials, and the primitive id the face
  /// belongs to.
  OpenMesh::FPropHandleT<int> material;
  OpenMesh::FPropHandleT<int> primitive;
  std::vector<MaterialGroup> materials;  // copied from the project, for export
  /// Faces left out because nothing sees them (for the report), and their total area in m^2.
  int omitted_faces = 0;
  double omitted_area_m2 = 0.0;

  RoomMesh();
  RoomMesh(const RoomMesh&) = delete;  // property handles are tied to `mesh`
  RoomMesh& operator=(const RoomMesh&) = delete;
  RoomMesh(RoomMesh&&) = default;
  RoomMesh& operator=(RoomMesh&&) = default;
};

/// Builds the mesh of a solved room. `primitives` are the project's (for materials and names);
/// solved primitives without a counterpart are an error.
Expected<RoomMesh> buildRoomMesh(const RoomSolution& solution,
                                 const std::vector<Primitive>& primitives,
                                 const std::vector<MaterialGroup>& materials);

/// Sanity of a built mesh, for tests and the report: every face planar and convex with a unit
/// normal, no degenerate edge, every edge with one or two faces (boundary edges only on open
/// sides), no T-junction (no vertex lying inside another face's edge).
struct MeshCheck {
  int faces = 0, vertices = 0, boundary_edges = 0, non_manifold_edges = 0, t_junctions = 0;
  double max_planarity_error_m = 0.0;
  double area_m2 = 0.0;
};
MeshCheck checkRoomMesh(const RoomMesh& mesh);

/// Writes the mesh as Wavefront OBJ (a `g`/`usemtl` group per material with an `.mtl` beside it
/// holding the display colours) or PLY (binary little-endian, with `material` and `primitive`
/// int face properties), by the extension (.obj / .ply). Atomic: temporary file, then rename.
Status writeRoomMesh(const RoomMesh& mesh, const std::filesystem::path& path);

}  // namespace relume
