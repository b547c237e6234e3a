#include "reconstruct/model/mesh_import.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <system_error>

#include <tiny_obj_loader.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "reconstruct/base/file_io.h"
#include "reconstruct/base/finite.h"
#include "reconstruct/model/mesh_file_internal.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using mesh_file::formatNumber;

// The largest material or primitive id a PLY face may carry.
constexpr double kMaxFaceId = double(1 << 20);

// One polygon as read: indices into RawMesh::points, its group and where it came from (for
// warnings: "line 12" for OBJ, "face 7" for PLY).
struct RawFace {
  std::vector<int> vertices;
  int group = 0;
  int primitive = -1;
  std::string where;
};

struct RawMesh {
  std::vector<glm::dvec3> points;
  std::vector<RawFace> faces;
  std::vector<MaterialGroup> groups;
};

// ---------------------------------------------------------------------------------------------
// OBJ

glm::vec3 clampColour(const tinyobj::real_t* c) {
  glm::vec3 out;
  for (int k = 0; k < 3; ++k) {
    const double x = std::isfinite(c[k]) ? c[k] : 0.8;
    out[k] = static_cast<float>(std::clamp(x, 0.0, 1.0));
  }
  return out;
}

Expected<RawMesh> readObj(const fs::path& path, std::vector<std::string>* warnings) {
  const std::string file = path.string();
  Expected<mesh_file::ObjFile> obj = mesh_file::readObjFile(path, /*attributes=*/false, warnings);
  if (!obj) return obj.error();

  RawMesh raw;
  const tinyobj::attrib_t& attrib = obj->attrib;
  raw.points.reserve(attrib.vertices.size() / 3);
  for (size_t i = 0; i + 2 < attrib.vertices.size(); i += 3) {
    raw.points.emplace_back(attrib.vertices[i], attrib.vertices[i + 1], attrib.vertices[i + 2]);
  }

  // Groups: the MTL's materials (Kd, written by writeRoomMesh as the sRGB display colour, is
  // kept as it is), else the g/o names, else one "default" group.
  std::map<std::string, int> group_of_name;
  int default_group = -1;
  const auto defaultGroup = [&] {
    if (default_group < 0) {
      default_group = static_cast<int>(raw.groups.size());
      raw.groups.push_back({"default", MaterialGroup{}.display_colour});
    }
    return default_group;
  };
  const bool by_material = !obj->materials.empty();
  for (const tinyobj::material_t& m : obj->materials) {
    raw.groups.push_back({m.name, clampColour(m.diffuse)});
  }
  const auto shapeGroup = [&](const tinyobj::shape_t& shape) {
    if (shape.name.empty()) return defaultGroup();
    const auto [it, added] = group_of_name.emplace(shape.name, static_cast<int>(raw.groups.size()));
    if (added) raw.groups.push_back({shape.name, MaterialGroup{}.display_colour});
    return it->second;
  };
  const Status walked = mesh_file::forEachObjFace(
      file, *obj, /*attributes=*/false,
      [&](const mesh_file::ObjFace& f) {
        RawFace face;
        face.where = f.where;
        for (const tinyobj::index_t& c : f.corners) face.vertices.push_back(c.vertex_index);
        if (by_material) {
          face.group = f.material >= 0 ? f.material : defaultGroup();
        } else {
          face.group = shapeGroup(*f.shape);
        }
        raw.faces.push_back(std::move(face));
      },
      warnings);
  if (!walked) return *walked.failure;
  return raw;
}

// ---------------------------------------------------------------------------------------------
// PLY

Expected<RawMesh> readPly(const fs::path& path) {
  const std::string file = path.string();
  Expected<mesh_file::PlyFile> ply = mesh_file::readPlyFile(path);
  if (!ply) return ply.error();
  Expected<mesh_file::PlyPolygons> polygons = mesh_file::plyPolygons(file, *ply);
  if (!polygons) return polygons.error();

  RawMesh raw;
  raw.points = std::move(polygons->points);
  // An int/uchar `material` (as writeRoomMesh writes) and `primitive` per face: whole numbers in
  // range (a cast of 1e308 to int is undefined behaviour).
  const mesh_file::PlyElement& faces = *ply->element("face");
  const auto ids = [&](const char* name, std::vector<int>* out) -> Status {
    const int k = faces.find(name, false);
    if (k < 0) return Status::success();
    const std::vector<double>& values = faces.columns[static_cast<size_t>(k)].values;
    for (size_t f = 0; f < values.size(); ++f) {
      const double value = values[f];
      if (value != std::floor(value) || value < -1.0 || value > kMaxFaceId) {
        return Error{file + ": face " + std::to_string(f) + ": " + name + " " +
                     formatNumber(value) + " is not an id (a whole number from -1 to " +
                     std::to_string(static_cast<long long>(kMaxFaceId)) + ")"};
      }
      out->push_back(static_cast<int>(value));
    }
    return Status::success();
  };
  std::vector<int> materials, primitives;
  if (Status s = ids("material", &materials); !s) return *s.failure;
  if (Status s = ids("primitive", &primitives); !s) return *s.failure;

  // Groups: the material indices, named by "comment material <i> <name>" lines (as
  // writeRoomMesh writes); faces without one go to "default".
  std::map<int, std::string> comment_names;
  for (const std::string& comment : ply->comments) {
    std::istringstream words(comment);
    std::string what;
    int index = -1;
    if (words >> what && what == "material" && words >> index && index >= 0 &&
        index <= kMaxFaceId) {
      std::string name;
      std::getline(words >> std::ws, name);
      comment_names[index] = name;
    }
  }
  int group_count = 0;
  if (!materials.empty()) {
    for (const int m : materials) group_count = std::max(group_count, m + 1);
    for (const auto& [index, name] : comment_names) group_count = std::max(group_count, index + 1);
    if (group_count > 1 << 20) return Error{file + ": material index too large"};
  }
  for (int g = 0; g < group_count; ++g) {
    const auto it = comment_names.find(g);
    raw.groups.push_back({it != comment_names.end() ? it->second : "material_" + std::to_string(g),
                          {0.8f, 0.8f, 0.8f}});
  }
  int default_group = -1;
  for (size_t f = 0; f < polygons->faces.size(); ++f) {
    RawFace face;
    face.vertices = std::move(polygons->faces[f]);
    face.where = "face " + std::to_string(f);
    face.primitive = f < primitives.size() ? primitives[f] : -1;
    const int m = f < materials.size() ? materials[f] : -1;
    if (m >= 0) {
      face.group = m;
    } else {
      if (default_group < 0) {
        default_group = static_cast<int>(raw.groups.size());
        raw.groups.push_back({"default", MaterialGroup{}.display_colour});
      }
      face.group = default_group;
    }
    raw.faces.push_back(std::move(face));
  }
  return raw;
}

// ---------------------------------------------------------------------------------------------
// Polygons to mesh faces

// The transform of the options, applied to a file point.
glm::dvec3 toWorld(const glm::dvec3& p, const MeshImportOptions& o) {
  return o.world_from_mesh * (o.metres_per_unit * p) + o.offset_m;
}

Expected<RoomMesh> buildMesh(const std::string& file, const RawMesh& raw,
                             const MeshImportOptions& options, MeshImportReport* report) {
  RoomMesh room;
  room.materials = raw.groups;
  RoomPolyMesh& mesh = room.mesh;

  // Vertices merged on exact equality after the transform, so faces that share a corner in the
  // file share a vertex (and their edges) in the mesh; created when first used.
  std::vector<glm::dvec3> world(raw.points.size());
  for (size_t i = 0; i < raw.points.size(); ++i) world[i] = toWorld(raw.points[i], options);
  // Every point a face uses is finite and within a room's reach: NaN, 1e308 or a light-year
  // would reach the ray scene, the patches and the GPU as undefined behaviour or lost precision.
  for (const RawFace& face : raw.faces) {
    for (const int index : face.vertices) {
      const glm::dvec3& p = world[static_cast<size_t>(index)];
      const bool finite = isFinite(p);
      const double reach = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      if (finite && reach <= kMaxRoomCoordinateMetres) continue;
      const std::string at =
          "(" + formatNumber(p.x) + ", " + formatNumber(p.y) + ", " + formatNumber(p.z) + ") m";
      if (!finite)
        return Error{file + ": " + face.where + ": a vertex at " + at + " is not finite"};
      return Error{file + ": " + face.where + ": a vertex at " + at + " is more than " +
                   formatNumber(kMaxRoomCoordinateMetres / 1000.0) +
                   " km from the origin: not a room in metres (check the units)"};
    }
  }
  std::map<std::array<double, 3>, RoomPolyMesh::VertexHandle> vertex_at;
  const auto vertexOf = [&](const glm::dvec3& p) -> RoomPolyMesh::VertexHandle {
    const std::array<double, 3> key = {p.x, p.y, p.z};
    const auto it = vertex_at.find(key);
    if (it != vertex_at.end()) return it->second;
    const auto v = mesh.add_vertex(OpenMesh::Vec3d(p.x, p.y, p.z));
    vertex_at.emplace(key, v);
    return v;
  };

  int non_manifold = 0, fell_back = 0;
  std::string first_non_manifold, first_degenerate, first_fallback;
  const auto addFace = [&](const std::vector<glm::dvec3>& corners, const RawFace& source) {
    std::vector<RoomPolyMesh::VertexHandle> handles;
    for (const glm::dvec3& c : corners) handles.push_back(vertexOf(c));
    if (options.flip_faces) std::reverse(handles.begin(), handles.end());
    RoomPolyMesh::FaceHandle f = mesh.add_face(handles);
    if (!f.is_valid()) {
      // OpenMesh refuses a face that would make an edge or vertex non-manifold: keep the face
      // on vertices of its own (it is still seen and lit), and say so.
      if (non_manifold++ == 0) first_non_manifold = source.where;
      // Copy the point first: add_vertex may grow the point array, and a reference into it
      // would dangle (a heap-use-after-free that fuzzing found, issue 9).
      for (auto& h : handles) {
        const OpenMesh::Vec3d point = mesh.point(h);
        h = mesh.add_vertex(point);
      }
      f = mesh.add_face(handles);
    }
    if (!f.is_valid()) return;  // cannot happen with fresh vertices; never crash
    mesh.property(room.material, f) = source.group;
    mesh.property(room.primitive, f) = source.primitive;
  };

  MeshImportReport local;
  MeshImportReport& r = report ? *report : local;
  for (const RawFace& face : raw.faces) {
    ++r.faces_read;
    // Corners in world metres, repeated corners (consecutive, or the last equal to the first)
    // dropped.
    std::vector<glm::dvec3> all, corners;
    for (const int index : face.vertices) all.push_back(world[static_cast<size_t>(index)]);
    for (const int k : mesh_file::distinctCorners(all))
      corners.push_back(all[static_cast<size_t>(k)]);
    glm::dvec3 unit;
    if (!mesh_file::hasArea(corners, &unit)) {
      if (r.degenerate_skipped++ == 0) first_degenerate = face.where;
      continue;
    }
    // A vertex used twice (a polygon touching itself) cannot be one mesh face.
    if (!mesh_file::hasRepeatedPoint(corners) && mesh_file::planarAndConvex(corners, unit)) {
      addFace(corners, face);
      continue;
    }
    ++r.triangulated;
    bool fallback = false;
    for (const auto& t : mesh_file::triangulatePolygon(corners, unit, &fallback)) {
      addFace({corners[static_cast<size_t>(t[0])], corners[static_cast<size_t>(t[1])],
               corners[static_cast<size_t>(t[2])]},
              face);
    }
    if (fallback && fell_back++ == 0) first_fallback = face.where;
  }
  if (mesh.n_faces() == 0) {
    return Error{file + ": no faces with an area (" + std::to_string(r.degenerate_skipped) +
                 " degenerate faces skipped)"};
  }
  if (r.degenerate_skipped > 0) {
    r.warnings.push_back(file + ": " + std::to_string(r.degenerate_skipped) +
                         " degenerate faces skipped (the first at " + first_degenerate + ")");
  }
  if (fell_back > 0) {
    r.warnings.push_back(file + ": " + std::to_string(fell_back) +
                         " self-intersecting polygons split as fans (the first at " +
                         first_fallback + ")");
  }
  if (non_manifold > 0) {
    r.warnings.push_back(file + ": " + std::to_string(non_manifold) +
                         " faces would make the mesh non-manifold and were added on vertices of "
                         "their own (the first at " +
                         first_non_manifold + ")");
  }
  mesh.update_face_normals();
  r.boundary_edges = 0;
  for (const auto e : mesh.edges()) r.boundary_edges += mesh.is_boundary(e) ? 1 : 0;
  if (r.boundary_edges > 0) {
    r.warnings.push_back(file + ": the mesh is not closed: " + std::to_string(r.boundary_edges) +
                         " open edges (light leaks through the gaps)");
  }
  return room;
}

}  // namespace

bool MeshImportOptions::check() const {
  if (!(std::isfinite(metres_per_unit) && metres_per_unit > 0.0)) return false;
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(offset_m[k])) return false;
  }
  // A rotation: orthonormal with determinant +1 (a mirror would turn every face inside out).
  const glm::dmat3 should_be_identity = glm::transpose(world_from_mesh) * world_from_mesh;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double x = should_be_identity[i][j];
      if (!std::isfinite(x) || std::abs(x - (i == j ? 1.0 : 0.0)) > 1e-9) return false;
    }
  }
  return glm::determinant(world_from_mesh) > 0.0;
}

Expected<RoomMesh> importRoomMesh(const fs::path& path, const MeshImportOptions& options,
                                  MeshImportReport* report) {
  RELUME_REQUIRE(options.check(),
                 "metres_per_unit must be > 0, world_from_mesh a rotation, offset_m finite");
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Error{file + (fs::exists(path, ec) ? ": not a regular file" : ": no such file")};
  }
  if (fs::file_size(path, ec) == 0 && !ec) return Error{file + ": empty file"};
  MeshImportReport local;
  MeshImportReport& r = report ? *report : local;
  r = MeshImportReport{};
  const std::string ext = lowerExtension(path);
  Expected<RawMesh> raw = Error{""};
  if (ext == ".obj") {
    raw = readObj(path, &r.warnings);
  } else if (ext == ".ply") {
    raw = readPly(path);
  } else {
    return Error{file + ": unsupported mesh format '" + ext + "' (expected .obj or .ply)"};
  }
  if (!raw) return raw.error();
  return buildMesh(file, *raw, options, &r);
}

}  // namespace relume
