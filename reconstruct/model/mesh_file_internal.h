#pragma once
// What the two mesh importers share (nothing outside reconstruct/model/ includes this): the room
// mesh import (mesh_import.cpp, into a RoomMesh) and the object import (object_import.cpp, into an
// ObjectMesh) read the same files and say the same things about them.
//   mesh_file_obj.cpp      an OBJ checked line by line, read by tinyobjloader, its faces walked
//   mesh_file_ply.cpp      a PLY (ascii or binary) read into one column per element property
//   mesh_file_polygon.cpp  polygons: repeated corners, area, planarity, convexity, ear clipping
#include <array>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <tiny_obj_loader.h>
#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"

namespace relume::mesh_file {

/// A number for a message ("1e+308", "0.5", "nan").
std::string formatNumber(double x);

/// The whole file; errors name it.
Expected<std::string> readWholeFile(const std::filesystem::path& path);

// ---------------------------------------------------------------------------------------------
// OBJ

/// What tinyobjloader does not say with a line number, found by a scan of the text: a vertex that
/// is not three finite numbers, a face index that is zero, not a number or out of range, lines
/// that are not OBJ at all. With `attributes`, the same for `vt` and `vn` lines and the texture
/// and normal indices of faces (the room import ignores both).
struct ObjScan {
  std::vector<int> face_lines;  // the line of every face, in file order
  int first_unknown_line = 0;
  std::string first_unknown;
  int unknown_lines = 0;
  std::vector<std::string> mtllibs;  // as the `mtllib` lines name them
};

/// An OBJ as tinyobjloader read it (polygons kept), with the scan of its text.
struct ObjFile {
  ObjScan scan;
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
};

/// Reads an OBJ and its MTL files. A missing MTL and tinyobjloader's other complaints about a
/// readable file are warnings, each prefixed with the file.
Expected<ObjFile> readObjFile(const std::filesystem::path& path, bool attributes,
                              std::vector<std::string>* warnings);

/// One face of an ObjFile, its corners' indices checked against what was read.
struct ObjFace {
  const tinyobj::shape_t* shape = nullptr;
  std::span<const tinyobj::index_t> corners;
  int material = -1;  // tinyobjloader's material id, -1 when none
  std::string where;  // "line 12"
};

/// Calls `visit` for every face in file order. Errors: a corner whose vertex (with `attributes`,
/// also its texture or normal) was not read, which the scan cannot see (a NUL byte in a line),
/// and an OBJ without faces; a warning names the first line that is not OBJ.
Status forEachObjFace(const std::string& file, const ObjFile& obj, bool attributes,
                      const std::function<void(const ObjFace&)>& visit,
                      std::vector<std::string>* warnings);

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

/// One property's values for every item of its element.
struct PlyColumn {
  /// A scalar: one value per item. A list: every item's entries, one after the other.
  std::vector<double> values;
  /// A list: item i's entries are values[offsets[i] .. offsets[i + 1]); empty for a scalar.
  std::vector<size_t> offsets;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
  std::vector<PlyColumn> columns;  // one per property

  /// The index of the property called `name` (a list or not, as asked), or -1.
  int find(const std::string& property, bool list) const;
};

struct PlyFile {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<std::string> comments;  // each "comment" line's text after the keyword
  std::vector<PlyElement> elements;

  const PlyElement* element(const std::string& name) const;
};

/// Reads a PLY's header and body. Errors name the file and the header line, or the element and
/// item the body ended in (and, ascii, its line); a scalar that is not finite, and a list length
/// that is not a whole number up to 1e6, are errors naming the item.
Expected<PlyFile> readPlyFile(const std::filesystem::path& path);

/// The points (x, y, z of the `vertex` element) and the polygons (the `face` element's
/// `vertex_indices` or `vertex_index` list) of a PLY. Errors: either missing, no faces, an index
/// that is not a vertex (naming the face).
struct PlyPolygons {
  std::vector<glm::dvec3> points;
  std::vector<std::vector<int>> faces;
};
Expected<PlyPolygons> plyPolygons(const std::string& file, const PlyFile& ply);

// ---------------------------------------------------------------------------------------------
// Polygons

/// A polygon (or triangle) is degenerate when its area is below this times its size squared.
inline constexpr double kDegenerateRelative = 1e-12;

/// The Newell normal: twice the area along the normal.
glm::dvec3 newellNormal(const std::vector<glm::dvec3>& p);
/// The largest distance from the first corner to another (the polygon's size, within a factor 2).
double diameter(const std::vector<glm::dvec3>& p);
/// The corners left when repeated ones are dropped (consecutive equal points, and the last ones
/// equal to the first): indices into `p`.
std::vector<int> distinctCorners(const std::vector<glm::dvec3>& p);
/// True when the polygon's area is at least kDegenerateRelative times its size squared (and
/// finite); `unit` is then its unit normal.
bool hasArea(const std::vector<glm::dvec3>& p, glm::dvec3* unit);
/// True when a point occurs twice (a polygon touching itself).
bool hasRepeatedPoint(const std::vector<glm::dvec3>& p);
/// Planar and convex, with every turn to the same side of `unit`.
bool planarAndConvex(const std::vector<glm::dvec3>& p, const glm::dvec3& unit);

/// Triangles (corner indices, in the polygon's winding) covering a polygon with an area: a fan
/// when it is planar, convex and touches itself nowhere, else ear clipping in its plane; a
/// polygon with no ear (self-intersecting) falls back to a fan of what is left and sets
/// `fell_back`. Triangles without an area (collinear corners) are left out.
std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<glm::dvec3>& p,
                                                   const glm::dvec3& unit, bool* fell_back);

}  // namespace relume::mesh_file
