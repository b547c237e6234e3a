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
//
// How (room_mesh.cpp): every planar piece is an axis-aligned rectangle on an axis-aligned plane
// (a "sheet": the floor, the ceiling, each wall, each face of each box), cut into a grid by the
// coordinates of everything in it. Rectangles re-assign the cells they cover; two sheets on one
// plane facing each other (a box bottom on the floor, a box side on a wall, a box on a box) hide
// each other where they overlap, which is what leaves out the faces nobody sees. Every vertex
// lying on a sheet becomes a grid vertex of that sheet (repeated to a fixed point), so neighbours
// share their vertices and edges and no face has a vertex inside one of its edges. Boxes are cut
// at the room's bounds (a cabinet picked a little taller than the room) and boxes that overlap
// mesh as their union (what lies inside another box is hidden), both with a warning where it
// matters, so real picks still give a closed mesh.
#include <filesystem>
#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "reconstruct/base/result.h"
#include "reconstruct/model/room_model.h"
#include "reconstruct/model/room_solve.h"

namespace relume {

struct RoomMeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
};
using RoomPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<RoomMeshTraits>;

/// How far the floor and ceiling reach past everything else on a side without a wall, metres.
inline constexpr double kOpenSideMarginM = 0.5;
/// Coordinates closer than this are taken as the same (a box side flush with a wall), metres.
inline constexpr double kCoincidentM = 1e-6;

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
  /// Primitives left out of the mesh and why (a rectangle whose support is missing, a box of
  /// zero size), naming the primitive.
  std::vector<std::string> warnings;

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
  int faces = 0, vertices = 0, edges = 0, boundary_edges = 0, non_manifold_edges = 0,
      t_junctions = 0;
  /// Faces that are not convex or whose stored normal is not unit or not the polygon's, and
  /// edges shorter than kCoincidentM.
  int non_convex_faces = 0, bad_normals = 0, degenerate_edges = 0;
  /// Vertices whose faces do not form a single fan (OpenMesh's is_manifold).
  int non_manifold_vertices = 0;
  double max_planarity_error_m = 0.0;
  double area_m2 = 0.0;
  /// vertices - edges + faces (2 for a closed room shell of genus 0).
  int eulerCharacteristic() const { return vertices - edges + faces; }
};
MeshCheck checkRoomMesh(const RoomMesh& mesh);

/// Writes the mesh as Wavefront OBJ (a `g`/`usemtl` group per material with an `.mtl` beside it
/// holding the display colours) or PLY (binary little-endian, with `material` and `primitive`
/// int face properties), by the extension (.obj / .ply). Atomic: temporary file, then rename.
Status writeRoomMesh(const RoomMesh& mesh, const std::filesystem::path& path);

}  // namespace relume
