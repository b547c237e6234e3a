// OBJ files for both importers (mesh_file_internal.h): a scan of the text for what
// tinyobjloader reads without a line number, then tinyobjloader, then its faces walked with their
// indices checked again.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>

#include "reconstruct/model/mesh_file_internal.h"

namespace relume::mesh_file {
namespace {

namespace fs = std::filesystem;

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

// Reads up to `most` numbers of a `v`, `vt` or `vn` line; false when one of the first `least`
// is missing or any given one is not a finite number.
bool finiteNumbers(std::istringstream& words, int least, int most) {
  std::string word;
  for (int k = 0; k < most; ++k) {
    if (!(words >> word)) return k >= least;
    char* end = nullptr;
    const double c = std::strtod(word.c_str(), &end);
    if (*end != '\0' || !std::isfinite(c)) return false;
  }
  return true;
}

// An index of a face corner ("7", "-1") resolved against the `count` defined so far, or an
// error naming the line.
std::optional<Error> checkCornerIndex(const std::string& at, const std::string& corner,
                                      const std::string& text, const char* what, const char* plural,
                                      long long count) {
  const std::optional<long long> index = parseInteger(text);
  if (!index || *index == 0) return Error{at + "bad face " + what + " index '" + corner + "'"};
  const long long resolved = *index > 0 ? *index - 1 : count + *index;
  if (resolved < 0 || resolved >= count) {
    return Error{at + "face " + what + " index " + std::to_string(*index) + " out of range (" +
                 std::to_string(count) + " " + plural + " defined before this line)"};
  }
  return std::nullopt;
}

Expected<ObjScan> scanObj(const std::string& file, const std::string& text, bool attributes) {
  ObjScan scan;
  std::istringstream lines(text);
  std::string line;
  long long counts[3] = {0, 0, 0};  // v, vt, vn
  for (int number = 1; std::getline(lines, line); ++number) {
    std::istringstream words(line);
    std::string token;
    if (!(words >> token) || token[0] == '#') continue;
    const std::string at = file + ": line " + std::to_string(number) + ": ";
    if (token == "v") {
      if (!finiteNumbers(words, 3, 3)) return Error{at + "expected a vertex of 3 finite numbers"};
      ++counts[0];
    } else if (token == "vt") {
      if (attributes && !finiteNumbers(words, 1, 3)) {
        return Error{at + "expected a texture coordinate of 1 to 3 finite numbers"};
      }
      ++counts[1];
    } else if (token == "vn") {
      if (attributes && !finiteNumbers(words, 3, 3)) {
        return Error{at + "expected a normal of 3 finite numbers"};
      }
      ++counts[2];
    } else if (token == "f" || token == "fo") {
      std::string corner;
      int corners = 0;
      while (words >> corner) {
        // "v", "v/vt", "v//vn" or "v/vt/vn".
        const size_t slash = corner.find('/');
        if (auto e = checkCornerIndex(at, corner, corner.substr(0, slash), "vertex", "vertices",
                                      counts[0])) {
          return *e;
        }
        if (attributes && slash != std::string::npos) {
          const size_t second = corner.find('/', slash + 1);
          const std::string vt = corner.substr(slash + 1, second - slash - 1);
          const std::string vn =
              second == std::string::npos ? std::string() : corner.substr(second + 1);
          if (!vt.empty()) {
            if (auto e =
                    checkCornerIndex(at, corner, vt, "texture", "texture coordinates", counts[1]))
              return *e;
          }
          if (!vn.empty()) {
            if (auto e = checkCornerIndex(at, corner, vn, "normal", "normals", counts[2]))
              return *e;
          }
        }
        ++corners;
      }
      if (corners > 255) return Error{at + "a face with more than 255 vertices"};
      scan.face_lines.push_back(number);
    } else if (token == "mtllib") {
      std::string name;
      std::getline(words >> std::ws, name);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) {
        name.pop_back();
      }
      if (!name.empty()) scan.mtllibs.push_back(name);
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

}  // namespace

std::string formatNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

Expected<std::string> readWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open for reading"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{path.string() + ": read error"};
  return buffer.str();
}

Expected<ObjFile> readObjFile(const fs::path& path, bool attributes,
                              std::vector<std::string>* warnings) {
  const std::string file = path.string();
  Expected<std::string> text = readWholeFile(path);
  if (!text) return text.error();
  Expected<ObjScan> scan = scanObj(file, *text, attributes);
  if (!scan) return scan.error();

  ObjFile obj;
  obj.scan = std::move(*scan);
  std::string warn, err;
  std::string base = path.parent_path().string();
  if (!base.empty()) base += '/';
  const bool ok = tinyobj::LoadObj(&obj.attrib, &obj.shapes, &obj.materials, &warn, &err,
                                   file.c_str(), base.c_str(), /*triangulate=*/false);
  if (!ok) {
    return Error{file + ": " + (err.empty() ? std::string("cannot read the OBJ") : err)};
  }
  // Errors of a readable OBJ (a missing MTL file) are warnings: the geometry is still there.
  appendMessages(file, warn + err, warnings);
  return obj;
}

Status forEachObjFace(const std::string& file, const ObjFile& obj, bool attributes,
                      const std::function<void(const ObjFace&)>& visit,
                      std::vector<std::string>* warnings) {
  const ObjScan& scan = obj.scan;
  const size_t counts[3] = {obj.attrib.vertices.size() / 3, obj.attrib.texcoords.size() / 2,
                            obj.attrib.normals.size() / 3};
  // The scan checked the indices against the lines it counted; tinyobjloader may read fewer (a
  // vertex line with a NUL byte in it, found by fuzzing), so check again.
  const auto unread = [&](int index, size_t count, const char* what,
                          const char* plural) -> std::optional<std::string> {
    if (index >= 0 && static_cast<size_t>(index) < count) return std::nullopt;
    return std::string(" refers to a ") + what + " that could not be read (" +
           std::to_string(count) + " " + plural + " read)";
  };
  size_t face_number = 0;
  for (const tinyobj::shape_t& shape : obj.shapes) {
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++face_number) {
      ObjFace face;
      face.shape = &shape;
      face.where = face_number < scan.face_lines.size()
                       ? "line " + std::to_string(scan.face_lines[face_number])
                       : "face " + std::to_string(face_number);
      const size_t n = shape.mesh.num_face_vertices[f];
      if (offset + n > shape.mesh.indices.size()) {
        return Error{file + ": " + face.where + ": the face's corners could not be read"};
      }
      face.corners = std::span<const tinyobj::index_t>(shape.mesh.indices).subspan(offset, n);
      for (size_t k = 0; k < n; ++k) {
        const tinyobj::index_t& c = face.corners[k];
        std::optional<std::string> problem =
            unread(c.vertex_index, counts[0], "vertex", "vertices");
        if (attributes && !problem && c.texcoord_index != -1) {
          problem =
              unread(c.texcoord_index, counts[1], "texture coordinate", "texture coordinates");
        }
        if (attributes && !problem && c.normal_index != -1) {
          problem = unread(c.normal_index, counts[2], "normal", "normals");
        }
        if (problem) {
          return Error{file + ": " + face.where + ": face vertex " + std::to_string(k + 1) +
                       *problem};
        }
      }
      offset += n;
      face.material = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      if (face.material >= static_cast<int>(obj.materials.size())) face.material = -1;
      visit(face);
    }
  }
  if (face_number == 0) {
    if (scan.unknown_lines > 0) {
      return Error{file + ": line " + std::to_string(scan.first_unknown_line) +
                   ": not an OBJ statement ('" + scan.first_unknown + "'); no faces read"};
    }
    return Error{file + ": no faces (an empty mesh)"};
  }
  if (scan.unknown_lines > 0) {
    warnings->push_back(file + ": line " + std::to_string(scan.first_unknown_line) +
                        ": not an OBJ statement ('" + scan.first_unknown + "'), ignored (" +
                        std::to_string(scan.unknown_lines) + " such lines)");
  }
  return Status::success();
}

}  // namespace relume::mesh_file
