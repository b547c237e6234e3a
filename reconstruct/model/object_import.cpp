// Reading an object file (object_mesh.h, importObjectMesh): OBJ with its MTL's materials and
// diffuse textures, or PLY with its normals, texture coordinates and colours, to a RawObject
// (object_mesh_internal.h), which object_mesh_build.cpp makes the ObjectMesh.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <system_error>

#include "reconstruct/base/file_io.h"
#include "reconstruct/base/tonemap.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_file_internal.h"
#include "reconstruct/model/object_mesh.h"
#include "reconstruct/model/object_mesh_internal.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using object_import::RawCorner;
using object_import::RawObject;
using object_import::RawPolygon;

// PLY colours quantised to at most this many materials (one draw each).
constexpr size_t kMaxColourMaterials = 256;
// The largest texture read (a larger one is refused, with a warning): 16384 texels a side and
// 64 M texels (768 MB as linear float RGB).
constexpr int kMaxTextureDimension = 16384;
constexpr size_t kMaxTexturePixels = size_t(1) << 26;

double clamp01(double x, double otherwise) {
  return std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : otherwise;
}

glm::vec3 clampColour(const tinyobj::real_t* c, double otherwise) {
  return glm::vec3(clamp01(c[0], otherwise), clamp01(c[1], otherwise), clamp01(c[2], otherwise));
}

// ---------------------------------------------------------------------------------------------
// OBJ

// The MTL's materials: Kd the diffuse albedo, Ks the specular colour, Ns the roughness
// (object_mesh.h), map_Kd the texture, read once per file and converted to linear by readImage.
std::vector<ObjectMaterial> objMaterials(const fs::path& path, const mesh_file::ObjFile& obj,
                                         ObjectImportReport* report) {
  std::string mtl;
  for (const std::string& name : obj.scan.mtllibs) {
    mtl += (mtl.empty() ? "" : ", ") + (path.parent_path() / name).string();
  }
  if (mtl.empty()) mtl = path.string();
  std::map<fs::path, std::optional<Image>> textures;
  std::vector<ObjectMaterial> materials;
  for (const tinyobj::material_t& m : obj.materials) {
    ObjectMaterial material;
    material.name = m.name;
    material.diffuse = clampColour(m.diffuse, 0.8);
    material.specular = clampColour(m.specular, 0.0);
    const double ns = std::isfinite(m.shininess) ? std::max(0.0, double(m.shininess)) : 0.0;
    material.roughness = static_cast<float>(std::sqrt(2.0 / (ns + 2.0)));
    if (!m.diffuse_texname.empty()) {
      // Relative to the OBJ's folder, where tinyobjloader found the MTL; Windows exporters
      // write backslashes.
      std::string name = m.diffuse_texname;
      std::replace(name.begin(), name.end(), '\\', '/');
      const fs::path texture =
          fs::path(name).is_absolute() ? fs::path(name) : path.parent_path() / name;
      auto [it, added] = textures.emplace(texture, std::nullopt);
      if (added) {
        ReadOptions options;
        options.max_dimension = kMaxTextureDimension;
        options.max_pixels = kMaxTexturePixels;
        // A device or a folder is no texture (reading /dev/zero would never end).
        std::error_code ec;
        Expected<LoadedImage> read =
            fs::is_regular_file(texture, ec)
                ? readImage(texture, options)
                : Expected<LoadedImage>(
                      Error{texture.string() + ": " +
                            (fs::exists(texture, ec) ? "not a regular file" : "no such file")});
        if (read) {
          it->second = std::move(read->image);
          for (const std::string& w : read->warnings) report->warnings.push_back(w);
        } else {
          ++report->missing_textures;
          report->warnings.push_back(mtl + ": material '" + m.name + "': map_Kd '" +
                                     m.diffuse_texname + "' cannot be read (" +
                                     read.error().message + "); drawn without it");
        }
      }
      if (it->second) {
        material.texture = *it->second;
        material.texture_path = texture;
      }
    }
    materials.push_back(std::move(material));
  }
  return materials;
}

Expected<RawObject> readObj(const fs::path& path, ObjectImportReport* report) {
  const std::string file = path.string();
  Expected<mesh_file::ObjFile> obj =
      mesh_file::readObjFile(path, /*attributes=*/true, &report->warnings);
  if (!obj) return obj.error();
  RawObject raw;
  const tinyobj::attrib_t& a = obj->attrib;
  for (size_t i = 0; i + 2 < a.vertices.size(); i += 3) {
    raw.points.emplace_back(a.vertices[i], a.vertices[i + 1], a.vertices[i + 2]);
  }
  for (size_t i = 0; i + 2 < a.normals.size(); i += 3) {
    raw.normals.emplace_back(a.normals[i], a.normals[i + 1], a.normals[i + 2]);
  }
  for (size_t i = 0; i + 1 < a.texcoords.size(); i += 2) {
    raw.uvs.emplace_back(a.texcoords[i], a.texcoords[i + 1]);
  }
  const Status walked = mesh_file::forEachObjFace(
      file, *obj, /*attributes=*/true,
      [&](const mesh_file::ObjFace& f) {
        RawPolygon polygon;
        polygon.where = f.where;
        polygon.material = f.material;
        for (const tinyobj::index_t& c : f.corners) {
          polygon.corners.push_back({c.vertex_index, c.texcoord_index, c.normal_index});
        }
        raw.polygons.push_back(std::move(polygon));
      },
      &report->warnings);
  if (!walked) return *walked.failure;
  raw.materials = objMaterials(path, *obj, report);
  return raw;
}

// ---------------------------------------------------------------------------------------------
// PLY

// A column of an element by one of its usual names, or nullptr.
const std::vector<double>* plyColumn(const mesh_file::PlyElement* element,
                                     std::initializer_list<const char*> names) {
  if (!element) return nullptr;
  for (const char* name : names) {
    const int k = element->find(name, false);
    if (k >= 0) return &element->columns[static_cast<size_t>(k)].values;
  }
  return nullptr;
}

// The colours of an element (red, green, blue), display-encoded in [0, 1]: integers over their
// type's largest value, floats as they are. Empty when it has none.
std::vector<glm::dvec3> plyColours(const mesh_file::PlyElement* element) {
  std::vector<glm::dvec3> out;
  if (!element) return out;
  const int k[3] = {element->find("red", false), element->find("green", false),
                    element->find("blue", false)};
  if (k[0] < 0 || k[1] < 0 || k[2] < 0) return out;
  double scale[3];
  for (int c = 0; c < 3; ++c) {
    switch (element->properties[static_cast<size_t>(k[c])].type) {
      case mesh_file::PlyType::kInt8:
      case mesh_file::PlyType::kUint8:
        scale[c] = 1.0 / 255.0;
        break;
      case mesh_file::PlyType::kInt16:
      case mesh_file::PlyType::kUint16:
        scale[c] = 1.0 / 65535.0;
        break;
      case mesh_file::PlyType::kInt32:
      case mesh_file::PlyType::kUint32:
        scale[c] = 1.0 / 4294967295.0;
        break;
      default:
        scale[c] = 1.0;
    }
  }
  const size_t n = element->columns[static_cast<size_t>(k[0])].values.size();
  for (size_t i = 0; i < n; ++i) {
    glm::dvec3 colour;
    for (int c = 0; c < 3; ++c) {
      colour[c] =
          std::clamp(element->columns[static_cast<size_t>(k[c])].values[i] * scale[c], 0.0, 1.0);
    }
    out.push_back(colour);
  }
  return out;
}

// One material per colour: faces' colours (display-encoded) quantised to 8 bits a channel, or
// fewer until at most kMaxColourMaterials remain; each material's albedo is the mean linear
// colour of its faces.
void coloursToMaterials(const std::string& file, const std::vector<glm::dvec3>& face_colours,
                        RawObject* raw, ObjectImportReport* report) {
  std::map<std::array<int, 3>, int> material_of;
  std::vector<int> bin(face_colours.size());
  int bits = 8;
  for (;; --bits) {
    material_of.clear();
    const double levels = double((1 << bits) - 1);
    for (size_t f = 0; f < face_colours.size(); ++f) {
      std::array<int, 3> key;
      for (int c = 0; c < 3; ++c)
        key[c] = static_cast<int>(std::lround(face_colours[f][c] * levels));
      bin[f] = material_of.emplace(key, static_cast<int>(material_of.size())).first->second;
    }
    if (material_of.size() <= kMaxColourMaterials || bits == 1) break;
  }
  std::vector<glm::dvec3> sum(material_of.size(), glm::dvec3(0.0));
  std::vector<int> count(material_of.size(), 0);
  for (size_t f = 0; f < face_colours.size(); ++f) {
    glm::dvec3 linear;
    for (int c = 0; c < 3; ++c) linear[c] = srgbToLinear(static_cast<float>(face_colours[f][c]));
    sum[static_cast<size_t>(bin[f])] += linear;
    ++count[static_cast<size_t>(bin[f])];
    raw->polygons[f].material = bin[f];
  }
  for (size_t m = 0; m < sum.size(); ++m) {
    ObjectMaterial material;
    material.diffuse = glm::vec3(sum[m] / double(std::max(count[m], 1)));
    char name[32];
    std::snprintf(name, sizeof name, "colour %zu", m);
    material.name = name;
    raw->materials.push_back(std::move(material));
  }
  if (bits < 8) {
    report->warnings.push_back(file + ": the faces' colours were merged into " +
                               std::to_string(sum.size()) + " materials (" + std::to_string(bits) +
                               " bits a channel)");
  }
}

Expected<RawObject> readPly(const fs::path& path, ObjectImportReport* report) {
  const std::string file = path.string();
  Expected<mesh_file::PlyFile> ply = mesh_file::readPlyFile(path);
  if (!ply) return ply.error();
  Expected<mesh_file::PlyPolygons> polygons = mesh_file::plyPolygons(file, *ply);
  if (!polygons) return polygons.error();
  const mesh_file::PlyElement* vertex = ply->element("vertex");
  const mesh_file::PlyElement* face = ply->element("face");

  RawObject raw;
  raw.points = std::move(polygons->points);
  // Per-vertex normals and texture coordinates, by the names common writers use.
  const auto* nx = plyColumn(vertex, {"nx"});
  const auto* ny = plyColumn(vertex, {"ny"});
  const auto* nz = plyColumn(vertex, {"nz"});
  if (nx && ny && nz) {
    for (size_t i = 0; i < nx->size(); ++i) raw.normals.emplace_back((*nx)[i], (*ny)[i], (*nz)[i]);
  }
  const auto* u = plyColumn(vertex, {"s", "u", "texture_u", "texture_s"});
  const auto* v = plyColumn(vertex, {"t", "v", "texture_v", "texture_t"});
  if (u && v) {
    for (size_t i = 0; i < u->size(); ++i) raw.uvs.emplace_back((*u)[i], (*v)[i]);
  }
  for (size_t f = 0; f < polygons->faces.size(); ++f) {
    RawPolygon polygon;
    polygon.where = "face " + std::to_string(f);
    for (const int i : polygons->faces[f]) {
      polygon.corners.push_back({i, raw.uvs.empty() ? -1 : i, raw.normals.empty() ? -1 : i});
    }
    raw.polygons.push_back(std::move(polygon));
  }

  // Colours: the face's, else the mean of its corners'.
  const std::vector<glm::dvec3> face_colours = plyColours(face);
  const std::vector<glm::dvec3> vertex_colours = plyColours(vertex);
  if (!face_colours.empty() || !vertex_colours.empty()) {
    std::vector<glm::dvec3> colours(raw.polygons.size(), glm::dvec3(0.8));
    for (size_t f = 0; f < raw.polygons.size(); ++f) {
      if (!face_colours.empty()) {
        colours[f] = face_colours[f];
      } else if (!raw.polygons[f].corners.empty()) {
        glm::dvec3 sum(0.0);
        for (const RawCorner& c : raw.polygons[f].corners)
          sum += vertex_colours[static_cast<size_t>(c.point)];
        colours[f] = sum / double(raw.polygons[f].corners.size());
      }
    }
    coloursToMaterials(file, colours, &raw, report);
  }
  return raw;
}

}  // namespace

bool ObjectImportOptions::check() const {
  return std::isfinite(metres_per_unit) && metres_per_unit > 0.0 &&
         (up == UpAxis::kZ || up == UpAxis::kY);
}

Expected<ObjectMesh> importObjectMesh(const fs::path& path, const ObjectImportOptions& options,
                                      ObjectImportReport* report) {
  RELUME_REQUIRE(options.check(), "metres_per_unit must be finite and > 0, up kZ or kY");
  const std::string file = path.string();
  ObjectImportReport local;
  ObjectImportReport& r = report ? *report : local;
  r = ObjectImportReport{};
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Error{file + (fs::exists(path, ec) ? ": not a regular file" : ": no such file")};
  }
  if (fs::file_size(path, ec) == 0 && !ec) return Error{file + ": empty file"};
  const std::string ext = lowerExtension(path);
  Expected<RawObject> raw = Error{""};
  if (ext == ".obj") {
    raw = readObj(path, &r);
  } else if (ext == ".ply") {
    raw = readPly(path, &r);
  } else {
    return Error{file + ": unsupported object format '" + ext + "' (expected .obj or .ply)"};
  }
  if (!raw) return raw.error();
  return object_import::buildObjectMesh(file, std::move(*raw), options, &r);
}

}  // namespace relume
