#pragma once
// The object import's two stages (object_mesh.h has the interface; nothing outside
// reconstruct/model/object_*.cpp includes this):
//   object_import.cpp      OBJ (+MTL, textures) and PLY files to a RawObject
//   object_mesh_build.cpp  a RawObject to an ObjectMesh: units and up axis, triangles, welded
//                          topology, normals, the bottom-centre origin
//   object_mesh.cpp        the built-in sphere and box, bounds, the options' check
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/model/object_mesh.h"

namespace relume::object_import {

/// One corner of a polygon as the file gives it: indices into RawObject's arrays (-1: none).
struct RawCorner {
  int point = -1;
  int uv = -1;
  int normal = -1;
};

struct RawPolygon {
  std::vector<RawCorner> corners;
  int material = -1;  // into RawObject::materials; -1: none (a default material is added)
  std::string where;  // "line 12" (OBJ), "face 7" (PLY)
};

/// An object file as read, in its own units and axes.
struct RawObject {
  std::vector<glm::dvec3> points;
  std::vector<glm::dvec3> normals;  // need not be unit
  std::vector<glm::dvec2> uvs;
  std::vector<RawPolygon> polygons;
  std::vector<ObjectMaterial> materials;
};

/// The object mesh of a file that was read (`file` names it in messages). Fills the report's
/// triangle, degenerate and edge counts and adds its warnings.
Expected<ObjectMesh> buildObjectMesh(const std::string& file, RawObject raw,
                                     const ObjectImportOptions& options,
                                     ObjectImportReport* report);

}  // namespace relume::object_import
