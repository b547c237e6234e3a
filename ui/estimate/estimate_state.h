#pragma once
// The Estimate step in the window (issue 4, "UI"): the radiometry of the project in the
// document, run off the UI thread with progress, stage and cancel (background_job.h), and the
// last result. Results are derived data, not part of the undoable document: they go stale when
// the model, its settings or the probe change, and the panel says so.
//
// Headless: the viewer and the tests call these; the work is buildProjectRoom then
// estimateRadiometry (reconstruct/radiometry/radiometry.h) on the lat-long map the viewer already
// holds (the probe is not read again).
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/model/mesh_import.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/scene/project_room.h"
#include "ui/background_job.h"
#include "ui/modelling_document.h"
#include "ui/viewer_settings.h"

namespace relume {

struct LoadedProbe;

/// One finished estimate, immutable once made (shared with the overlay and the panel).
struct EstimateResult {
  ProjectRoom room;                // the mesh, the probe pose and the bounds it used
  Radiometry radiometry;           // patches, reflectances, lights, volume, timings, notes
  ModelState model;                // the model and settings it was computed for
  ProbeSource probe;               // and the probe
  double seconds = 0.0;            // wall time of the whole step (room and radiometry)
  bool from_cache = false;         // read from the project's cache (radiometry_cache.h)
  std::vector<std::string> notes;  // the room's notes, then the radiometry's

  /// The material groups the result's material indices refer to (the mesh's: an imported
  /// mesh brings its own).
  const std::vector<MaterialGroup>& materials() const { return room.mesh.materials; }
};

/// What one estimate needs: the project as it would be saved now and the probe's lat-long map.
struct EstimateRequest {
  Project project;
  std::shared_ptr<const EnvironmentMap> map;
  ModelState model;
  ProbeSource probe;
  /// The project's file: the estimate is cached beside it and read back when its inputs match
  /// (reconstruct/radiometry/radiometry_cache.h). Empty (an untitled project): no cache.
  std::filesystem::path project_file;
};

/// Runs the estimate synchronously (the job's work; tests call it directly). Errors: the room
/// does not build (no solve, no mesh), the radiometry fails, or kCancelledMessage.
Expected<std::shared_ptr<const EstimateResult>> runEstimate(const EstimateRequest& request,
                                                            const ProgressFn& progress = {});

/// Why an estimate cannot start now, or "" when it can: no probe, the document's probe not the
/// one on screen yet (still loading), nothing modelled and no imported mesh.
std::string estimateBlocker(const DocumentState& doc, const LoadedProbe* shown);

/// The stale test: the result was made for another model, settings or probe.
bool estimateIsStale(const EstimateResult& result, const DocumentState& doc);

/// The job and the last result.
class Estimator {
 public:
  struct Finished {
    bool ok = false;
    bool cancelled = false;
    std::string message;  // a one-line summary, or the error
  };

  /// Starts estimating `doc`'s project (base from the session) on `shown`'s map; a running
  /// estimate is cancelled first. The map is shared with the job (copied once per probe).
  void start(const Project& project, const DocumentState& doc, const LoadedProbe& shown,
             const std::filesystem::path& project_file = {});
  void cancel() { job_.cancel(); }
  bool running() const { return job_.active(); }
  float progress() const { return job_.progress(); }
  std::string stage() const { return job_.phase(); }

  /// A finished job, if any: a success becomes last().
  std::optional<Finished> poll();
  const std::shared_ptr<const EstimateResult>& last() const { return last_; }
  /// Forgets the result (a new or another project) and stops a running job.
  void reset();
  void stop() { job_.stop(); }

 private:
  BackgroundJob<std::shared_ptr<const EstimateResult>> job_;
  std::shared_ptr<const EstimateResult> last_;
  std::shared_ptr<const EnvironmentMap> map_;  // the copy of the shown map, reused
  ProbeSource map_probe_;
  const void* map_source_ = nullptr;
};

/// A one-line summary of a result, as the viewer announces it.
std::string estimateSummary(const EstimateResult& result);

/// An imported mesh kept for drawing its edges while it is being aligned (before an estimate):
/// re-read when the file, scale or flip change.
struct ImportedMeshPreview {
  std::filesystem::path path;
  double metres_per_unit = 0.0;
  bool flip_faces = false;
  std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;  // world metres
  std::string error;
};
/// True when `preview` shows `room_mesh`'s file at its scale and flip.
bool previewShows(const ImportedMeshPreview& preview, const ProjectRoomMesh& room_mesh);
/// Brings `preview` up to date with `room_mesh` (reads the file when it changed; cheap
/// otherwise). Returns false when the file could not be read (preview.error says why).
bool updateImportedMeshPreview(ImportedMeshPreview& preview, const ProjectRoomMesh& room_mesh);

/// A room mesh file read for the window: the ProjectRoomMesh a new import gets (roomMeshFor),
/// the mesh's edges for the preview, and what the reader reported.
struct RoomMeshRead {
  ProjectRoomMesh room;
  std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;  // world metres
  MeshImportReport report;
  size_t material_groups = 0;
};
/// Reads `path` at `metres_per_unit` (0 or less: 1) with `flip_faces`: the work of the window's
/// import and preview jobs. Errors name the file.
Expected<RoomMeshRead> readRoomMeshFile(const std::filesystem::path& path, double metres_per_unit,
                                        bool flip_faces);

/// The imported mesh's preview, kept up to date off the UI thread: a new file, scale or flip (an
/// edit, an undo, an opened project) is read by a background job while the old edges stay.
class MeshPreviewer {
 public:
  /// Collects a finished read, then starts one when `room_mesh` (null: none) is not what the
  /// preview shows or reads.
  void update(const ProjectRoomMesh* room_mesh);
  /// A read made elsewhere (the import) becomes the preview.
  void show(const RoomMeshRead& read);
  const ImportedMeshPreview& preview() const { return preview_; }
  bool busy() const { return job_.active(); }
  void stop() { job_.stop(); }

 private:
  ImportedMeshPreview preview_;
  BackgroundJob<RoomMeshRead> job_;
  ImportedMeshPreview reading_;  // the key of the running read (path, scale, flip)
};

/// The edges of a room mesh, world metres.
std::vector<std::pair<glm::dvec3, glm::dvec3>> meshEdges(const RoomMesh& mesh);

/// A ProjectRoomMesh for a newly imported file: its scale and flip, and the probe centre in the
/// middle of the mesh's bounds, 1.2 m above its floor (or half way up a lower room), upright.
ProjectRoomMesh roomMeshFor(const std::filesystem::path& path, const RoomMesh& mesh,
                            double metres_per_unit, bool flip_faces);

}  // namespace relume
