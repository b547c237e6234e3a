#pragma once
// The scene project (DESIGN.md section 2): the inputs of every arrow, saved as one JSON file
// (docs/project-format.md, format version 3; versions 1 and 2 still open). Everything else (the
// lat-long map, the calibration, the room model) is derived from it and can be recomputed.
// One field table (project_fields.h) declares every member of the file: the reader, the writer
// and the unknown-field warnings are walks of it.
//
// Picks are stored as unit directions in the probe's frame (reconstruct/probe/latlong.h: +Z up,
// +Y forward), never as pixels of the view they were picked in, so a solve never depends on the
// view. The probe path is held absolute in memory and written relative to the project file's
// folder, so a project folder can be moved or shared as a whole.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"
#include "reconstruct/base/tonemap.h"
#include "reconstruct/model/calibration.h"
#include "reconstruct/model/room_model.h"
#include "reconstruct/probe/probe_source.h"
#include "reconstruct/probe/view_camera.h"
#include "reconstruct/scene/augmentation.h"

namespace relume {

/// The newest project format this build reads (it reads 1 and 2 as well) and the one it writes.
/// 3 added the augmentation (render mode's objects and settings).
inline constexpr int kProjectFormatVersion = 3;

/// The last view, so reopening a project restores what the user was looking at.
struct ProjectView {
  ViewCamera camera;
  ToneMap tone;
  bool operator==(const ProjectView&) const = default;
};

/// An imported room mesh (reconstruct/model/mesh_import.h), used for radiometry instead of the
/// modelled primitives: a room that was scanned or drawn in CAD, or radiometry tested apart from
/// modelling.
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

/// The radiometry settings of a project (the user's; reconstruct/radiometry/radiometry.h turns them
/// into options).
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

/// A new project's probe, and what a file's missing optional probe fields default to: an
/// equirect panorama converted at 2048 wide, a disc mapping's circle the inscribed one (not
/// detected).
ProbeSource defaultProjectProbe();

struct Project {
  /// The version of the file it was read from; saveProject always writes kProjectFormatVersion.
  int format_version = kProjectFormatVersion;
  /// The probe photograph and how to read it. The window stores it resolved when it has been
  /// shown (resolvedSource: the mapping, the circle and the lat-long width as they were found),
  /// so reopening it guesses and detects nothing; a source not yet resolved (mapping to guess,
  /// circle to detect, width automatic) is saved as it is.
  ProbeSource probe = defaultProjectProbe();
  std::vector<ModelLine> lines;
  std::optional<KnownDistance> scale;
  ProjectView view;
  /// The room's primitives with their picks and constraints (room_model.h), in creation order.
  std::vector<Primitive> primitives;
  /// Material groups; Primitive::material indexes this.
  std::vector<MaterialGroup> materials = defaultMaterialGroups();
  /// An imported room mesh, used for radiometry instead of the primitives; unset: none.
  std::optional<ProjectRoomMesh> room_mesh;
  RadiometrySettings radiometry;
  /// Render mode's edits: the virtual objects and the render settings (format 3; empty when
  /// read from an older file).
  Augmentation augmentation;

  /// What the room solve reads: the lines, the primitives and the known distance.
  RoomInputs roomInputs() const { return {lines, primitives, scale}; }
  bool operator==(const Project&) const = default;
};

/// Reads a project file. Errors name the file, the JSON path of the field and what is wrong
/// ("room.relume.json: lines[3].a: expected an array of 3 numbers"); a file that is not JSON
/// gives the line and column. Directions are renormalised; missing optional fields take their
/// defaults. Unknown fields are not errors (forward compatibility within a version): each is
/// described in `warnings` when given.
Expected<Project> loadProject(const std::filesystem::path& path,
                              std::vector<std::string>* warnings = nullptr);

/// Writes the project as pretty JSON (2-space indent) in format kProjectFormatVersion,
/// atomically (temporary file + rename), the probe path relative to the project file's folder.
/// save -> load is exact. A project that would
/// not load back is refused with the field named: duplicate ids, a support or snap naming a
/// missing primitive or one of the wrong kind, a material index out of range, a zero or
/// non-unit pick direction (docs/project-format.md, "Primitives").
Status saveProject(const Project& project, const std::filesystem::path& path);

/// One member of a project file, as the field table that reads and writes it describes it.
struct ProjectFieldInfo {
  std::string path;       // as docs/project-format.md writes it: "probe.circle.centre",
                          // "lines[i].a", "primitives[i].picks[k].dir"
  bool required = false;  // required wherever its kind uses it
};

/// Every member a file of format `version` (1 .. kProjectFormatVersion) may have, in the order
/// written; empty for another version.
std::vector<ProjectFieldInfo> projectFieldInfo(int version);

/// The autosave file beside a project: "room.relume.json" -> "room.relume.autosave.json".
std::filesystem::path autosavePath(const std::filesystem::path& project);

/// Loads the autosave when it is newer than the project (or the project is missing) and parses,
/// else the project. `used` (when given) is set to the file that was loaded; a newer autosave
/// that failed to load is reported in `warnings`.
Expected<Project> loadNewest(const std::filesystem::path& project,
                             std::filesystem::path* used = nullptr,
                             std::vector<std::string>* warnings = nullptr);

}  // namespace relume
