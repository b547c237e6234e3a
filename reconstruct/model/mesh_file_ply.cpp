// PLY files for both importers (mesh_file_internal.h): the header, then the body (ascii, binary
// little or big endian) read element by element into one column of numbers per property, which
// each importer then reads by name.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>

#include "reconstruct/model/mesh_file_internal.h"

namespace relume::mesh_file {
namespace {

namespace fs = std::filesystem;

// The longest list an item may have (a face of a million corners is no face).
constexpr double kMaxListLength = 1e6;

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

// Reads scalars from the body of a PLY file, ascii or binary.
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
  // Bytes not read yet (an upper bound on the items still to come).
  size_t left() const { return bytes_.size() - std::min(pos_, bytes_.size()); }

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

// The header: its format, comments and elements (without their columns); `pos` is left at the
// first byte of the body.
Expected<PlyFile> readHeader(const std::string& file, const std::string& bytes, size_t* pos) {
  PlyFile ply;
  std::optional<PlyFormat> format;
  int header_lines = 0;
  bool ended = false;
  while (*pos < bytes.size()) {
    const size_t eol = bytes.find('\n', *pos);
    if (eol == std::string::npos) break;
    std::string line = bytes.substr(*pos, eol - *pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    *pos = eol + 1;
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
      std::string text;
      std::getline(words >> std::ws, text);
      ply.comments.push_back(text);
    } else if (keyword == "element") {
      PlyElement element;
      if (!(words >> element.name >> element.count) || element.count < 0) {
        return Error{at + "expected 'element <name> <count>'"};
      }
      ply.elements.push_back(element);
    } else if (keyword == "property") {
      if (ply.elements.empty()) return Error{at + "a property before any element"};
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
      ply.elements.back().properties.push_back(property);
    } else {
      return Error{at + "unknown header keyword '" + keyword + "'"};
    }
  }
  if (!ended) return Error{file + ": the header has no end_header"};
  if (!format) return Error{file + ": the header has no format line"};
  ply.format = *format;
  return ply;
}

}  // namespace

int PlyElement::find(const std::string& property, bool list) const {
  for (size_t k = 0; k < properties.size(); ++k) {
    if (properties[k].name == property && properties[k].is_list == list) {
      return static_cast<int>(k);
    }
  }
  return -1;
}

const PlyElement* PlyFile::element(const std::string& name) const {
  for (const PlyElement& e : elements) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

Expected<PlyFile> readPlyFile(const fs::path& path) {
  const std::string file = path.string();
  Expected<std::string> bytes = readWholeFile(path);
  if (!bytes) return bytes.error();
  if (bytes->empty()) return Error{file + ": empty file"};
  if (bytes->compare(0, 3, "ply") != 0) return Error{file + ": not a PLY file (no 'ply' magic)"};
  size_t pos = 0;
  Expected<PlyFile> ply = readHeader(file, *bytes, &pos);
  if (!ply) return ply;

  // Body, element by element. An element without properties has nothing in the body, however
  // many items it claims.
  PlyBody body(*bytes, pos, ply->format);
  for (PlyElement& element : ply->elements) {
    element.columns.assign(element.properties.size(), {});
    if (element.properties.empty()) continue;
    // Every item takes at least a byte: a count beyond what is left is found out by reading, and
    // never allocated up front.
    const size_t expected = static_cast<size_t>(
        std::min<long long>(element.count, static_cast<long long>(body.left())));
    for (size_t k = 0; k < element.properties.size(); ++k) {
      element.columns[k].values.reserve(expected);
      if (element.properties[k].is_list) {
        element.columns[k].offsets.reserve(expected + 1);
        element.columns[k].offsets.push_back(0);
      }
    }
    for (long long n = 0; n < element.count; ++n) {
      const auto ended_early = [&] {
        std::string what = file + ": the data ended early (or is not a number) in " + element.name +
                           " " + std::to_string(n) + " of " + std::to_string(element.count);
        if (ply->format == PlyFormat::kAscii) {
          what += " (body line " + std::to_string(body.line()) + ")";
        }
        return Error{what};
      };
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        PlyColumn& column = element.columns[k];
        double value = 0.0;
        if (p.is_list) {
          double count = 0.0;
          if (!body.read(p.count_type, &count)) return ended_early();
          // Written so that NaN fails too (a float count can be NaN, and casting it to an
          // integer is undefined behaviour); a fractional count is no count either.
          if (!(count >= 0.0 && count <= kMaxListLength) || count != std::floor(count)) {
            return Error{file + ": " + element.name + " " + std::to_string(n) +
                         ": bad list length " + formatNumber(count)};
          }
          for (int c = 0; c < static_cast<int>(count); ++c) {
            if (!body.read(p.type, &value)) return ended_early();
            column.values.push_back(value);
          }
          column.offsets.push_back(column.values.size());
        } else {
          if (!body.read(p.type, &value)) return ended_early();
          if (!std::isfinite(value)) {
            return Error{file + ": " + element.name + " " + std::to_string(n) + ": property " +
                         p.name + " is not finite"};
          }
          column.values.push_back(value);
        }
      }
    }
  }
  return ply;
}

Expected<PlyPolygons> plyPolygons(const std::string& file, const PlyFile& ply) {
  const PlyElement* vertex = ply.element("vertex");
  const PlyElement* face = ply.element("face");
  if (!vertex) return Error{file + ": no vertex element"};
  const int x = vertex->find("x", false), y = vertex->find("y", false),
            z = vertex->find("z", false);
  if (x < 0 || y < 0 || z < 0) return Error{file + ": the vertex element has no x, y, z"};
  if (!face || face->count == 0) return Error{file + ": no faces (an empty mesh)"};
  int indices = face->find("vertex_indices", true);
  if (indices < 0) indices = face->find("vertex_index", true);
  if (indices < 0) return Error{file + ": the face element has no vertex_indices list"};

  PlyPolygons out;
  const std::vector<double>& xs = vertex->columns[static_cast<size_t>(x)].values;
  const std::vector<double>& ys = vertex->columns[static_cast<size_t>(y)].values;
  const std::vector<double>& zs = vertex->columns[static_cast<size_t>(z)].values;
  out.points.reserve(xs.size());
  for (size_t i = 0; i < xs.size(); ++i) out.points.emplace_back(xs[i], ys[i], zs[i]);
  const PlyColumn& list = face->columns[static_cast<size_t>(indices)];
  const size_t faces = list.offsets.size() - 1;
  out.faces.reserve(faces);
  for (size_t f = 0; f < faces; ++f) {
    std::vector<int> polygon;
    for (size_t i = list.offsets[f]; i < list.offsets[f + 1]; ++i) {
      const double value = list.values[i];
      if (!(value >= 0.0 && value < static_cast<double>(out.points.size())) ||
          value != std::floor(value)) {
        return Error{file + ": face " + std::to_string(f) + ": vertex index " +
                     formatNumber(value) + " out of range (" + std::to_string(out.points.size()) +
                     " vertices)"};
      }
      polygon.push_back(static_cast<int>(value));
    }
    out.faces.push_back(std::move(polygon));
  }
  return out;
}

}  // namespace relume::mesh_file
