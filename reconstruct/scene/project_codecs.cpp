// The field table's values and codecs (project_table.h).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <utility>

#include <glm/geometric.hpp>

#include "reconstruct/base/finite.h"
#include "reconstruct/scene/project_table.h"

namespace relume::project_file {
namespace {

namespace fs = std::filesystem;

// Directions already unit within this are kept bit for bit, so save -> load is exact; others
// are renormalised.
constexpr double kUnitTolerance = 1e-12;
// A pick direction's largest component must be at least this (before renormalising), and a
// component smaller than this times the largest is read as 0: 1e-9 of a radian is far below any
// pick's precision, and well above the denormals (below 2.2e-308) that a damaged file can hold.
constexpr double kMinDirectionComponent = 1e-9;

}  // namespace

std::string member(const std::string& parent, const char* key) {
  return parent.empty() ? std::string(key) : parent + "." + key;
}
std::string element(const std::string& parent, size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}
const char* typeName(const Json& value) {
  return value.is_number() ? "a number" : value.type_name();
}
[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw FieldError{field, what};
}
void range(bool ok, const std::string& field, const std::string& what) {
  if (!ok) fail(field, what);
}

double number(const Json& value, const std::string& field) {
  if (!value.is_number()) fail(field, std::string("expected a number, got ") + typeName(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) fail(field, "expected a finite number");
  return x;
}
float numberFloat(const Json& value, const std::string& field) {
  const double x = number(value, field);
  if (std::abs(x) > std::numeric_limits<float>::max()) fail(field, "number out of range");
  return static_cast<float>(x);
}
int integer(const Json& value, const std::string& field) {
  if (!value.is_number_integer()) {
    fail(field, std::string("expected an integer, got ") + typeName(value));
  }
  if (value.is_number_unsigned()
          ? value.get<std::uint64_t>() > std::uint64_t{INT32_MAX}
          : (value.get<std::int64_t>() < INT32_MIN || value.get<std::int64_t>() > INT32_MAX)) {
    fail(field, "integer out of range");
  }
  return static_cast<int>(value.get<std::int64_t>());
}
std::string string(const Json& value, const std::string& field) {
  if (!value.is_string()) fail(field, std::string("expected a string, got ") + typeName(value));
  return value.get<std::string>();
}
namespace {

// An array of `n` numbers, or an error naming the field.
void expectNumbers(const Json& value, size_t n, const std::string& field) {
  if (!value.is_array() || value.size() != n ||
      !std::all_of(value.begin(), value.end(), [](const Json& x) { return x.is_number(); })) {
    fail(field, "expected an array of " + std::to_string(n) + " numbers");
  }
}
glm::dvec3 readDirection(const Json& value, const std::string& field) {
  expectNumbers(value, 3, field);
  glm::dvec3 d(number(value[0], field), number(value[1], field), number(value[2], field));
  // The largest component first: a length computed from squares overflows at 1e155 and
  // underflows at 1e-155, and a direction must survive neither.
  const double largest = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
  if (!std::isfinite(largest)) fail(field, "direction too large");
  if (largest == 0.0) fail(field, "zero direction");
  if (largest < kMinDirectionComponent) {
    fail(field, "nearly zero direction (largest component " + Json(largest).dump() +
                    "): a pick is a unit vector from the probe centre");
  }
  // Components that are denormal next to the others are zero: they carry no direction and
  // would only slow and destabilise the solve.
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < kMinDirectionComponent * largest) d[k] = 0.0;
  }
  const double length = glm::length(d);
  if (std::abs(length - 1.0) <= kUnitTolerance) return d;  // also false for an overflow
  const glm::dvec3 scaled = d / largest;  // in [-1, 1]: its length neither over- nor underflows
  return scaled / glm::length(scaled);
}

// A float as the double with the float's shortest decimal form (17.3f is written "17.3", not
// "17.299999237060547"); narrowing it back gives the same float, so the round trip stays exact.
double shortest(float x) {
  if (!std::isfinite(x)) return x;
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text - 1, x).ptr;
  *end = '\0';
  return std::strtod(text, nullptr);
}
Json vec3(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }

// `path` relative to `folder` when it can be, as a generic string.
std::string relativeTo(const fs::path& path, const fs::path& folder) {
  const fs::path absolute = fs::absolute(path).lexically_normal();
  const fs::path relative = absolute.lexically_relative(folder);
  return relative.empty() ? absolute.generic_string() : relative.generic_string();
}

}  // namespace

namespace {

// A number read by `get` (number, numberFloat, integer), checked by `ok` when given.
template <class V>
Codec<V> checked(V (*get)(const Json&, const std::string&), Json (*put)(const V&),
                 std::function<bool(V)> ok, std::string what) {
  return scalar<V>(
      [get, ok, what](const Json& v, const std::string& p, const Reading&) {
        const V x = get(v, p);
        range(!ok || ok(x), p, what);
        return x;
      },
      put);
}
template <class V>
Json plain(const V& x) {
  return Json(x);
}
Json shortestOf(const float& x) { return Json(shortest(x)); }

}  // namespace

Codec<double> real(std::function<bool(double)> ok, std::string what) {
  return checked<double>(number, plain<double>, std::move(ok), std::move(what));
}
Codec<float> realFloat(std::function<bool(float)> ok, std::string what) {
  return checked<float>(numberFloat, shortestOf, std::move(ok), std::move(what));
}
Codec<int> whole(std::function<bool(int)> ok, std::string what) {
  return checked<int>(integer, plain<int>, std::move(ok), std::move(what));
}
Codec<bool> boolean() {
  return scalar<bool>(
      [](const Json& v, const std::string& p, const Reading&) {
        if (!v.is_boolean()) fail(p, std::string("expected true or false, got ") + typeName(v));
        return v.get<bool>();
      },
      [](const bool& x) { return Json(x); });
}
Codec<std::string> text() {
  return scalar<std::string>(
      [](const Json& v, const std::string& p, const Reading&) { return string(v, p); },
      [](const std::string& x) { return Json(x); });
}

Codec<fs::path> filePath() {
  return {[](const Json& v, const std::string& p, fs::path& out, Reading& r) {
            const fs::path stored(string(v, p));
            range(!stored.empty(), p, "empty path");
            out = (stored.is_absolute() ? stored : r.folder / stored).lexically_normal();
          },
          [](const fs::path& path, const std::string& p, const Writing& w) -> std::optional<Json> {
            range(!path.empty(), p, "empty path");
            return relativeTo(path, w.folder);
          },
          {}};
}

Codec<glm::dvec3> direction(bool strict_on_save) {
  return {[strict_on_save](const Json& v, const std::string& p, glm::dvec3& out, Reading& r) {
            out = readDirection(v, p);
            if (strict_on_save && r.strict_directions) {
              const double length = glm::length(
                  glm::dvec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()));
              range(std::abs(length - 1.0) <= kUnitTolerance, p,
                    "not a unit direction (length " + Json(length).dump() + ")");
            }
          },
          [](const glm::dvec3& d, const std::string&, const Writing&) -> std::optional<Json> {
            return vec3(d);
          },
          {}};
}

// The bound of the mesh's own points (mesh_import.cpp).
Codec<glm::dvec3> roomPoint() {
  return scalar<glm::dvec3>(
      [](const Json& v, const std::string& p, const Reading&) {
        expectNumbers(v, 3, p);
        const glm::dvec3 x(number(v[0], p), number(v[1], p), number(v[2], p));
        for (int k = 0; k < 3; ++k) {
          range(std::abs(x[k]) <= kMaxRoomCoordinateMetres, p,
                "more than 100 km from the origin: not a room in metres");
        }
        return x;
      },
      [](const glm::dvec3& x) { return vec3(x); });
}

namespace {

// Three components in [0, 1] (a colour or an albedo); `what` says which.
Codec<glm::vec3> unitComponents(std::function<std::string(const Json&)> what) {
  return scalar<glm::vec3>(
      [what](const Json& v, const std::string& p, const Reading&) {
        expectNumbers(v, 3, p);
        glm::vec3 c;
        for (int k = 0; k < 3; ++k) {
          c[k] = numberFloat(v[k], p);
          if (!(c[k] >= 0.0f && c[k] <= 1.0f)) fail(p, what(v));
        }
        return c;
      },
      [](const glm::vec3& c) {
        return Json::array({shortest(c.r), shortest(c.g), shortest(c.b)});
      });
}

}  // namespace

Codec<glm::vec3> colour() {
  return unitComponents([](const Json&) { return "expected sRGB components in [0, 1]"; });
}
Codec<glm::vec3> albedo() {
  return unitComponents(
      [](const Json& v) { return "expected linear albedo components in [0, 1], got " + v.dump(); });
}

Codec<double> positiveReal() {
  return scalar<double>(
      [](const Json& v, const std::string& p, const Reading&) {
        const double x = number(v, p);
        if (!(x > 0.0)) fail(p, "must be > 0, got " + v.dump());
        return x;
      },
      [](const double& x) { return Json(x); });
}

Codec<glm::dvec3> positiveSize() {
  return scalar<glm::dvec3>(
      [](const Json& v, const std::string& p, const Reading&) {
        expectNumbers(v, 3, p);
        const glm::dvec3 size(number(v[0], p), number(v[1], p), number(v[2], p));
        if (!(size.x > 0.0 && size.y > 0.0 && size.z > 0.0)) {
          fail(p, "must be > 0 in each axis, got " + v.dump());
        }
        return size;
      },
      [](const glm::dvec3& size) { return vec3(size); });
}

Codec<glm::vec2> pixel() {
  return scalar<glm::vec2>(
      [](const Json& v, const std::string& p, const Reading&) {
        if (!v.is_array() || v.size() != 2) fail(p, "expected an array of 2 numbers");
        return glm::vec2(numberFloat(v[0], p), numberFloat(v[1], p));
      },
      [](const glm::vec2& x) {
        return Json::array({shortest(x.x), shortest(x.y)});
      });
}

}  // namespace relume::project_file
