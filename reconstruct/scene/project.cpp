#include "reconstruct/scene/project.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "reconstruct/base/file_io.h"
#include "reconstruct/base/finite.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
// ordered_json keeps the members in the order written, so a saved file reads top to bottom in
// the order of docs/project-format.md and `primitives` keeps the order it was given in.
using Json = nlohmann::ordered_json;

// A field that is wrong: its JSON path ("lines[3].a") and what is wrong. Thrown inside the
// reader only and turned into an Error naming the file at loadProject()'s boundary.
struct FieldError {
  std::string field;
  std::string what;
};

// Directions already unit within this are kept bit for bit, so save -> load is exact; others
// are renormalised.
constexpr double kUnitTolerance = 1e-12;
// A pick direction's largest component must be at least this (before renormalising), and a
// component smaller than this times the largest is read as 0: 1e-9 of a radian is far below any
// pick's precision, and well above the denormals (below 2.2e-308) that a damaged file can hold.
constexpr double kMinDirectionComponent = 1e-9;

std::string member(const std::string& parent, const char* key) {
  return parent.empty() ? std::string(key) : parent + "." + key;
}
std::string element(const std::string& parent, size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

const char* typeName(const Json& value) {
  return value.is_number() ? "a number" : value.type_name();
}

// Reads one project document; collects warnings for fields it does not know.
class Reader {
 public:
  explicit Reader(std::vector<std::string>* warnings) : warnings_(warnings) {}

  const Json& object(const Json& value, const std::string& field,
                     std::initializer_list<const char*> known) {
    if (!value.is_object()) fail(field, std::string("expected an object, got ") + typeName(value));
    for (const auto& item : value.items()) {
      const std::string& key = item.key();
      const bool is_known =
          std::any_of(known.begin(), known.end(), [&](const char* k) { return key == k; });
      if (!is_known && warnings_) {
        warnings_->push_back(member(field, key.c_str()) + ": unknown field, ignored");
      }
    }
    return value;
  }

  // The member `key`, or nullptr when absent (or null, for optional members).
  static const Json* optional(const Json& object, const char* key) {
    const auto it = object.find(key);
    if (it == object.end() || it->is_null()) return nullptr;
    return &*it;
  }
  static const Json& required(const Json& object, const std::string& parent, const char* key) {
    const Json* value = optional(object, key);
    if (!value) fail(member(parent, key), "missing (required)");
    return *value;
  }

  static double number(const Json& value, const std::string& field) {
    if (!value.is_number()) fail(field, std::string("expected a number, got ") + typeName(value));
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(field, "expected a finite number");
    return x;
  }
  static float numberFloat(const Json& value, const std::string& field) {
    const double x = number(value, field);
    if (std::abs(x) > std::numeric_limits<float>::max()) fail(field, "number out of range");
    return static_cast<float>(x);
  }
  static int integer(const Json& value, const std::string& field) {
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
  static bool boolean(const Json& value, const std::string& field) {
    if (!value.is_boolean())
      fail(field, std::string("expected true or false, got ") + typeName(value));
    return value.get<bool>();
  }
  static std::string string(const Json& value, const std::string& field) {
    if (!value.is_string()) fail(field, std::string("expected a string, got ") + typeName(value));
    return value.get<std::string>();
  }
  static glm::dvec3 direction(const Json& value, const std::string& field) {
    if (!value.is_array() || value.size() != 3 ||
        !std::all_of(value.begin(), value.end(), [](const Json& x) { return x.is_number(); })) {
      fail(field, "expected an array of 3 numbers");
    }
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
  static void range(bool ok, const std::string& field, const std::string& what) {
    if (!ok) fail(field, what);
  }

  [[noreturn]] static void fail(const std::string& field, const std::string& what) {
    throw FieldError{field, what};
  }

  Project read(const Json& root, const fs::path& folder) {
    Project project;
    object(root, "",
           {"format_version", "probe", "lines", "scale", "view", "materials", "primitives",
            "room_mesh", "radiometry"});
    // The version first: a file from the future may have fields this build cannot read.
    const int version = integer(required(root, "", "format_version"), "format_version");
    if (version > kProjectFormatVersion) {
      fail("format_version", "format_version " + std::to_string(version) +
                                 " is newer than this Relume understands (" +
                                 std::to_string(kProjectFormatVersion) + ")");
    }
    range(version >= 1, "format_version", "expected 1 or more, got " + std::to_string(version));
    project.format_version = version;

    project.probe = readProbe(required(root, "", "probe"), folder);
    if (const Json* lines = optional(root, "lines")) project.lines = readLines(*lines);
    if (const Json* scale = optional(root, "scale")) project.scale = readScale(*scale);
    if (const Json* view = optional(root, "view")) project.view = readView(*view);
    // Materials before primitives: a primitive's material indexes them. A file without the
    // member (written before it existed) gets the default groups.
    if (const Json* materials = optional(root, "materials")) {
      project.materials = readMaterials(*materials);
    }
    if (const Json* primitives = optional(root, "primitives")) {
      project.primitives = readPrimitives(*primitives, project.materials.size());
    }
    if (const Json* mesh = optional(root, "room_mesh"))
      project.room_mesh = readRoomMesh(*mesh, folder);
    if (const Json* radiometry = optional(root, "radiometry")) {
      project.radiometry = readRadiometry(*radiometry);
    }
    return project;
  }

  // Strict mode is for saveProject's check: a pick direction that load would renormalise is
  // refused, so that save -> load stays exact.
  void setStrictDirections(bool strict) { strict_directions_ = strict; }

 private:
  ProbeSource readProbe(const Json& value, const fs::path& folder) {
    const std::string f = "probe";
    object(value, f,
           {"path", "mapping", "circle", "camera_fov_y_deg", "blind_spot_deg", "orientation",
            "latlong_width"});
    // Format 1: the mapping is given, a missing circle is the inscribed disc (nothing is
    // detected), the lat-long width defaults to 2048.
    ProbeSource probe = defaultProjectProbe();
    const std::string path = string(required(value, f, "path"), "probe.path");
    range(!path.empty(), "probe.path", "empty path");
    const fs::path stored(path);
    probe.path = (stored.is_absolute() ? stored : folder / stored).lexically_normal();

    const std::string mapping = string(required(value, f, "mapping"), "probe.mapping");
    const std::optional<ProbeMapping> parsed = parseMapping(mapping);
    range(parsed.has_value(), "probe.mapping",
          "unknown mapping '" + mapping +
              "' (expected equirect, mirrorball, mirrorball-perspective, angular or cubecross)");
    probe.mapping = *parsed;

    if (const Json* circle = optional(value, "circle")) {
      object(*circle, "probe.circle", {"centre", "radius"});
      const Json& centre = required(*circle, "probe.circle", "centre");
      if (!centre.is_array() || centre.size() != 2) {
        fail("probe.circle.centre", "expected an array of 2 numbers");
      }
      BallCircle c;
      c.centre = {numberFloat(centre[0], "probe.circle.centre"),
                  numberFloat(centre[1], "probe.circle.centre")};
      c.radius = numberFloat(required(*circle, "probe.circle", "radius"), "probe.circle.radius");
      range(c.radius > 0.0f, "probe.circle.radius", "expected a positive radius");
      probe.circle = c;
    }
    if (const Json* fov = optional(value, "camera_fov_y_deg")) {
      probe.camera_fov_y_deg = numberFloat(*fov, "probe.camera_fov_y_deg");
      range(probe.camera_fov_y_deg > 0.0f && probe.camera_fov_y_deg < 180.0f,
            "probe.camera_fov_y_deg", "expected degrees in (0, 180)");
    }
    if (const Json* blind = optional(value, "blind_spot_deg")) {
      probe.blind_spot_deg = numberFloat(*blind, "probe.blind_spot_deg");
      range(probe.blind_spot_deg >= 0.0f && probe.blind_spot_deg < 180.0f, "probe.blind_spot_deg",
            "expected degrees in [0, 180)");
    }
    if (const Json* orientation = optional(value, "orientation")) {
      const std::string o = "probe.orientation";
      object(*orientation, o, {"yaw_deg", "pitch_deg", "roll_deg"});
      if (const Json* x = optional(*orientation, "yaw_deg")) {
        probe.yaw_deg = numberFloat(*x, member(o, "yaw_deg"));
      }
      if (const Json* x = optional(*orientation, "pitch_deg")) {
        probe.pitch_deg = numberFloat(*x, member(o, "pitch_deg"));
      }
      if (const Json* x = optional(*orientation, "roll_deg")) {
        probe.roll_deg = numberFloat(*x, member(o, "roll_deg"));
      }
    }
    if (const Json* width = optional(value, "latlong_width")) {
      probe.latlong_width = integer(*width, "probe.latlong_width");
      range(probe.latlong_width >= 1 && probe.latlong_width <= kMaxLatLongWidth,
            "probe.latlong_width",
            "expected a width in [1, " + std::to_string(kMaxLatLongWidth) + "]");
    }
    return probe;
  }

  ProjectRoomMesh readRoomMesh(const Json& value, const fs::path& folder) {
    const std::string f = "room_mesh";
    object(value, f,
           {"path", "metres_per_unit", "flip_faces", "probe_centre", "probe_yaw_deg",
            "probe_pitch_deg", "probe_roll_deg"});
    ProjectRoomMesh mesh;
    const std::string path = string(required(value, f, "path"), "room_mesh.path");
    range(!path.empty(), "room_mesh.path", "empty path");
    const fs::path stored(path);
    mesh.path = (stored.is_absolute() ? stored : folder / stored).lexically_normal();
    if (const Json* x = optional(value, "metres_per_unit")) {
      mesh.metres_per_unit = number(*x, "room_mesh.metres_per_unit");
      range(mesh.metres_per_unit > 0.0, "room_mesh.metres_per_unit", "must be > 0");
    }
    if (const Json* x = optional(value, "flip_faces")) {
      mesh.flip_faces = boolean(*x, "room_mesh.flip_faces");
    }
    if (const Json* x = optional(value, "probe_centre")) {
      const std::string c = "room_mesh.probe_centre";
      if (!x->is_array() || x->size() != 3 ||
          !std::all_of(x->begin(), x->end(), [](const Json& e) { return e.is_number(); })) {
        fail(c, "expected an array of 3 numbers");
      }
      mesh.probe_centre_m = {number((*x)[0], c), number((*x)[1], c), number((*x)[2], c)};
      // As for the mesh's own points (mesh_import.cpp): a room in metres is within 100 km.
      for (int k = 0; k < 3; ++k) {
        range(std::abs(mesh.probe_centre_m[k]) <= kMaxRoomCoordinateMetres, c,
              "more than 100 km from the origin: not a room in metres");
      }
    }
    if (const Json* x = optional(value, "probe_yaw_deg")) {
      mesh.probe_yaw_deg = number(*x, "room_mesh.probe_yaw_deg");
    }
    if (const Json* x = optional(value, "probe_pitch_deg")) {
      mesh.probe_pitch_deg = number(*x, "room_mesh.probe_pitch_deg");
    }
    if (const Json* x = optional(value, "probe_roll_deg")) {
      mesh.probe_roll_deg = number(*x, "room_mesh.probe_roll_deg");
    }
    return mesh;
  }

  RadiometrySettings readRadiometry(const Json& value) {
    const std::string f = "radiometry";
    object(value, f,
           {"patch_area_m2", "min_patch_area_m2", "rays_per_patch", "max_iterations", "light_count",
            "light_flux_fraction", "volume_resolution", "volume_rays"});
    RadiometrySettings s;
    const auto real = [&](const char* key, double* out) {
      if (const Json* x = optional(value, key)) *out = number(*x, member(f, key));
    };
    const auto whole = [&](const char* key, int* out) {
      if (const Json* x = optional(value, key)) *out = integer(*x, member(f, key));
    };
    real("patch_area_m2", &s.patch_area_m2);
    real("min_patch_area_m2", &s.min_patch_area_m2);
    whole("rays_per_patch", &s.rays_per_patch);
    whole("max_iterations", &s.max_iterations);
    whole("light_count", &s.light_count);
    real("light_flux_fraction", &s.light_flux_fraction);
    whole("volume_resolution", &s.volume_resolution);
    whole("volume_rays", &s.volume_rays);
    range(s.patch_area_m2 > 0.0, member(f, "patch_area_m2"), "must be > 0");
    range(s.min_patch_area_m2 > 0.0, member(f, "min_patch_area_m2"), "must be > 0");
    range(s.min_patch_area_m2 <= s.patch_area_m2, member(f, "min_patch_area_m2"),
          "must be <= patch_area_m2");
    range(s.rays_per_patch >= 1, member(f, "rays_per_patch"), "must be >= 1");
    range(s.max_iterations >= 1, member(f, "max_iterations"), "must be >= 1");
    range(s.light_count >= 0, member(f, "light_count"), "must be >= 0");
    range(s.light_flux_fraction > 0.0 && s.light_flux_fraction <= 1.0,
          member(f, "light_flux_fraction"), "must be in (0, 1]");
    range(s.volume_resolution >= 2, member(f, "volume_resolution"), "must be >= 2");
    range(s.volume_rays >= 16, member(f, "volume_rays"), "must be >= 16");
    return s;
  }

  std::vector<ModelLine> readLines(const Json& value) {
    if (!value.is_array()) fail("lines", std::string("expected an array, got ") + typeName(value));
    std::vector<ModelLine> lines;
    std::set<int> ids;
    for (size_t i = 0; i < value.size(); ++i) {
      const std::string f = element("lines", i);
      object(value[i], f, {"id", "axis", "a", "b"});
      ModelLine line;
      line.id = integer(required(value[i], f, "id"), member(f, "id"));
      range(ids.insert(line.id).second, member(f, "id"), "duplicate id " + std::to_string(line.id));
      const std::string axis = string(required(value[i], f, "axis"), member(f, "axis"));
      if (axis == "X") {
        line.axis = Axis::kX;
      } else if (axis == "Y") {
        line.axis = Axis::kY;
      } else if (axis == "Z") {
        line.axis = Axis::kZ;
      } else {
        fail(member(f, "axis"), "unknown axis '" + axis + "' (expected X, Y or Z)");
      }
      line.a = direction(required(value[i], f, "a"), member(f, "a"));
      line.b = direction(required(value[i], f, "b"), member(f, "b"));
      lines.push_back(line);
    }
    return lines;
  }

  KnownDistance readScale(const Json& value) {
    object(value, "scale", {"kind", "metres", "a", "b"});
    KnownDistance scale;
    const std::string kind = string(required(value, "scale", "kind"), "scale.kind");
    const std::optional<ScaleKind> parsed = parseScaleKind(kind);
    range(parsed.has_value(), "scale.kind",
          "unknown kind '" + kind + "' (expected probe_height, floor_to_ceiling or two_points)");
    scale.kind = *parsed;
    scale.metres = number(required(value, "scale", "metres"), "scale.metres");
    range(scale.metres > 0.0, "scale.metres", "expected a positive distance");
    if (scale.kind == ScaleKind::kTwoPoints) {
      scale.pick_a = direction(required(value, "scale", "a"), "scale.a");
      scale.pick_b = direction(required(value, "scale", "b"), "scale.b");
    }
    return scale;
  }

  ProjectView readView(const Json& value) {
    object(value, "view", {"camera", "tone"});
    ProjectView view;
    if (const Json* camera = optional(value, "camera")) {
      const std::string c = "view.camera";
      object(*camera, c, {"yaw_deg", "pitch_deg", "fov_y_deg"});
      if (const Json* x = optional(*camera, "yaw_deg")) {
        view.camera.yaw_deg = numberFloat(*x, member(c, "yaw_deg"));
      }
      if (const Json* x = optional(*camera, "pitch_deg")) {
        view.camera.pitch_deg = numberFloat(*x, member(c, "pitch_deg"));
      }
      if (const Json* x = optional(*camera, "fov_y_deg")) {
        view.camera.fov_y_deg = numberFloat(*x, member(c, "fov_y_deg"));
        range(view.camera.fov_y_deg > 0.0f && view.camera.fov_y_deg < 180.0f,
              member(c, "fov_y_deg"), "expected degrees in (0, 180)");
      }
    }
    if (const Json* tone = optional(value, "tone")) {
      const std::string t = "view.tone";
      object(*tone, t, {"exposure_stops", "srgb", "gamma"});
      if (const Json* x = optional(*tone, "exposure_stops")) {
        view.tone.exposure_stops = numberFloat(*x, member(t, "exposure_stops"));
      }
      if (const Json* x = optional(*tone, "srgb")) view.tone.srgb = boolean(*x, member(t, "srgb"));
      if (const Json* x = optional(*tone, "gamma")) {
        view.tone.gamma = numberFloat(*x, member(t, "gamma"));
        range(view.tone.gamma > 0.0f, member(t, "gamma"), "expected a positive gamma");
      }
    }
    return view;
  }

  std::vector<MaterialGroup> readMaterials(const Json& value) {
    if (!value.is_array()) {
      fail("materials", std::string("expected an array, got ") + typeName(value));
    }
    std::vector<MaterialGroup> materials;
    for (size_t i = 0; i < value.size(); ++i) {
      const std::string f = element("materials", i);
      object(value[i], f, {"name", "colour"});
      MaterialGroup group;
      group.name = string(required(value[i], f, "name"), member(f, "name"));
      if (const Json* colour = optional(value[i], "colour")) {
        const std::string c = member(f, "colour");
        if (!colour->is_array() || colour->size() != 3 ||
            !std::all_of(colour->begin(), colour->end(),
                         [](const Json& x) { return x.is_number(); })) {
          fail(c, "expected an array of 3 numbers");
        }
        for (int k = 0; k < 3; ++k) {
          group.display_colour[k] = numberFloat((*colour)[k], c);
          range(group.display_colour[k] >= 0.0f && group.display_colour[k] <= 1.0f, c,
                "expected sRGB components in [0, 1]");
        }
      }
      materials.push_back(group);
    }
    return materials;
  }

  std::vector<Primitive> readPrimitives(const Json& value, size_t material_count) {
    if (!value.is_array()) {
      fail("primitives", std::string("expected an array, got ") + typeName(value));
    }
    std::vector<Primitive> primitives;
    for (size_t i = 0; i < value.size(); ++i) {
      primitives.push_back(readPrimitive(value[i], element("primitives", i), material_count));
    }
    checkReferences(primitives);
    return primitives;
  }

  Primitive readPrimitive(const Json& value, const std::string& f, size_t material_count) {
    object(value, f, {"id", "kind", "name", "material", "axis", "support", "snaps", "picks"});
    Primitive p;
    p.id = integer(required(value, f, "id"), member(f, "id"));
    const std::string kind = string(required(value, f, "kind"), member(f, "kind"));
    const std::optional<PrimitiveKind> parsed = parsePrimitiveKind(kind);
    range(parsed.has_value(), member(f, "kind"),
          "unknown kind '" + kind + "' (expected floor, ceiling, wall, rectangle or box)");
    p.kind = *parsed;
    if (const Json* name = optional(value, "name")) p.name = string(*name, member(f, "name"));
    if (const Json* material = optional(value, "material")) {
      p.material = integer(*material, member(f, "material"));
      range(p.material >= 0 && static_cast<size_t>(p.material) < material_count,
            member(f, "material"),
            material_count == 0
                ? "no material groups to index (materials is empty)"
                : "expected an index into materials (0.." + std::to_string(material_count - 1) +
                      "), got " + std::to_string(p.material));
    }

    if (p.kind == PrimitiveKind::kWall) {
      const std::string axis = string(required(value, f, "axis"), member(f, "axis"));
      if (axis == "X") {
        p.wall_axis = Axis::kX;
      } else if (axis == "Y") {
        p.wall_axis = Axis::kY;
      } else {
        fail(member(f, "axis"),
             "unknown wall axis '" + axis + "' (expected X for x = d or Y for y = d)");
      }
    }
    if (p.kind == PrimitiveKind::kRectangle || p.kind == PrimitiveKind::kBox) {
      p.support = readSupport(required(value, f, "support"), member(f, "support"), p.kind);
    }
    if (p.kind == PrimitiveKind::kBox) {
      if (const Json* snaps = optional(value, "snaps")) {
        const std::string s = member(f, "snaps");
        if (!snaps->is_array()) fail(s, std::string("expected an array, got ") + typeName(*snaps));
        for (size_t k = 0; k < snaps->size(); ++k) {
          const std::string sk = element(s, k);
          object((*snaps)[k], sk, {"wall"});
          p.snaps.push_back({integer(required((*snaps)[k], sk, "wall"), member(sk, "wall"))});
        }
      }
    }

    if (const Json* picks = optional(value, "picks")) {
      const std::string pf = member(f, "picks");
      if (!picks->is_array()) fail(pf, std::string("expected an array, got ") + typeName(*picks));
      for (size_t k = 0; k < picks->size(); ++k) {
        p.picks.push_back(readPick((*picks)[k], element(pf, k), p.kind));
      }
    }
    return p;
  }

  SupportRef readSupport(const Json& value, const std::string& f, PrimitiveKind owner) {
    object(value, f, {"kind", "id"});
    SupportRef support;
    const std::string kind = string(required(value, f, "kind"), member(f, "kind"));
    const std::optional<SupportRef::Kind> parsed = parseSupportKind(kind);
    range(parsed.has_value(), member(f, "kind"),
          "unknown support '" + kind + "' (expected floor, ceiling, wall or box_top)");
    support.kind = *parsed;
    if (owner == PrimitiveKind::kBox) {
      range(support.kind == SupportRef::Kind::kFloor || support.kind == SupportRef::Kind::kBoxTop,
            member(f, "kind"), "a box rests on the floor or on a box_top, not on a " + kind);
    }
    if (support.kind == SupportRef::Kind::kWall || support.kind == SupportRef::Kind::kBoxTop) {
      support.primitive_id = integer(required(value, f, "id"), member(f, "id"));
    }
    return support;
  }

  PrimitivePick readPick(const Json& value, const std::string& f, PrimitiveKind owner) {
    object(value, f, {"role", "corner", "dir"});
    PrimitivePick pick;
    const std::string role = string(required(value, f, "role"), member(f, "role"));
    const std::optional<PickRole> parsed = parsePickRole(role);
    range(parsed.has_value(), member(f, "role"),
          "unknown role '" + role + "' (expected floor_edge, ceiling_edge, corner or top)");
    pick.role = *parsed;
    // Which roles make sense on which primitive (room_model.h). The floor and the ceiling take
    // any: the solve does not use their own picks (it warns), and a file keeps them.
    bool allowed = false;
    switch (owner) {
      case PrimitiveKind::kFloor:
      case PrimitiveKind::kCeiling:
        allowed = true;
        break;
      case PrimitiveKind::kRectangle:
        allowed = pick.role == PickRole::kCorner;
        break;
      case PrimitiveKind::kWall:
        allowed = pick.role == PickRole::kFloorEdge || pick.role == PickRole::kCeilingEdge;
        break;
      case PrimitiveKind::kBox:
        allowed = pick.role == PickRole::kCorner || pick.role == PickRole::kTop;
        break;
    }
    range(allowed, member(f, "role"),
          "a " + std::string(primitiveKindName(owner)) + " has no '" + role + "' picks");
    if (pick.role == PickRole::kCorner || pick.role == PickRole::kTop) {
      const Json& corner = required(value, f, "corner");
      const std::string c = member(f, "corner");
      if (!corner.is_number_integer() || corner.get<std::int64_t>() < 0 ||
          corner.get<std::int64_t>() > 3) {
        fail(c, "expected an integer 0..3, got " + corner.dump());
      }
      pick.corner = corner.get<int>();
    }
    const std::string d = member(f, "dir");
    const Json& dir = required(value, f, "dir");
    pick.dir = direction(dir, d);
    if (strict_directions_) {
      const double length =
          glm::length(glm::dvec3(dir[0].get<double>(), dir[1].get<double>(), dir[2].get<double>()));
      range(std::abs(length - 1.0) <= kUnitTolerance, d,
            "not a unit direction (length " + Json(length).dump() + ")");
    }
    return pick;
  }

  // Ids unique; supports and snaps name existing primitives of the right kind; no box stacked
  // on itself, directly or through others; at most one snap per wall axis.
  static void checkReferences(const std::vector<Primitive>& primitives) {
    std::map<int, size_t> index_of;
    int floors = 0, ceilings = 0;
    for (size_t i = 0; i < primitives.size(); ++i) {
      const Primitive& p = primitives[i];
      const std::string f = element("primitives", i);
      range(index_of.emplace(p.id, i).second, member(f, "id"),
            "duplicate id " + std::to_string(p.id));
      floors += p.kind == PrimitiveKind::kFloor;
      ceilings += p.kind == PrimitiveKind::kCeiling;
      range(floors <= 1 && ceilings <= 1, member(f, "kind"),
            std::string("a second ") + primitiveKindName(p.kind) + " (a room has one)");
    }
    const auto kindOf = [&](int id) -> const Primitive* {
      const auto it = index_of.find(id);
      return it == index_of.end() ? nullptr : &primitives[it->second];
    };
    const auto expectKind = [&](const std::string& field, int id, PrimitiveKind kind) {
      const Primitive* target = kindOf(id);
      range(target != nullptr, field, "no primitive with id " + std::to_string(id));
      range(target->kind == kind, field,
            "primitive " + std::to_string(id) + " is a " + primitiveKindName(target->kind) +
                ", expected a " + primitiveKindName(kind));
    };
    for (size_t i = 0; i < primitives.size(); ++i) {
      const Primitive& p = primitives[i];
      const std::string f = element("primitives", i);
      if (p.kind == PrimitiveKind::kRectangle || p.kind == PrimitiveKind::kBox) {
        const std::string s = member(f, "support");
        switch (p.support.kind) {
          case SupportRef::Kind::kWall:
            expectKind(member(s, "id"), p.support.primitive_id, PrimitiveKind::kWall);
            break;
          case SupportRef::Kind::kBoxTop:
            range(p.support.primitive_id != p.id, member(s, "id"), "a box cannot rest on itself");
            expectKind(member(s, "id"), p.support.primitive_id, PrimitiveKind::kBox);
            break;
          case SupportRef::Kind::kCeiling:
            range(ceilings == 1, member(s, "kind"), "the project has no ceiling");
            break;
          case SupportRef::Kind::kFloor:
            break;
        }
      }
      bool snapped[2] = {false, false};
      for (size_t k = 0; k < p.snaps.size(); ++k) {
        const std::string sk = member(element(member(f, "snaps"), k), "wall");
        expectKind(sk, p.snaps[k].wall_id, PrimitiveKind::kWall);
        const int axis = static_cast<int>(kindOf(p.snaps[k].wall_id)->wall_axis);
        range(!snapped[axis], sk,
              std::string("a second snap on a wall of axis ") + axisName(static_cast<Axis>(axis)) +
                  " (at most one per axis)");
        snapped[axis] = true;
      }
    }
    // Stacks end on the floor: following box_top supports from any box reaches a box on the
    // floor within as many steps as there are boxes.
    for (size_t i = 0; i < primitives.size(); ++i) {
      const Primitive* p = &primitives[i];
      if (p->kind != PrimitiveKind::kBox) continue;
      for (size_t steps = 0; p->support.kind == SupportRef::Kind::kBoxTop; ++steps) {
        range(steps <= primitives.size(), member(element("primitives", i), "support"),
              "boxes stacked in a cycle");
        p = kindOf(p->support.primitive_id);
      }
    }
  }

  std::vector<std::string>* warnings_;
  bool strict_directions_ = false;
};

// 1-based line and column of a 0-based byte offset into `text`.
std::pair<size_t, size_t> lineAndColumn(const std::string& text, size_t offset) {
  offset = std::min(offset, text.size());
  const size_t line =
      1 + static_cast<size_t>(std::count(text.begin(), text.begin() + offset, '\n'));
  const size_t last_newline = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
  const size_t column = last_newline == std::string::npos ? offset + 1 : offset - last_newline;
  return {line, column};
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

// Only the members a kind uses are written (axis for walls, support for rectangles and boxes,
// snaps for boxes, corner for corner and top picks), as the reader reads them.
Json primitiveJson(const Primitive& p) {
  Json j;
  j["id"] = p.id;
  j["kind"] = primitiveKindName(p.kind);
  j["name"] = p.name;
  j["material"] = p.material;
  if (p.kind == PrimitiveKind::kWall) j["axis"] = axisName(p.wall_axis);
  if (p.kind == PrimitiveKind::kRectangle || p.kind == PrimitiveKind::kBox) {
    Json& support = j["support"];
    support["kind"] = supportKindName(p.support.kind);
    if (p.support.kind == SupportRef::Kind::kWall || p.support.kind == SupportRef::Kind::kBoxTop) {
      support["id"] = p.support.primitive_id;
    }
  }
  if (p.kind == PrimitiveKind::kBox) {
    Json& snaps = j["snaps"] = Json::array();
    for (const WallSnap& snap : p.snaps) snaps.push_back({{"wall", snap.wall_id}});
  }
  Json& picks = j["picks"] = Json::array();
  for (const PrimitivePick& pick : p.picks) {
    Json pj;
    pj["role"] = pickRoleName(pick.role);
    if (pick.role == PickRole::kCorner || pick.role == PickRole::kTop) pj["corner"] = pick.corner;
    pj["dir"] = vec3(pick.dir);
    picks.push_back(std::move(pj));
  }
  return j;
}

// `path` relative to `folder` when it can be, as a generic string.
std::string relativeTo(const fs::path& path, const fs::path& folder) {
  const fs::path absolute = fs::absolute(path).lexically_normal();
  const fs::path relative = absolute.lexically_relative(folder);
  return relative.empty() ? absolute.generic_string() : relative.generic_string();
}

}  // namespace

glm::dmat3 ProjectRoomMesh::worldFromProbe() const {
  return rotationFromYawPitchRoll(probe_yaw_deg, probe_pitch_deg, probe_roll_deg);
}

ProbeSource defaultProjectProbe() {
  ProbeSource probe;
  probe.mapping = ProbeMapping::kEquirect;
  probe.detect_circle = false;
  probe.latlong_width = 2048;
  return probe;
}

Expected<Project> loadProject(const fs::path& path, std::vector<std::string>* warnings) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Error{file + (fs::exists(path, ec) ? ": not a regular file" : ": no such file")};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{file + ": cannot open for reading"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{file + ": read error"};
  const std::string text = buffer.str();

  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is the 1-based position of the character the parser stopped at.
    const auto [line, column] = lineAndColumn(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    const size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    return Error{file + ": line " + std::to_string(line) + ", column " + std::to_string(column) +
                 ": not valid JSON: " + what};
  } catch (const Json::out_of_range& e) {
    // A number beyond a double ("1e400"): the parser names the number but not where it is
    // (found by fuzzing; it escaped loadProject before).
    const std::string what = e.what();
    const size_t open = what.find("parsing '");
    const size_t close = open == std::string::npos ? open : what.find('\'', open + 9);
    const std::string number =
        close == std::string::npos ? std::string() : what.substr(open + 9, close - open - 9);
    const size_t at = number.empty() ? std::string::npos : text.find(number);
    std::string where;
    if (at != std::string::npos) {
      const auto [line, column] = lineAndColumn(text, at);
      where = "line " + std::to_string(line) + ", column " + std::to_string(column) + ": ";
    }
    return Error{file + ": " + where + "number out of range" +
                 (number.empty() ? std::string() : " (" + number + ")")};
  }

  std::vector<std::string> found;
  try {
    Reader reader(&found);
    Project project = reader.read(root, fs::absolute(path).parent_path());
    if (warnings) {
      for (const std::string& w : found) warnings->push_back(file + ": " + w);
    }
    return project;
  } catch (const FieldError& e) {
    return Error{file + ": " + (e.field.empty() ? std::string("top level") : e.field) + ": " +
                 e.what};
  } catch (const Json::exception& e) {
    return Error{file + ": " + e.what()};  // a check missed above; still no crash
  }
}

Status saveProject(const Project& project, const fs::path& path) {
  const std::string file = path.string();
  const ProbeSource& probe = project.probe;
  if (probe.path.empty()) return Error{"cannot write '" + file + "': probe.path is empty"};
  // Format 1 holds a resolved probe only (ProbeSource and resolvedSource in probe_source.h).
  if (const std::string problem = probe.check(); !problem.empty()) {
    return Error{"cannot write '" + file + "': probe: " + problem};
  }
  if (!probe.mapping) {
    return Error{"cannot write '" + file + "': probe.mapping is not resolved (still to guess)"};
  }
  if (!probe.circle && probe.detect_circle && isDiscMapping(*probe.mapping) &&
      *probe.mapping != ProbeMapping::kAngularMap) {
    return Error{"cannot write '" + file + "': probe.circle is not resolved (still to detect)"};
  }
  if (probe.latlong_width == 0 ||
      (probe.latlong_height != 0 && probe.latlong_height != probe.latlong_width / 2)) {
    return Error{"cannot write '" + file +
                 "': probe.latlong_width must be given, with the height half of it"};
  }
  // The probe path relative to the project's folder, so the folder can move as a whole.
  const fs::path folder = fs::absolute(path).parent_path().lexically_normal();
  const fs::path probe_path = fs::absolute(probe.path).lexically_normal();
  const fs::path relative = probe_path.lexically_relative(folder);
  const std::string stored =
      relative.empty() ? probe_path.generic_string() : relative.generic_string();

  Json root;
  root["format_version"] = kProjectFormatVersion;
  Json& p = root["probe"];
  p["path"] = stored;
  p["mapping"] = mappingName(*probe.mapping);
  if (probe.circle) {
    p["circle"] = {{"centre", {shortest(probe.circle->centre.x), shortest(probe.circle->centre.y)}},
                   {"radius", shortest(probe.circle->radius)}};
  }
  p["camera_fov_y_deg"] = shortest(probe.camera_fov_y_deg);
  p["blind_spot_deg"] = shortest(probe.blind_spot_deg);
  p["orientation"] = {{"yaw_deg", shortest(probe.yaw_deg)},
                      {"pitch_deg", shortest(probe.pitch_deg)},
                      {"roll_deg", shortest(probe.roll_deg)}};
  p["latlong_width"] = probe.latlong_width;

  Json& lines = root["lines"] = Json::array();
  for (const ModelLine& line : project.lines) {
    lines.push_back(
        {{"id", line.id}, {"axis", axisName(line.axis)}, {"a", vec3(line.a)}, {"b", vec3(line.b)}});
  }
  if (project.scale) {
    Json& s = root["scale"];
    s["kind"] = scaleKindName(project.scale->kind);
    s["metres"] = project.scale->metres;
    if (project.scale->kind == ScaleKind::kTwoPoints) {
      s["a"] = vec3(project.scale->pick_a);
      s["b"] = vec3(project.scale->pick_b);
    }
  }
  const ViewCamera& camera = project.view.camera;
  const ToneMap& tone = project.view.tone;
  root["view"] = {{"camera",
                   {{"yaw_deg", shortest(camera.yaw_deg)},
                    {"pitch_deg", shortest(camera.pitch_deg)},
                    {"fov_y_deg", shortest(camera.fov_y_deg)}}},
                  {"tone",
                   {{"exposure_stops", shortest(tone.exposure_stops)},
                    {"srgb", tone.srgb},
                    {"gamma", shortest(tone.gamma)}}}};

  Json& materials = root["materials"] = Json::array();
  for (const MaterialGroup& group : project.materials) {
    materials.push_back({{"name", group.name},
                         {"colour",
                          {shortest(group.display_colour.r), shortest(group.display_colour.g),
                           shortest(group.display_colour.b)}}});
  }
  Json& primitives = root["primitives"] = Json::array();
  for (const Primitive& primitive : project.primitives)
    primitives.push_back(primitiveJson(primitive));

  if (project.room_mesh) {
    const ProjectRoomMesh& mesh = *project.room_mesh;
    if (mesh.path.empty()) return Error{"cannot write '" + file + "': room_mesh.path is empty"};
    Json& m = root["room_mesh"];
    m["path"] = relativeTo(mesh.path, folder);
    m["metres_per_unit"] = mesh.metres_per_unit;
    m["flip_faces"] = mesh.flip_faces;
    m["probe_centre"] = vec3(mesh.probe_centre_m);
    m["probe_yaw_deg"] = mesh.probe_yaw_deg;
    m["probe_pitch_deg"] = mesh.probe_pitch_deg;
    m["probe_roll_deg"] = mesh.probe_roll_deg;
  }
  // Always written, so a saved file shows every setting a run used.
  const RadiometrySettings& r = project.radiometry;
  root["radiometry"] = {{"patch_area_m2", r.patch_area_m2},
                        {"min_patch_area_m2", r.min_patch_area_m2},
                        {"rays_per_patch", r.rays_per_patch},
                        {"max_iterations", r.max_iterations},
                        {"light_count", r.light_count},
                        {"light_flux_fraction", r.light_flux_fraction},
                        {"volume_resolution", r.volume_resolution},
                        {"volume_rays", r.volume_rays}};

  // Check what is about to be written with the reader itself, so a project that would not load
  // back (a zero or non-finite direction, a duplicate line id, a negative distance) is refused
  // rather than saved.
  try {
    Reader checker(nullptr);
    checker.setStrictDirections(true);
    checker.read(root, folder);
  } catch (const FieldError& e) {
    return Error{"cannot write '" + file + "': " + e.field + ": " + e.what};
  }
  // nlohmann writes the shortest decimal that reads back to the same double, so save -> load is
  // exact; floats go through shortest() above and narrow back to themselves.
  return writeFileAtomically(path, root.dump(2) + "\n");
}

fs::path autosavePath(const fs::path& project) {
  std::string name = project.filename().string();
  const std::string suffix = ".json";
  if (name.size() > suffix.size() &&
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    name.resize(name.size() - suffix.size());
  }
  return project.parent_path() / (name + ".autosave.json");
}

Expected<Project> loadNewest(const fs::path& project, fs::path* used,
                             std::vector<std::string>* warnings) {
  const fs::path autosave = autosavePath(project);
  std::error_code ec;
  bool prefer_autosave = fs::is_regular_file(autosave, ec);
  if (prefer_autosave && fs::exists(project, ec)) {
    const auto autosave_time = fs::last_write_time(autosave, ec);
    const auto project_time = fs::last_write_time(project, ec);
    prefer_autosave = !ec && autosave_time > project_time;
  }
  if (prefer_autosave) {
    std::vector<std::string> autosave_warnings;
    Expected<Project> loaded = loadProject(autosave, &autosave_warnings);
    if (loaded) {
      if (used) *used = autosave;
      if (warnings)
        warnings->insert(warnings->end(), autosave_warnings.begin(), autosave_warnings.end());
      return loaded;
    }
    if (warnings) warnings->push_back("newer autosave not used: " + loaded.error().message);
  }
  if (used) *used = project;
  return loadProject(project, warnings);
}

}  // namespace relume
