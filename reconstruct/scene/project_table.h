#pragma once
// The vocabulary of the project file's field table (project_fields.h): a Codec says how one kind
// of value is read, checked and written; a Field is one member of an object kind (its key, the
// struct member, its codec, whether it is required, the format versions that know it); a Table
// lists an object kind's fields. readObject, writeObject and describeObject are the three walks
// of a table: the reader, the writer (and the unknown-field warnings, in readObject) and the list
// of members (projectFieldInfo). Internal to reconstruct/scene.
#include <algorithm>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/scene/project_fields.h"

namespace relume::project_file {

inline constexpr int kOldestFormatVersion = 1;

// ---- Paths and errors (project_codecs.cpp) ------------------------------------------------

std::string member(const std::string& parent, const char* key);  // "probe" + "path"
std::string element(const std::string& parent, size_t index);    // "lines" + 3
const char* typeName(const Json& value);                         // "a number", "string"...
[[noreturn]] void fail(const std::string& field, const std::string& what);
void range(bool ok, const std::string& field, const std::string& what);  // fail unless ok

// The plain values, each checked ("expected a number, got string"; "integer out of range").
double number(const Json& value, const std::string& field);
float numberFloat(const Json& value, const std::string& field);
int integer(const Json& value, const std::string& field);
std::string string(const Json& value, const std::string& field);

// ---- The table's vocabulary ---------------------------------------------------------------

// What reading a value depends on besides the value itself.
struct Reading {
  int version = kProjectFormatVersion;
  std::filesystem::path folder;
  bool strict_directions = false;
  std::vector<std::string>* warnings = nullptr;
  const Project* project = nullptr;             // the document read so far (its materials)
  PrimitiveKind owner = PrimitiveKind::kFloor;  // the primitive whose support and picks are read
};
// What writing a value depends on.
struct Writing {
  std::filesystem::path folder;  // paths are written relative to it
};

// Adds the members inside a nested object or array (path, version, out).
using Describe = std::function<void(const std::string&, int, std::vector<ProjectFieldInfo>&)>;

// How one kind of value is read (checked, then stored in the member) and written (nullopt:
// the member is left out, as an unset optional is).
template <class V>
struct Codec {
  std::function<void(const Json&, const std::string& path, V&, Reading&)> read;
  std::function<std::optional<Json>(const V&, const std::string& path, const Writing&)> write;
  Describe describe;
};

enum class Need { kOptional, kRequired };

// One member of an object kind. An absent (or null) optional member keeps the value the object
// started with: the defaults of Project, ProbeSource (defaultProjectProbe), RadiometrySettings...
template <class T>
struct Field {
  const char* key = "";
  Need need = Need::kOptional;
  int since = kOldestFormatVersion;  // the format versions whose files have this member
  int until = kProjectFormatVersion;
  // Unset: every object of the kind uses the member. Else only those for which it is true read
  // it (required or not) and write it; for the others it is a known member, ignored.
  std::function<bool(const T&)> applies;
  std::function<void(const Json&, const std::string&, T&, Reading&)> read;
  std::function<std::optional<Json>(const T&, const std::string&, const Writing&)> write;
  Describe describe;

  bool knownIn(int version) const { return since <= version && version <= until; }
  Field when(std::function<bool(const T&)> uses) const {
    Field f = *this;
    f.applies = std::move(uses);
    return f;
  }
  Field versions(int first, int last) const {
    Field f = *this;
    f.since = first;
    f.until = last;
    return f;
  }
};

template <class T>
struct Table {
  std::vector<Field<T>> fields;
  // Checks across members, once they are read (min <= max); may be unset.
  std::function<void(const T&, const std::string& path)> check;
};

// The member `access(object)` (a data member pointer, or a function returning a reference).
template <class T, class Access, class V>
Field<T> fieldOf(const char* key, Access access, Codec<V> codec, Need need = Need::kOptional) {
  Field<T> f;
  f.key = key;
  f.need = need;
  f.read = [access, read = std::move(codec.read)](const Json& v, const std::string& p, T& t,
                                                  Reading& r) {
    read(v, p, std::invoke(access, t), r);
  };
  f.write = [access, write = std::move(codec.write)](const T& t, const std::string& p,
                                                     const Writing& w) {
    return write(std::invoke(access, t), p, w);
  };
  f.describe = std::move(codec.describe);
  return f;
}
template <class T, class V>
Field<T> field(const char* key, V T::*m, Codec<V> codec, Need need = Need::kOptional) {
  return fieldOf<T>(key, m, std::move(codec), need);
}
// A nested object whose members are members of the same struct (an orientation object).
inline constexpr auto kSelf = [](auto& t) -> auto& { return t; };

// The three walks of a table.
template <class T>
void readObject(const Json& value, const std::string& path, const Table<T>& table, T& out,
                Reading& r) {
  if (!value.is_object()) fail(path, std::string("expected an object, got ") + typeName(value));
  if (r.warnings) {
    for (const auto& item : value.items()) {
      const bool known = std::any_of(table.fields.begin(), table.fields.end(), [&](const auto& f) {
        return f.knownIn(r.version) && item.key() == f.key;
      });
      if (!known)
        r.warnings->push_back(member(path, item.key().c_str()) + ": unknown field, ignored");
    }
  }
  for (const Field<T>& f : table.fields) {
    if (!f.knownIn(r.version) || (f.applies && !f.applies(out))) continue;
    const std::string p = member(path, f.key);
    const auto it = value.find(f.key);
    if (it == value.end() || it->is_null()) {
      range(f.need == Need::kOptional, p, "missing (required)");
      continue;
    }
    f.read(*it, p, out, r);
  }
  if (table.check) table.check(out, path);
}

template <class T>
Json writeObject(const T& value, const std::string& path, const Table<T>& table, const Writing& w) {
  Json j = Json::object();
  for (const Field<T>& f : table.fields) {
    if (!f.knownIn(kProjectFormatVersion) || (f.applies && !f.applies(value))) continue;
    if (std::optional<Json> v = f.write(value, member(path, f.key), w)) j[f.key] = std::move(*v);
  }
  return j;
}

template <class T>
void describeObject(const Table<T>& table, const std::string& path, int version,
                    std::vector<ProjectFieldInfo>& out) {
  for (const Field<T>& f : table.fields) {
    if (!f.knownIn(version)) continue;
    const std::string p = member(path, f.key);
    out.push_back({p, f.need == Need::kRequired});
    if (f.describe) f.describe(p, version, out);
  }
}

// ---- Codecs -------------------------------------------------------------------------------

template <class V>
Codec<V> scalar(std::function<V(const Json&, const std::string&, const Reading&)> read,
                std::function<Json(const V&)> write) {
  return {[read](const Json& v, const std::string& p, V& out, Reading& r) { out = read(v, p, r); },
          [write](const V& value, const std::string&, const Writing&) -> std::optional<Json> {
            return write(value);
          },
          {}};
}

// A double, a float and an int; `ok` (when given) checks the value, `what` says what is
// expected. Floats are written in their shortest form.
Codec<double> real(std::function<bool(double)> ok = {}, std::string what = {});
Codec<float> realFloat(std::function<bool(float)> ok = {}, std::string what = {});
Codec<int> whole(std::function<bool(int)> ok = {}, std::string what = {});
Codec<bool> boolean();
Codec<std::string> text();
// A file path: held absolute (resolved against the project's folder), written relative to it.
Codec<std::filesystem::path> filePath();
// A unit direction in the probe frame, renormalised on load; `strict_on_save`: saveProject
// refuses one that is not unit (save -> load must be exact).
Codec<glm::dvec3> direction(bool strict_on_save = false);
// A point of the room in metres, within 100 km of the origin.
Codec<glm::dvec3> roomPoint();
// An sRGB display colour, components in [0, 1].
Codec<glm::vec3> colour();
// A linear diffuse albedo, components in [0, 1].
Codec<glm::vec3> albedo();
// A number > 0 (a scale, a radius); the error shows the value as the file has it ("must be > 0,
// got -1").
Codec<double> positiveReal();
// Three numbers, each > 0 (a box's size in metres).
Codec<glm::dvec3> positiveSize();
// An image position [x, y] in pixels.
Codec<glm::vec2> pixel();

// `unknown <noun> 'x' (expected <expected>)` for a name `parse` does not know.
template <class E>
Codec<E> named(std::optional<E> (*parse)(const std::string&), const char* (*name)(E),
               std::string noun, std::string expected) {
  return scalar<E>(
      [=](const Json& v, const std::string& p, const Reading&) {
        const std::string s = string(v, p);
        const std::optional<E> parsed = parse(s);
        range(parsed.has_value(), p,
              "unknown " + noun + " '" + s + "' (expected " + expected + ")");
        return *parsed;
      },
      [name](const E& x) { return Json(name(x)); });
}

// A nested object, an optional one (absent: unset, and left out when unset) and an array of
// objects (`check` looks at the whole array once read).
template <class T>
Codec<T> object(const Table<T>& table) {
  return {[&table](const Json& v, const std::string& p, T& out, Reading& r) {
            readObject(v, p, table, out, r);
          },
          [&table](const T& value, const std::string& p, const Writing& w) -> std::optional<Json> {
            return writeObject(value, p, table, w);
          },
          [&table](const std::string& p, int version, std::vector<ProjectFieldInfo>& out) {
            describeObject(table, p, version, out);
          }};
}
template <class T>
Codec<std::optional<T>> optionalObject(const Table<T>& table) {
  return {[&table](const Json& v, const std::string& p, std::optional<T>& out, Reading& r) {
            T value{};
            readObject(v, p, table, value, r);
            out = std::move(value);
          },
          [&table](const std::optional<T>& value, const std::string& p,
                   const Writing& w) -> std::optional<Json> {
            if (!value) return std::nullopt;
            return writeObject(*value, p, table, w);
          },
          object(table).describe};
}
template <class T>
Codec<std::vector<T>> arrayOf(
    const Table<T>& table,
    std::type_identity_t<std::function<void(const std::vector<T>&, const std::string&)>> check =
        {}) {
  return {[&table, check](const Json& v, const std::string& p, std::vector<T>& out, Reading& r) {
            if (!v.is_array()) fail(p, std::string("expected an array, got ") + typeName(v));
            std::vector<T> items;
            for (size_t i = 0; i < v.size(); ++i) {
              T item{};
              readObject(v[i], element(p, i), table, item, r);
              items.push_back(std::move(item));
            }
            if (check) check(items, p);
            out = std::move(items);
          },
          [&table](const std::vector<T>& items, const std::string& p,
                   const Writing& w) -> std::optional<Json> {
            Json array = Json::array();
            for (size_t i = 0; i < items.size(); ++i) {
              array.push_back(writeObject(items[i], element(p, i), table, w));
            }
            return array;
          },
          [&table](const std::string& p, int version, std::vector<ProjectFieldInfo>& out) {
            // As docs/project-format.md writes them: lines[i].a, primitives[i].picks[k].dir.
            const bool nested = p.find('[') != std::string::npos;
            describeObject(table, p + (nested ? "[k]" : "[i]"), version, out);
          }};
}

}  // namespace relume::project_file
