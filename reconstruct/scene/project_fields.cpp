// The project file's field table: one Table per JSON object kind (project_fields.h).
#include "reconstruct/scene/project_fields.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>

#include "reconstruct/scene/project_table.h"

namespace relume {
namespace project_file {
namespace {

namespace fs = std::filesystem;

// Format 2 spells the probe's automatic choices: mapping "guess", circle "detect", lat-long
// width 0.
constexpr int kAutomaticProbeSince = 2;

std::optional<Axis> parseLineAxis(const std::string& name) {
  if (name == "X") return Axis::kX;
  if (name == "Y") return Axis::kY;
  if (name == "Z") return Axis::kZ;
  return std::nullopt;
}
std::optional<Axis> parseWallAxis(const std::string& name) {
  const std::optional<Axis> axis = parseLineAxis(name);
  return axis == Axis::kZ ? std::nullopt : axis;
}

// A Field's `when`: true for the objects whose `kind` is one of `kinds`.
template <class T, class K>
std::function<bool(const T&)> kindIn(K T::*kind, std::initializer_list<K> kinds) {
  return [kind, kinds = std::vector<K>(kinds)](const T& t) {
    return std::find(kinds.begin(), kinds.end(), t.*kind) != kinds.end();
  };
}

// ---- The tables ---------------------------------------------------------------------------

// An orientation object: yaw_deg, pitch_deg, roll_deg (Rz(-yaw) Rx(pitch) Ry(roll)), the probe's
// own (floats) and the probe's in an imported room mesh (doubles) alike.
template <class T, class V>
Table<T> orientationTable(V T::*yaw, V T::*pitch, V T::*roll, const Codec<V>& degrees) {
  return {{field("yaw_deg", yaw, degrees), field("pitch_deg", pitch, degrees),
           field("roll_deg", roll, degrees)},
          {}};
}

const Table<BallCircle>& circleTable() {
  static const Table<BallCircle> table{
      {field("centre", &BallCircle::centre, pixel(), Need::kRequired),
       field("radius", &BallCircle::radius,
             realFloat([](float x) { return x > 0.0f; }, "expected a positive radius"),
             Need::kRequired)},
      {}};
  return table;
}

// The mapping: a name, or (format 2) "guess" for unset.
Codec<std::optional<ProbeMapping>> probeMapping() {
  return scalar<std::optional<ProbeMapping>>(
      [](const Json& v, const std::string& p, const Reading& r) -> std::optional<ProbeMapping> {
        const std::string s = string(v, p);
        const bool automatic = r.version >= kAutomaticProbeSince;
        if (automatic && s == "guess") return std::nullopt;
        const std::optional<ProbeMapping> parsed = parseMapping(s);
        range(parsed.has_value(), p,
              "unknown mapping '" + s + "' (expected " + (automatic ? "guess, " : "") +
                  "equirect, mirrorball, mirrorball-perspective, angular or cubecross)");
        return parsed;
      },
      [](const std::optional<ProbeMapping>& m) { return Json(m ? mappingName(*m) : "guess"); });
}

// The circle (two members of ProbeSource): an object; (format 2) "detect" for unset with
// detection; absent: unset without detection, the largest centred disc.
Field<ProbeSource> probeCircle() {
  Field<ProbeSource> f;
  f.key = "circle";
  f.read = [](const Json& v, const std::string& p, ProbeSource& probe, Reading& r) {
    if (v.is_string() && r.version >= kAutomaticProbeSince) {
      const std::string s = v.get<std::string>();
      range(s == "detect", p, "expected \"detect\" or an object, got '" + s + "'");
      probe.circle.reset();
      probe.detect_circle = true;
      return;
    }
    BallCircle circle;
    readObject(v, p, circleTable(), circle, r);
    probe.circle = circle;
  };
  f.write = [](const ProbeSource& probe, const std::string& p,
               const Writing& w) -> std::optional<Json> {
    if (probe.circle) return writeObject(*probe.circle, p, circleTable(), w);
    if (probe.detect_circle) return Json("detect");
    return std::nullopt;
  };
  f.describe = object(circleTable()).describe;
  return f;
}

// The lat-long width: [1, 65536]; format 2 also 0 (automatic).
Codec<int> latLongWidth() {
  return scalar<int>(
      [](const Json& v, const std::string& p, const Reading& r) {
        const int width = integer(v, p);
        const bool automatic = r.version >= kAutomaticProbeSince;
        const std::string max = std::to_string(kMaxLatLongWidth);
        range(width >= (automatic ? 0 : 1) && width <= kMaxLatLongWidth, p,
              automatic ? "expected 0 (automatic) or a width in [1, " + max + "]"
                        : "expected a width in [1, " + max + "]");
        return width;
      },
      [](const int& width) { return Json(width); });
}

const Table<ProbeSource>& probeTable() {
  static const Table<ProbeSource> orientation = orientationTable(
      &ProbeSource::yaw_deg, &ProbeSource::pitch_deg, &ProbeSource::roll_deg, realFloat());
  static const Table<ProbeSource> table{
      {field("path", &ProbeSource::path, filePath(), Need::kRequired),
       field("mapping", &ProbeSource::mapping, probeMapping(), Need::kRequired), probeCircle(),
       field("camera_fov_y_deg", &ProbeSource::camera_fov_y_deg,
             realFloat([](float x) { return x > 0.0f && x < 180.0f; },
                       "expected degrees in (0, 180)")),
       field("blind_spot_deg", &ProbeSource::blind_spot_deg,
             realFloat([](float x) { return x >= 0.0f && x < 180.0f; },
                       "expected degrees in [0, 180)")),
       fieldOf<ProbeSource>("orientation", kSelf, object(orientation)),
       field("latlong_width", &ProbeSource::latlong_width, latLongWidth())},
      {}};
  return table;
}

const Table<ModelLine>& lineTable() {
  static const Table<ModelLine> table{
      {field("id", &ModelLine::id, whole(), Need::kRequired),
       field("axis", &ModelLine::axis, named<Axis>(parseLineAxis, axisName, "axis", "X, Y or Z"),
             Need::kRequired),
       field("a", &ModelLine::a, direction(), Need::kRequired),
       field("b", &ModelLine::b, direction(), Need::kRequired)},
      {}};
  return table;
}
void checkLineIds(const std::vector<ModelLine>& lines, const std::string& path) {
  std::set<int> ids;
  for (size_t i = 0; i < lines.size(); ++i) {
    range(ids.insert(lines[i].id).second, member(element(path, i), "id"),
          "duplicate id " + std::to_string(lines[i].id));
  }
}

const Table<KnownDistance>& scaleTable() {
  const auto two_points = [](const KnownDistance& s) { return s.kind == ScaleKind::kTwoPoints; };
  static const Table<KnownDistance> table{
      {field("kind", &KnownDistance::kind,
             named<ScaleKind>(parseScaleKind, scaleKindName, "kind",
                              "probe_height, floor_to_ceiling or two_points"),
             Need::kRequired),
       field("metres", &KnownDistance::metres,
             real([](double x) { return x > 0.0; }, "expected a positive distance"),
             Need::kRequired),
       field("a", &KnownDistance::pick_a, direction(), Need::kRequired).when(two_points),
       field("b", &KnownDistance::pick_b, direction(), Need::kRequired).when(two_points)},
      {}};
  return table;
}

const Table<ProjectView>& viewTable() {
  static const Table<ViewCamera> camera{
      {field("yaw_deg", &ViewCamera::yaw_deg, realFloat()),
       field("pitch_deg", &ViewCamera::pitch_deg, realFloat()),
       field("fov_y_deg", &ViewCamera::fov_y_deg,
             realFloat([](float x) { return x > 0.0f && x < 180.0f; },
                       "expected degrees in (0, 180)"))},
      {}};
  static const Table<ToneMap> tone{
      {field("exposure_stops", &ToneMap::exposure_stops, realFloat()),
       field("srgb", &ToneMap::srgb, boolean()),
       field("gamma", &ToneMap::gamma,
             realFloat([](float x) { return x > 0.0f; }, "expected a positive gamma"))},
      {}};
  static const Table<ProjectView> table{{field("camera", &ProjectView::camera, object(camera)),
                                         field("tone", &ProjectView::tone, object(tone))},
                                        {}};
  return table;
}

const Table<MaterialGroup>& materialTable() {
  static const Table<MaterialGroup> table{
      {field("name", &MaterialGroup::name, text(), Need::kRequired),
       field("colour", &MaterialGroup::display_colour, colour())},
      {}};
  return table;
}

// ---- Primitives ---------------------------------------------------------------------------

// The index into the project's materials (read before the primitives).
Codec<int> materialIndex() {
  return scalar<int>(
      [](const Json& v, const std::string& p, const Reading& r) {
        const int index = integer(v, p);
        const size_t count = r.project->materials.size();
        range(index >= 0 && static_cast<size_t>(index) < count, p,
              count == 0 ? "no material groups to index (materials is empty)"
                         : "expected an index into materials (0.." + std::to_string(count - 1) +
                               "), got " + std::to_string(index));
        return index;
      },
      [](const int& index) { return Json(index); });
}

// The support's kind: a box stands on the floor or a box top only.
Codec<SupportRef::Kind> supportKind() {
  Codec<SupportRef::Kind> codec = named<SupportRef::Kind>(
      parseSupportKind, supportKindName, "support", "floor, ceiling, wall or box_top");
  codec.read = [read = codec.read](const Json& v, const std::string& p, SupportRef::Kind& out,
                                   Reading& r) {
    read(v, p, out, r);
    range(r.owner != PrimitiveKind::kBox || out == SupportRef::Kind::kFloor ||
              out == SupportRef::Kind::kBoxTop,
          p, "a box rests on the floor or on a box_top, not on a " + v.get<std::string>());
  };
  return codec;
}

// Which roles make sense on which primitive (room_model.h). The floor and the ceiling take any:
// the solve does not use their own picks (it warns), and a file keeps them.
bool roleSuits(PickRole role, PrimitiveKind owner) {
  switch (owner) {
    case PrimitiveKind::kFloor:
    case PrimitiveKind::kCeiling:
      return true;
    case PrimitiveKind::kRectangle:
      return role == PickRole::kCorner;
    case PrimitiveKind::kWall:
      return role == PickRole::kFloorEdge || role == PickRole::kCeilingEdge;
    case PrimitiveKind::kBox:
      return role == PickRole::kCorner || role == PickRole::kTop;
  }
  return false;
}
Codec<PickRole> pickRole() {
  Codec<PickRole> codec = named<PickRole>(parsePickRole, pickRoleName, "role",
                                          "floor_edge, ceiling_edge, corner or top");
  codec.read = [read = codec.read](const Json& v, const std::string& p, PickRole& out, Reading& r) {
    read(v, p, out, r);
    range(roleSuits(out, r.owner), p,
          "a " + std::string(primitiveKindName(r.owner)) + " has no '" + v.get<std::string>() +
              "' picks");
  };
  return codec;
}
Codec<int> cornerIndex() {
  return scalar<int>(
      [](const Json& v, const std::string& p, const Reading&) {
        if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() > 3) {
          fail(p, "expected an integer 0..3, got " + v.dump());
        }
        return v.get<int>();
      },
      [](const int& corner) { return Json(corner); });
}

const Table<SupportRef>& supportTable() {
  static const Table<SupportRef> table{
      {field("kind", &SupportRef::kind, supportKind(), Need::kRequired),
       field("id", &SupportRef::primitive_id, whole(), Need::kRequired)
           .when([](const SupportRef& s) {
             return s.kind == SupportRef::Kind::kWall || s.kind == SupportRef::Kind::kBoxTop;
           })},
      {}};
  return table;
}
const Table<WallSnap>& snapTable() {
  static const Table<WallSnap> table{{field("wall", &WallSnap::wall_id, whole(), Need::kRequired)},
                                     {}};
  return table;
}
const Table<PrimitivePick>& pickTable() {
  static const Table<PrimitivePick> table{
      {field("role", &PrimitivePick::role, pickRole(), Need::kRequired),
       field("corner", &PrimitivePick::corner, cornerIndex(), Need::kRequired)
           .when([](const PrimitivePick& pick) {
             return pick.role == PickRole::kCorner || pick.role == PickRole::kTop;
           }),
       field("dir", &PrimitivePick::dir, direction(/*strict_on_save=*/true), Need::kRequired)},
      {}};
  return table;
}

// Ids unique; supports and snaps name existing primitives of the right kind; no box stacked
// on itself, directly or through others; at most one snap per wall axis.
void checkReferences(const std::vector<Primitive>& primitives, const std::string& path) {
  std::map<int, size_t> index_of;
  int floors = 0, ceilings = 0;
  for (size_t i = 0; i < primitives.size(); ++i) {
    const Primitive& p = primitives[i];
    const std::string f = element(path, i);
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
    const std::string f = element(path, i);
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
      range(steps <= primitives.size(), member(element(path, i), "support"),
            "boxes stacked in a cycle");
      p = kindOf(p->support.primitive_id);
    }
  }
}

// A member the primitive's kind decides about (its support, its picks): the kind is the owner
// while it is read.
Field<Primitive> ownedBy(Field<Primitive> f) {
  f.read = [read = std::move(f.read)](const Json& v, const std::string& p, Primitive& primitive,
                                      Reading& r) {
    r.owner = primitive.kind;
    read(v, p, primitive, r);
  };
  return f;
}

// Only the members a kind uses are read and written (axis for walls, support for rectangles and
// boxes, snaps for boxes, corner for corner and top picks).
const Table<Primitive>& primitiveTable() {
  const auto is = [](std::initializer_list<PrimitiveKind> kinds) {
    return kindIn(&Primitive::kind, kinds);
  };
  using K = PrimitiveKind;
  static const Table<Primitive> table{
      {field("id", &Primitive::id, whole(), Need::kRequired),
       field("kind", &Primitive::kind,
             named<PrimitiveKind>(parsePrimitiveKind, primitiveKindName, "kind",
                                  "floor, ceiling, wall, rectangle or box"),
             Need::kRequired),
       field("name", &Primitive::name, text()),
       field("material", &Primitive::material, materialIndex()),
       field("axis", &Primitive::wall_axis,
             named<Axis>(parseWallAxis, axisName, "wall axis", "X for x = d or Y for y = d"),
             Need::kRequired)
           .when(is({K::kWall})),
       ownedBy(field("support", &Primitive::support, object(supportTable()), Need::kRequired))
           .when(is({K::kRectangle, K::kBox})),
       field("snaps", &Primitive::snaps, arrayOf(snapTable())).when(is({K::kBox})),
       ownedBy(field("picks", &Primitive::picks, arrayOf(pickTable())))},
      {}};
  return table;
}

// ---- Room mesh, radiometry, the document --------------------------------------------------

const Table<ProjectRoomMesh>& roomMeshTable() {
  using M = ProjectRoomMesh;
  static const Table<M> orientation =
      orientationTable(&M::probe_yaw_deg, &M::probe_pitch_deg, &M::probe_roll_deg, real());
  static const Table<M> table{
      {field("path", &M::path, filePath(), Need::kRequired),
       field("metres_per_unit", &M::metres_per_unit,
             real([](double x) { return x > 0.0; }, "must be > 0")),
       field("flip_faces", &M::flip_faces, boolean()),
       field("probe_centre", &M::probe_centre_m, roomPoint()),
       // Format 1 held the orientation flat; format 2 as an object like the probe's own.
       field("probe_yaw_deg", &M::probe_yaw_deg, real()).versions(1, 1),
       field("probe_pitch_deg", &M::probe_pitch_deg, real()).versions(1, 1),
       field("probe_roll_deg", &M::probe_roll_deg, real()).versions(1, 1),
       fieldOf<M>("probe_orientation", kSelf, object(orientation))
           .versions(2, kProjectFormatVersion)},
      {}};
  return table;
}

const Table<RadiometrySettings>& radiometryTable() {
  using S = RadiometrySettings;
  const auto atLeast = [](int least) {
    return whole([least](int x) { return x >= least; }, "must be >= " + std::to_string(least));
  };
  const auto positive = [] { return real([](double x) { return x > 0.0; }, "must be > 0"); };
  static const Table<S> table{
      {field("patch_area_m2", &S::patch_area_m2, positive()),
       field("min_patch_area_m2", &S::min_patch_area_m2, positive()),
       field("rays_per_patch", &S::rays_per_patch, atLeast(1)),
       field("max_iterations", &S::max_iterations, atLeast(1)),
       field("light_count", &S::light_count, atLeast(0)),
       field("light_flux_fraction", &S::light_flux_fraction,
             real([](double x) { return x > 0.0 && x <= 1.0; }, "must be in (0, 1]")),
       field("volume_resolution", &S::volume_resolution, atLeast(2)),
       field("volume_rays", &S::volume_rays, atLeast(16))},
      [](const S& s, const std::string& path) {
        range(s.min_patch_area_m2 <= s.patch_area_m2, member(path, "min_patch_area_m2"),
              "must be <= patch_area_m2");
      }};
  return table;
}

// ---- The augmentation (format 3) --------------------------------------------------------

constexpr int kAugmentationSince = 3;

std::optional<ObjectSource::Kind> parseSourceKind(const std::string& name) {
  if (name == "file") return ObjectSource::Kind::kFile;
  if (name == "sphere") return ObjectSource::Kind::kSphere;
  if (name == "box") return ObjectSource::Kind::kBox;
  return std::nullopt;
}
const char* sourceKindName(ObjectSource::Kind kind) {
  switch (kind) {
    case ObjectSource::Kind::kFile:
      return "file";
    case ObjectSource::Kind::kSphere:
      return "sphere";
    case ObjectSource::Kind::kBox:
      return "box";
  }
  return "?";
}
std::optional<UpAxis> parseUpAxis(const std::string& name) {
  if (name == "z") return UpAxis::kZ;
  if (name == "y") return UpAxis::kY;
  return std::nullopt;
}
const char* upAxisName(UpAxis up) { return up == UpAxis::kY ? "y" : "z"; }
std::optional<ShadingMode> parseShadingMode(const std::string& name) {
  if (name == "fast") return ShadingMode::kFast;
  if (name == "accurate") return ShadingMode::kAccurate;
  return std::nullopt;
}
const char* shadingModeName(ShadingMode mode) {
  return mode == ShadingMode::kFast ? "fast" : "accurate";
}

// Only the members a kind uses: a file's path and import options, a sphere's radius, a box's
// size, the albedo of both built-in shapes.
const Table<ObjectSource>& objectSourceTable() {
  using S = ObjectSource;
  const auto is = [](std::initializer_list<S::Kind> kinds) { return kindIn(&S::kind, kinds); };
  static const Table<S> table{
      {field("kind", &S::kind,
             named<S::Kind>(parseSourceKind, sourceKindName, "kind", "file, sphere or box"),
             Need::kRequired),
       field("path", &S::path, filePath(), Need::kRequired).when(is({S::Kind::kFile})),
       fieldOf<S>(
           "metres_per_unit", [](auto& s) -> auto& { return s.import.metres_per_unit; },
           positiveReal())
           .when(is({S::Kind::kFile})),
       fieldOf<S>(
           "up", [](auto& s) -> auto& { return s.import.up; },
           named<UpAxis>(parseUpAxis, upAxisName, "up axis", "z or y"))
           .when(is({S::Kind::kFile})),
       field("radius_m", &S::radius_m, positiveReal(), Need::kRequired)
           .when(is({S::Kind::kSphere})),
       field("size_m", &S::size_m, positiveSize(), Need::kRequired).when(is({S::Kind::kBox})),
       field("albedo", &S::albedo, albedo()).when(is({S::Kind::kSphere, S::Kind::kBox}))},
      {}};
  return table;
}

const Table<PlacedObject>& placedObjectTable() {
  using O = PlacedObject;
  static const Table<O> table{
      {field("name", &O::name, text(), Need::kRequired),
       field("source", &O::source, object(objectSourceTable()), Need::kRequired),
       field("position_m", &O::position_m, roomPoint(), Need::kRequired),
       field("yaw_deg", &O::yaw_deg, real()), field("scale", &O::scale, positiveReal())},
      [](const O& o, const std::string& path) {
        range(!o.name.empty(), member(path, "name"), "empty name (an object needs one)");
      }};
  return table;
}
// Names are unique: the window's list, undo and the command line refer to objects by name.
void checkObjectNames(const std::vector<PlacedObject>& objects, const std::string& path) {
  std::map<std::string, size_t> first;
  for (size_t i = 0; i < objects.size(); ++i) {
    const auto [at, inserted] = first.emplace(objects[i].name, i);
    range(inserted, member(element(path, i), "name"),
          "duplicate name '" + objects[i].name + "' (also objects[" + std::to_string(at->second) +
              "])");
  }
}

const Table<RenderSettings>& renderSettingsTable() {
  using R = RenderSettings;
  static const Table<R> table{
      {field("lights", &R::lights,
             whole([](int x) { return x >= -1; }, "must be >= -1 (-1: every important light)")),
       field("mode", &R::mode,
             named<ShadingMode>(parseShadingMode, shadingModeName, "mode", "fast or accurate")),
       field("shadow_scale", &R::shadow_scale,
             whole([](int x) { return x >= 0 && x <= 4; },
                   "must be 0 to 4 (the shadow layer's pixel in the view's; 0 automatic)"))},
      {}};
  return table;
}

const Table<Augmentation>& augmentationTable() {
  static const Table<Augmentation> table{
      {field("objects", &Augmentation::objects, arrayOf(placedObjectTable(), checkObjectNames)),
       field("settings", &Augmentation::settings, object(renderSettingsTable()))},
      {}};
  return table;
}

// The version a file says it is: 1 .. kProjectFormatVersion. Written: always the newest.
Codec<int> formatVersion() {
  return scalar<int>(
      [](const Json& v, const std::string& p, const Reading&) {
        const int version = integer(v, p);
        if (version > kProjectFormatVersion) {
          fail(p, "format_version " + std::to_string(version) +
                      " is newer than this Relume understands (" +
                      std::to_string(kProjectFormatVersion) + ")");
        }
        range(version >= kOldestFormatVersion, p,
              "expected " + std::to_string(kOldestFormatVersion) + " or more, got " +
                  std::to_string(version));
        return version;
      },
      [](const int&) { return Json(kProjectFormatVersion); });
}

const Table<Project>& projectTable() {
  static const Table<Project> table{
      {field("format_version", &Project::format_version, formatVersion(), Need::kRequired),
       field("probe", &Project::probe, object(probeTable()), Need::kRequired),
       field("lines", &Project::lines, arrayOf(lineTable(), checkLineIds)),
       field("scale", &Project::scale, optionalObject(scaleTable())),
       field("view", &Project::view, object(viewTable())),
       // Materials before primitives: a primitive's material indexes them. A file without the
       // member (written before it existed) keeps the default groups.
       field("materials", &Project::materials, arrayOf(materialTable())),
       field("primitives", &Project::primitives, arrayOf(primitiveTable(), checkReferences)),
       field("room_mesh", &Project::room_mesh, optionalObject(roomMeshTable())),
       // Always written, so a saved file shows every setting a run used.
       field("radiometry", &Project::radiometry, object(radiometryTable())),
       // Always written (like the radiometry), so a file shows the render settings it used.
       field("augmentation", &Project::augmentation, object(augmentationTable()))
           .versions(kAugmentationSince, kProjectFormatVersion)},
      {}};
  return table;
}

}  // namespace

Project read(const Json& root, const ReadOptions& options) {
  if (!root.is_object()) fail("", std::string("expected an object, got ") + typeName(root));
  Project project;
  Reading r;
  r.folder = options.folder;
  r.strict_directions = options.strict_directions;
  r.warnings = options.warnings;
  r.project = &project;
  // The version first: it says which members the file may have, and a file from the future may
  // have members this build cannot read.
  const auto version = root.find("format_version");
  range(version != root.end() && !version->is_null(), "format_version", "missing (required)");
  formatVersion().read(*version, "format_version", r.version, r);
  readObject(root, "", projectTable(), project, r);
  return project;
}

Json write(const Project& project, const fs::path& folder) {
  return writeObject(project, "", projectTable(), Writing{folder});
}

}  // namespace project_file

std::vector<ProjectFieldInfo> projectFieldInfo(int version) {
  std::vector<ProjectFieldInfo> fields;
  if (version < 1 || version > kProjectFormatVersion) return fields;
  project_file::describeObject(project_file::projectTable(), "", version, fields);
  return fields;
}

}  // namespace relume
