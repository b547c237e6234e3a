#pragma once
// Importing a room mesh (issue 4: rooms that were scanned or drawn in CAD, and radiometry tested
// apart from modelling): Wavefront OBJ (with its MTL) or PLY, into a RoomMesh with material
// groups taken from the file, in world metres, ready for radiometry.
//
// OBJ: faces take the material of the last `usemtl` (else the last `g`/`o` group, else one
// "default" group); the display colour is the MTL's Kd when there is one. Parsed with
// tinyobjloader (Debian libtinyobjloader-dev). PLY (ascii or binary): an int/uchar face property
// `material` (as writeRoomMesh writes) gives the group, named from "comment material <i> <name>"
// lines when present; `primitive` is kept when present. Polygons are kept as they are when
// planar and convex, else triangulated (fan from the first vertex, for convex polygons; ear
// clipping otherwise). A point a face uses must be finite and within 100 km of the origin after
// the transform (a room in metres); a face OpenMesh refuses as non-manifold is kept on vertices of
// its own.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"
#include "reconstruct/model/room_mesh.h"

namespace relume {

struct MeshImportOptions {
  /// File units to metres (0.01 for centimetres).
  double metres_per_unit = 1.0;
  /// Applied after scaling: point_in_world = world_from_mesh * (metres_per_unit * p) + offset.
  glm::dmat3 world_from_mesh{1.0};
  glm::dvec3 offset_m{0.0};
  /// Flip every face (files whose faces point out of the room).
  bool flip_faces = false;

  bool check() const;
};

struct MeshImportReport {
  int faces_read = 0;
  int triangulated = 0;  // non-planar or non-convex polygons split into triangles
  int degenerate_skipped = 0;
  int boundary_edges = 0;             // an open mesh (warned, not an error)
  std::vector<std::string> warnings;  // each names the file and line (OBJ) or face (PLY)
};

/// Reads a room mesh. Errors name the file and, for a malformed OBJ, the line; an empty mesh,
/// indices out of range and unsupported extensions are errors.
Expected<RoomMesh> importRoomMesh(const std::filesystem::path& path,
                                  const MeshImportOptions& options = {},
                                  MeshImportReport* report = nullptr);

}  // namespace relume
