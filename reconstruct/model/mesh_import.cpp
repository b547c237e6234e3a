#include "reconstruct/model/mesh_import.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>

#include <tiny_obj_loader.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "reconstruct/base/file_io.h"
#include "reconstruct/base/finite.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
// A polygon is planar when no vertex is further than this from its plane, relative to its size.
constexpr double kPlanarRelative = 1e-9;
// A polygon (or triangle) is degenerate when its area is below this times its size squared.
constexpr double kDegenerateRelative = 1e-12;
// The largest material or primitive id a PLY face may carry.
constexpr double kMaxFaceId = double(1 << 20);

// A number for a message ("1e+308", "0.5", "nan").
std::string formatNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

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

Expected<std::string> readWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open for reading"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{path.string() + ": read error"};
  return buffer.str();
}

// ---------------------------------------------------------------------------------------------
// OBJ

// The statements of the OBJ format (and MTL references); anything else is reported.
bool isObjStatement(const std::string& token) {
  static const char* const kKnown[] = {
      "v",     "vt",         "vn",        "vp",     "f",        "fo",       "l",      "p",
      "g",     "o",          "s",         "mg",     "usemtl",   "mtllib",   "usemap", "maplib",
      "lod",   "shadow_obj", "trace_obj", "cstype", "deg",      "bmat",     "step",   "curv",
      "curv2", "surf",       "parm",      "trim",   "hole",     "scrv",     "sp",     "end",
      "con",   "ctech",      "stech",     "bevel",  "c_interp", "d_interp", "vw"};
  return std::any_of(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return token == k; });
}

std::optional<long long> parseInteger(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size()) return std::nullopt;
  return value;
}

// What tinyobjloader does not say with a line number: a vertex that is not three numbers, a
// face index that is zero, not a number or out of range, lines that are not OBJ at all. Also
// the line of every face, in file order, so later warnings can name it.
struct ObjScan {
  std::vector<int> face_lines;
  int first_unknown_line = 0;
  std::string first_unknown;
  int unknown_lines = 0;
};

Expected<ObjScan> scanObj(const std::string& file, const std::string& text) {
  ObjScan scan;
  std::istringstream lines(text);
  std::string line;
  long long vertex_count = 0;
  for (int number = 1; std::getline(lines, line); ++number) {
    std::istringstream words(line);
    std::string token;
    if (!(words >> token) || token[0] == '#') continue;
    const std::string at = file + ": line " + std::to_string(number) + ": ";
    if (token == "v") {
      double x[3];
      for (double& c : x) {
        std::string word;
        char* end = nullptr;
        if (!(words >> word) || (c = std::strtod(word.c_str(), &end), *end != '\0') ||
            !std::isfinite(c)) {
          return Error{at + "expected a vertex of 3 finite numbers"};
        }
      }
      ++vertex_count;
    } else if (token == "f" || token == "fo") {
      std::string corner;
      int corners = 0;
      while (words >> corner) {
        const std::string index_text = corner.substr(0, corner.find('/'));
        const std::optional<long long> index = parseInteger(index_text);
        if (!index || *index == 0) {
          return Error{at + "bad face vertex index '" + corner + "'"};
        }
        const long long resolved = *index > 0 ? *index - 1 : vertex_count + *index;
        if (resolved < 0 || resolved >= vertex_count) {
          return Error{at + "face vertex index " + std::to_string(*index) + " out of range (" +
                       std::to_string(vertex_count) + " vertices defined before this line)"};
        }
        ++corners;
      }
      if (corners > 255) return Error{at + "a face with more than 255 vertices"};
      scan.face_lines.push_back(number);
    } else if (!isObjStatement(token)) {
      if (scan.unknown_lines++ == 0) {
        scan.first_unknown_line = number;
        scan.first_unknown = token.substr(0, 32);
      }
    }
  }
  return scan;
}

// tinyobjloader's messages, one per line, each prefixed with the file.
void appendMessages(const std::string& file, const std::string& messages,
                    std::vector<std::string>* out) {
  std::istringstream lines(messages);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty()) out->push_back(file + ": " + line);
  }
}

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
  Expected<std::string> text = readWholeFile(path);
  if (!text) return text.error();
  Expected<ObjScan> scan = scanObj(file, *text);
  if (!scan) return scan.error();

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  std::string base = path.parent_path().string();
  if (!base.empty()) base += '/';
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, file.c_str(),
                                   base.c_str(), /*triangulate=*/false);
  if (!ok) {
    return Error{file + ": " + (err.empty() ? std::string("cannot read the OBJ") : err)};
  }
  // Errors of a readable OBJ (a missing MTL file) are warnings: the geometry is still there.
  appendMessages(file, warn + err, warnings);

  RawMesh raw;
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
  const bool by_material = !materials.empty();
  if (by_material) {
    for (const tinyobj::material_t& m : materials) {
      raw.groups.push_back({m.name, clampColour(m.diffuse)});
    }
  }

  size_t face_number = 0;
  for (const tinyobj::shape_t& shape : shapes) {
    int shape_group = -1;
    if (!by_material) {
      if (shape.name.empty()) {
        shape_group = defaultGroup();
      } else {
        const auto [it, added] =
            group_of_name.emplace(shape.name, static_cast<int>(raw.groups.size()));
        if (added) raw.groups.push_back({shape.name, MaterialGroup{}.display_colour});
        shape_group = it->second;
      }
    }
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++face_number) {
      RawFace face;
      face.where = face_number < scan->face_lines.size()
                       ? "line " + std::to_string(scan->face_lines[face_number])
                       : "face " + std::to_string(face_number);
      const size_t n = shape.mesh.num_face_vertices[f];
      if (offset + n > shape.mesh.indices.size()) {
        return Error{file + ": " + face.where + ": the face's corners could not be read"};
      }
      for (size_t k = 0; k < n; ++k) {
        const int index = shape.mesh.indices[offset + k].vertex_index;
        // The scan checked the indices against the vertices it counted; tinyobjloader may read
        // fewer (a vertex line with a NUL byte in it, found by fuzzing), so check again.
        if (index < 0 || static_cast<size_t>(index) >= raw.points.size()) {
          return Error{file + ": " + face.where + ": face vertex " + std::to_string(k + 1) +
                       " refers to a vertex that could not be read (" +
                       std::to_string(raw.points.size()) + " vertices read)"};
        }
        face.vertices.push_back(index);
      }
      offset += n;
      if (by_material) {
        const int m = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
        face.group = m >= 0 && static_cast<size_t>(m) < materials.size() ? m : defaultGroup();
      } else {
        face.group = shape_group;
      }
      raw.faces.push_back(std::move(face));
    }
  }
  if (raw.faces.empty()) {
    if (scan->unknown_lines > 0) {
      return Error{file + ": line " + std::to_string(scan->first_unknown_line) +
                   ": not an OBJ statement ('" + scan->first_unknown + "'); no faces read"};
    }
    return Error{file + ": no faces (an empty mesh)"};
  }
  if (scan->unknown_lines > 0) {
    warnings->push_back(file + ": line " + std::to_string(scan->first_unknown_line) +
                        ": not an OBJ statement ('" + scan->first_unknown + "'), ignored (" +
                        std::to_string(scan->unknown_lines) + " such lines)");
  }
  return raw;
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> parsePlyType(const std::string& name) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kNames) {
    if (name == n) return t;
  }
  return std::nullopt;
}

size_t plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

// Reads scalars from the body of a PLY file, ascii or binary; a body that ends early is an error
// naming the file and the element it ended in.
class PlyBody {
 public:
  PlyBody(const std::string& bytes, size_t start, PlyFormat format)
      : bytes_(bytes), pos_(start), format_(format) {}

  // false when the body ended (or an ascii token is not a number).
  bool read(PlyType type, double* out) {
    if (format_ == PlyFormat::kAscii) return readAscii(out);
    const size_t size = plyTypeSize(type);
    if (pos_ + size > bytes_.size()) return false;
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    const bool big = format_ == PlyFormat::kBinaryBig;
    if (big != (std::endian::native == std::endian::big)) std::reverse(raw, raw + size);
    switch (type) {
      case PlyType::kInt8:
        *out = static_cast<std::int8_t>(raw[0]);
        break;
      case PlyType::kUint8:
        *out = raw[0];
        break;
      case PlyType::kInt16:
        *out = decode<std::int16_t>(raw);
        break;
      case PlyType::kUint16:
        *out = decode<std::uint16_t>(raw);
        break;
      case PlyType::kInt32:
        *out = decode<std::int32_t>(raw);
        break;
      case PlyType::kUint32:
        *out = decode<std::uint32_t>(raw);
        break;
      case PlyType::kFloat32:
        *out = decode<float>(raw);
        break;
      case PlyType::kFloat64:
        *out = decode<double>(raw);
        break;
    }
    return true;
  }
  // For ascii bodies: the 1-based line the last token was on.
  int line() const { return line_; }

 private:
  template <class T>
  static T decode(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }
  bool readAscii(double* out) {
    while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]))) {
      if (bytes_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= bytes_.size()) return false;
    const size_t start = pos_;
    while (pos_ < bytes_.size() && !std::isspace(static_cast<unsigned char>(bytes_[pos_]))) ++pos_;
    const std::string token = bytes_.substr(start, pos_ - start);
    char* end = nullptr;
    *out = std::strtod(token.c_str(), &end);
    return *end == '\0' && std::isfinite(*out);
  }

  const std::string& bytes_;
  size_t pos_;
  PlyFormat format_;
  int line_ = 1;
};

Expected<RawMesh> readPly(const fs::path& path, std::vector<std::string>* warnings) {
  const std::string file = path.string();
  Expected<std::string> bytes = readWholeFile(path);
  if (!bytes) return bytes.error();
  if (bytes->empty()) return Error{file + ": empty file"};
  if (bytes->compare(0, 3, "ply") != 0) return Error{file + ": not a PLY file (no 'ply' magic)"};

  // Header.
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  std::map<int, std::string> comment_names;
  size_t pos = 0;
  int header_lines = 0;
  bool ended = false;
  while (pos < bytes->size()) {
    const size_t eol = bytes->find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = bytes->substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    ++header_lines;
    const std::string at = file + ": header line " + std::to_string(header_lines) + ": ";
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (header_lines == 1) {
      if (keyword != "ply") return Error{file + ": not a PLY file (no 'ply' magic)"};
      continue;
    }
    if (keyword == "end_header") {
      ended = true;
      break;
    }
    if (keyword.empty() || keyword == "obj_info") continue;
    if (keyword == "format") {
      std::string name;
      words >> name;
      if (name == "ascii") {
        format = PlyFormat::kAscii;
      } else if (name == "binary_little_endian") {
        format = PlyFormat::kBinaryLittle;
      } else if (name == "binary_big_endian") {
        format = PlyFormat::kBinaryBig;
      } else {
        return Error{at + "unknown format '" + name + "'"};
      }
    } else if (keyword == "comment") {
      // "comment material <i> <name>", as writeRoomMesh writes; the name is the rest of the line.
      std::string what;
      int index = -1;
      if (words >> what && what == "material" && words >> index && index >= 0 &&
          index <= kMaxFaceId) {
        std::string name;
        std::getline(words >> std::ws, name);
        comment_names[index] = name;
      }
    } else if (keyword == "element") {
      PlyElement element;
      if (!(words >> element.name >> element.count) || element.count < 0) {
        return Error{at + "expected 'element <name> <count>'"};
      }
      elements.push_back(element);
    } else if (keyword == "property") {
      if (elements.empty()) return Error{at + "a property before any element"};
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> property.name;
        const auto c = parsePlyType(count_type), t = parsePlyType(item_type);
        if (!c || !t || property.name.empty()) return Error{at + "bad list property"};
        property.is_list = true;
        property.count_type = *c;
        property.type = *t;
      } else {
        const auto t = parsePlyType(type);
        words >> property.name;
        if (!t || property.name.empty()) return Error{at + "bad property '" + line + "'"};
        property.type = *t;
      }
      elements.back().properties.push_back(property);
    } else {
      return Error{at + "unknown header keyword '" + keyword + "'"};
    }
  }
  if (!ended) return Error{file + ": the header has no end_header"};
  if (!format) return Error{file + ": the header has no format line"};

  // Body, element by element.
  RawMesh raw;
  std::vector<int> materials;  // per face; -1 when absent
  bool has_material = false;
  PlyBody body(*bytes, pos, *format);
  bool has_vertices = false, has_faces = false;
  for (const PlyElement& element : elements) {
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    int x = -1, y = -1, z = -1, indices = -1, material = -1, primitive = -1;
    for (size_t k = 0; k < element.properties.size(); ++k) {
      const PlyProperty& p = element.properties[k];
      const int i = static_cast<int>(k);
      if (is_vertex && !p.is_list) {
        if (p.name == "x") x = i;
        if (p.name == "y") y = i;
        if (p.name == "z") z = i;
      }
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        indices = i;
      }
      if (is_face && !p.is_list && p.name == "material") material = i;
      if (is_face && !p.is_list && p.name == "primitive") primitive = i;
    }
    if (is_vertex) {
      if (x < 0 || y < 0 || z < 0) return Error{file + ": the vertex element has no x, y, z"};
      has_vertices = true;
    }
    if (is_face) {
      if (indices < 0) return Error{file + ": the face element has no vertex_indices list"};
      has_faces = true;
      has_material = material >= 0;
    }
    for (long long n = 0; n < element.count; ++n) {
      glm::dvec3 point(0.0);
      RawFace face;
      int face_material = -1;
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        const int i = static_cast<int>(k);
        const auto ended_early = [&] {
          std::string what = file + ": the data ended early (or is not a number) in " +
                             element.name + " " + std::to_string(n) + " of " +
                             std::to_string(element.count);
          if (*format == PlyFormat::kAscii) {
            what += " (body line " + std::to_string(body.line()) + ")";
          }
          return Error{what};
        };
        if (p.is_list) {
          double count = 0.0;
          if (!body.read(p.count_type, &count)) return ended_early();
          // Written so that NaN fails too (a float count can be NaN, and casting it to int is
          // undefined behaviour); a fractional count is no count either.
          if (!(count >= 0.0 && count <= 1e6) || count != std::floor(count)) {
            return Error{file + ": " + element.name + " " + std::to_string(n) +
                         ": bad list length " + formatNumber(count)};
          }
          for (int c = 0; c < static_cast<int>(count); ++c) {
            double value = 0.0;
            if (!body.read(p.type, &value)) return ended_early();
            if (i == indices) {
              if (!(value >= 0.0 && value < static_cast<double>(raw.points.size())) ||
                  value != std::floor(value)) {
                return Error{file + ": face " + std::to_string(n) + ": vertex index " +
                             formatNumber(value) + " out of range (" +
                             std::to_string(raw.points.size()) + " vertices)"};
              }
              face.vertices.push_back(static_cast<int>(value));
            }
          }
        } else {
          double value = 0.0;
          if (!body.read(p.type, &value)) return ended_early();
          if (!std::isfinite(value)) {
            return Error{file + ": " + element.name + " " + std::to_string(n) + ": property " +
                         p.name + " is not finite"};
          }
          if (i == x) point.x = value;
          if (i == y) point.y = value;
          if (i == z) point.z = value;
          if (i == material || i == primitive) {
            // An id: a whole number in range (a cast of 1e308 to int is undefined behaviour).
            if (value != std::floor(value) || value < -1.0 || value > kMaxFaceId) {
              return Error{file + ": face " + std::to_string(n) + ": " + p.name + " " +
                           formatNumber(value) + " is not an id (a whole number from -1 to " +
                           std::to_string(static_cast<long long>(kMaxFaceId)) + ")"};
            }
            (i == material ? face_material : face.primitive) = static_cast<int>(value);
          }
        }
      }
      if (is_vertex) raw.points.push_back(point);
      if (is_face) {
        face.where = "face " + std::to_string(n);
        raw.faces.push_back(std::move(face));
        materials.push_back(face_material);
      }
    }
    if (is_face && !has_vertices) return Error{file + ": faces before the vertex element"};
  }
  if (!has_faces || raw.faces.empty()) return Error{file + ": no faces (an empty mesh)"};

  // Groups: the material indices, named by the comments; faces without one go to "default".
  int group_count = 0;
  if (has_material) {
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
  for (size_t f = 0; f < raw.faces.size(); ++f) {
    if (materials[f] >= 0) {
      raw.faces[f].group = materials[f];
    } else {
      if (default_group < 0) {
        default_group = static_cast<int>(raw.groups.size());
        raw.groups.push_back({"default", MaterialGroup{}.display_colour});
      }
      raw.faces[f].group = default_group;
    }
  }
  (void)warnings;
  return raw;
}

// ---------------------------------------------------------------------------------------------
// Polygons to mesh faces

glm::dvec3 newellNormal(const std::vector<glm::dvec3>& p) {
  glm::dvec3 n(0.0);
  for (size_t i = 0; i < p.size(); ++i) n += glm::cross(p[i], p[(i + 1) % p.size()]);
  return n;  // twice the area along the normal
}

double diameter(const std::vector<glm::dvec3>& p) {
  double d = 0.0;
  for (size_t i = 0; i < p.size(); ++i) d = std::max(d, glm::length(p[i] - p[0]));
  return d;
}

// Planar within kPlanarRelative, and convex: every turn is to the same side of `unit` and the
// turns add up to one full turn (a star polygon's turns add up to more).
bool planarAndConvex(const std::vector<glm::dvec3>& p, const glm::dvec3& unit, double size) {
  for (const glm::dvec3& q : p) {
    if (std::abs(glm::dot(q - p[0], unit)) > kPlanarRelative * size) return false;
  }
  double turning = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 a = p[(i + 1) % p.size()] - p[i];
    const glm::dvec3 b = p[(i + 2) % p.size()] - p[(i + 1) % p.size()];
    const double sine = glm::dot(glm::cross(a, b), unit);
    if (sine < -kDegenerateRelative * glm::length(a) * glm::length(b)) return false;
    turning += std::atan2(sine, glm::dot(a, b));
  }
  return std::abs(turning - 2.0 * kPi) < 1e-6;
}

// Ear clipping in the polygon's plane (projected along `unit`); returns triangles as corner
// indices. A polygon with no ear (self-intersecting) falls back to a fan of what is left.
std::vector<std::array<int, 3>> earClip(const std::vector<glm::dvec3>& p, const glm::dvec3& unit,
                                        bool* fell_back) {
  // A 2D frame in the plane.
  const glm::dvec3 helper = std::abs(unit.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(helper, unit));
  const glm::dvec3 v = glm::cross(unit, u);
  std::vector<std::array<double, 2>> q;
  for (const glm::dvec3& x : p) q.push_back({glm::dot(x, u), glm::dot(x, v)});
  const auto cross2 = [&](int a, int b, int c) {
    return (q[b][0] - q[a][0]) * (q[c][1] - q[a][1]) - (q[b][1] - q[a][1]) * (q[c][0] - q[a][0]);
  };
  std::vector<int> left(p.size());
  for (size_t i = 0; i < p.size(); ++i) left[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> triangles;
  while (left.size() > 3) {
    bool clipped = false;
    const size_t n = left.size();
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int a = left[(i + n - 1) % n], b = left[i], c = left[(i + 1) % n];
      if (cross2(a, b, c) <= 0.0) continue;  // reflex or flat: not an ear
      bool empty = true;
      for (const int d : left) {
        if (d == a || d == b || d == c) continue;
        if (cross2(a, b, d) >= 0.0 && cross2(b, c, d) >= 0.0 && cross2(c, a, d) >= 0.0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      triangles.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) {
      *fell_back = true;
      for (size_t i = 1; i + 1 < left.size(); ++i)
        triangles.push_back({left[0], left[i], left[i + 1]});
      return triangles;
    }
  }
  triangles.push_back({left[0], left[1], left[2]});
  return triangles;
}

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
    std::vector<glm::dvec3> corners;
    for (const int index : face.vertices) {
      const glm::dvec3& p = world[static_cast<size_t>(index)];
      if (corners.empty() || corners.back() != p) corners.push_back(p);
    }
    while (corners.size() > 1 && corners.back() == corners.front()) corners.pop_back();
    const double size = corners.size() >= 3 ? diameter(corners) : 0.0;
    const glm::dvec3 normal = corners.size() >= 3 ? newellNormal(corners) : glm::dvec3(0.0);
    const double twice_area = glm::length(normal);
    if (corners.size() < 3 || !(twice_area > kDegenerateRelative * size * size) ||
        !std::isfinite(twice_area)) {
      if (r.degenerate_skipped++ == 0) first_degenerate = face.where;
      continue;
    }
    const glm::dvec3 unit = normal / twice_area;
    // A vertex used twice (a polygon touching itself) cannot be one mesh face.
    std::vector<std::array<double, 3>> keys;
    for (const glm::dvec3& c : corners) keys.push_back({c.x, c.y, c.z});
    std::sort(keys.begin(), keys.end());
    const bool repeats = std::adjacent_find(keys.begin(), keys.end()) != keys.end();
    if (!repeats && planarAndConvex(corners, unit, size)) {
      addFace(corners, face);
      continue;
    }
    ++r.triangulated;
    bool fallback = false;
    const auto triangles = earClip(corners, unit, &fallback);
    if (fallback && fell_back++ == 0) first_fallback = face.where;
    for (const auto& t : triangles) {
      const std::vector<glm::dvec3> tri = {corners[t[0]], corners[t[1]], corners[t[2]]};
      const double s = diameter(tri);
      if (!(glm::length(newellNormal(tri)) > kDegenerateRelative * s * s)) continue;  // collinear
      addFace(tri, face);
    }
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
    raw = readPly(path, &r.warnings);
  } else {
    return Error{file + ": unsupported mesh format '" + ext + "' (expected .obj or .ply)"};
  }
  if (!raw) return raw.error();
  return buildMesh(file, *raw, options, &r);
}

}  // namespace relume
