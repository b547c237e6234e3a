#pragma once
// The scene project (DESIGN.md section 2): the inputs of every arrow, saved as one JSON file
// (docs/project-format.md, format version 1). Everything else (the lat-long map, the
// calibration, the room model) is derived from it and can be recomputed.
//
// Picks are stored as unit directions in the probe's frame (reconstruct/latlong.h: +Z up,
// +Y forward), never as pixels of the view they were picked in, so a solve never depends on the
// view. The probe path is held absolute in memory and written relative to the project file's
// folder, so a project folder can be moved or shared as a whole.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/calibration.h"
#include "reconstruct/probe_mapping.h"
#include "reconstruct/result.h"
#include "reconstruct/room_model.h"
#include "reconstruct/tonemap.h"
#include "reconstruct/view_camera.h"

namespace relume {

/// The newest project format this build reads and the one it writes.
inline constexpr int kProjectFormatVersion = 1;

/// The probe photograph and how to read it.
struct ProjectProbe {
  /// The probe image. Absolute after loadProject(); a relative path in memory is taken relative
  /// to the current directory by saveProject().
  std::filesystem::path path;
  ProbeMapping mapping = ProbeMapping::kEquirect;
  /// Mirror ball / angular map disc in image pixels; unset means the largest centred disc.
  std::optional<BallCircle> circle;
  float camera_fov_y_deg = 20.0f;  // ProbeGeometry::camera_fov_y_deg
  float blind_spot_deg = 20.0f;    // ProbeGeometry::blind_spot_deg
  /// The probe's orientation, degrees (probeFromMappingAngles in reconstruct/probe_mapping.h).
  float yaw_deg = 0.0f;
  float pitch_deg = 0.0f;
  float roll_deg = 0.0f;
  int latlong_width = 2048;  // width of the converted lat-long map (height is half)

  bool operator==(const ProjectProbe&) const = default;
  /// The mapping's geometry for a probe image of the given size, with probe_from_mapping built
  /// from the orientation angles.
  ProbeGeometry geometry(int width, int height) const;
};

/// One user-drawn room edge (paper section 3.1): unit end directions in the probe frame.
struct ProjectLine {
  int id = 0;  // stable across edits and saves; unique within a project
  Axis axis = Axis::kX;
  glm::dvec3 a{0.0, 1.0, 0.0};
  glm::dvec3 b{0.0, 1.0, 0.0};

  bool operator==(const ProjectLine&) const = default;
  LineSegment segment() const { return {a, b, axis, id}; }
};

/// What a known distance measures.
enum class ScaleKind { kProbeHeight, kFloorToCeiling, kTwoPoints };
const char* scaleKindName(ScaleKind kind);  // "probe_height", "floor_to_ceiling", "two_points"
std::optional<ScaleKind> parseScaleKind(const std::string& name);

/// The one distance the user typed that fixes the model's scale.
struct KnownDistance {
  ScaleKind kind = ScaleKind::kProbeHeight;
  double metres = 1.0;  // > 0
  /// kTwoPoints only: the two floor picks, unit probe-frame directions. Not written otherwise.
  glm::dvec3 pick_a{0.0, 0.0, -1.0};
  glm::dvec3 pick_b{0.0, 0.0, -1.0};

  bool operator==(const KnownDistance&) const = default;
};

/// The last view, so reopening a project restores what the user was looking at.
struct ProjectView {
  ViewCamera camera;
  ToneMap tone;
  bool operator==(const ProjectView&) const = default;
};

/// An imported room mesh (reconstruct/mesh_import.h), used for radiometry instead of the modelled
/// primitives: a room that was scanned or drawn in CAD, or radiometry tested apart from modelling.
struct ProjectRoomMesh {
  /// The OBJ or PLY file. Absolute after loadProject(); written relative to the project file's
  /// folder (like the probe path).
  std::filesystem::path path;
  double metres_per_unit = 1.0;  // file units to metres, > 0 (0.01 for centimetres)
  bool flip_faces = false;       // files whose faces point out of the room
  /// Where the probe centre is in the mesh's world frame (after scaling), metres, and how the
  /// probe is turned in it, degrees (worldFromProbe).
  glm::dvec3 probe_centre_m{0.0, 0.0, 1.0};
  double probe_yaw_deg = 0.0, probe_pitch_deg = 0.0, probe_roll_deg = 0.0;

  /// world_from_probe = Rz(-yaw) Rx(pitch) Ry(roll), the convention of the probe's own
  /// orientation (probeFromMappingAngles) and of the view camera: a positive yaw turns the
  /// probe's forward +Y right, towards +X (clockwise seen from above), a positive pitch turns +Y
  /// up towards +Z, a positive roll turns +Z towards +X.
  glm::dmat3 worldFromProbe() const;
  bool operator==(const ProjectRoomMesh&) const = default;
};

/// The radiometry settings of a project (the user's; reconstruct/radiometry.h turns them into
/// options).
struct RadiometrySettings {
  double patch_area_m2 = 0.05;       // target patch area, > 0
  double min_patch_area_m2 = 0.003;  // > 0, <= patch_area_m2
  int rays_per_patch = 256;          // >= 1
  int max_iterations = 20;           // >= 1
  int light_count = 0;               // >= 0; 0: automatic
  double light_flux_fraction = 0.9;  // (0, 1]
  int volume_resolution = 16;        // >= 2
  int volume_rays = 1024;            // >= 16

  bool operator==(const RadiometrySettings&) const = default;
};

struct Project {
  int format_version = kProjectFormatVersion;
  ProjectProbe probe;
  std::vector<ProjectLine> lines;
  std::optional<KnownDistance> scale;
  ProjectView view;
  /// The room's primitives with their picks and constraints (room_model.h), in creation order.
  std::vector<Primitive> primitives;
  /// Material groups; Primitive::material indexes this.
  std::vector<MaterialGroup> materials = defaultMaterialGroups();
  /// An imported room mesh, used for radiometry instead of the primitives; unset: none.
  std::optional<ProjectRoomMesh> room_mesh;
  RadiometrySettings radiometry;

  bool operator==(const Project&) const = default;
};

/// Reads a project file. Errors name the file, the JSON path of the field and what is wrong
/// ("room.relume.json: lines[3].a: expected an array of 3 numbers"); a file that is not JSON
/// gives the line and column. Directions are renormalised; missing optional fields take their
/// defaults. Unknown fields are not errors (forward compatibility within a version): each is
/// described in `warnings` when given.
Expected<Project> loadProject(const std::filesystem::path& path,
                              std::vector<std::string>* warnings = nullptr);

/// Writes the project as pretty JSON (2-space indent), atomically (temporary file + rename), the
/// probe path relative to the project file's folder. save -> load is exact. A project that would
/// not load back is refused with the field named: duplicate ids, a support or snap naming a
/// missing primitive or one of the wrong kind, a material index out of range, a zero or
/// non-unit pick direction (docs/project-format.md, "Primitives").
Status saveProject(const Project& project, const std::filesystem::path& path);

/// The autosave file beside a project: "room.relume.json" -> "room.relume.autosave.json".
std::filesystem::path autosavePath(const std::filesystem::path& project);

/// Loads the autosave when it is newer than the project (or the project is missing) and parses,
/// else the project. `used` (when given) is set to the file that was loaded; a newer autosave
/// that failed to load is reported in `warnings`.
Expected<Project> loadNewest(const std::filesystem::path& project,
                             std::filesystem::path* used = nullptr,
                             std::vector<std::string>* warnings = nullptr);

}  // namespace relume
