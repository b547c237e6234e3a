#include "ui/estimate/estimate_state.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>

#include "reconstruct/probe/probe_source.h"
#include "reconstruct/radiometry/radiometry_cache.h"

namespace relume {

namespace {

bool isCancelled(const std::string& message) {
  return message == kCancelledMessage ||
         (message.size() >= 9 && message.compare(message.size() - 9, 9, kCancelledMessage) == 0);
}

}  // namespace

Expected<std::shared_ptr<const EstimateResult>> runEstimate(const EstimateRequest& request,
                                                            const ProgressFn& progress) {
  if (!request.map || request.map->radiance.width <= 0) {
    return Error{"no probe loaded: open the project's probe before estimating"};
  }
  const auto start = std::chrono::steady_clock::now();
  if (!reportProgress(progress, 0.0, "room")) return Error{kCancelledMessage};
  Expected<ProjectRoom> room = buildProjectRoom(request.project);
  if (!room) return Error{"the room: " + room.error().message};
  const RadiometryOptions options = radiometryOptions(request.project.radiometry);
  if (!options.check()) return Error{"the radiometry settings are out of range"};
  bool from_cache = false;
  std::string cache_note;
  Expected<Radiometry> radiometry =
      request.project_file.empty()
          ? estimateRadiometry(room->mesh, *request.map, room->pose, room->bounds_min,
                               room->bounds_max, options, progress)
          : estimateRadiometryCached(room->mesh, *request.map, room->pose, room->bounds_min,
                                     room->bounds_max, options, request.project_file, progress,
                                     &from_cache, &cache_note);
  if (!radiometry) return radiometry.error();
  auto result = std::make_shared<EstimateResult>();
  result->room = std::move(room).value();
  result->radiometry = std::move(radiometry).value();
  result->model = request.model;
  result->probe = request.probe;
  result->notes = result->room.notes;
  result->notes.insert(result->notes.end(), result->radiometry.notes.begin(),
                       result->radiometry.notes.end());
  if (!cache_note.empty()) result->notes.push_back("cache: " + cache_note);
  result->from_cache = from_cache;
  result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::shared_ptr<const EstimateResult>(std::move(result));
}

std::string estimateBlocker(const DocumentState& doc, const LoadedProbe* shown) {
  if (doc.settings.probe.path.empty() || !shown) {
    return "no probe loaded: open the project's probe (File > Open probe) first";
  }
  if (!(shown->source == doc.settings.probe)) {
    return "the probe is still loading: estimate once it is shown";
  }
  if (!doc.model.room_mesh && doc.model.primitives.empty()) {
    return "nothing to estimate: model the room (walls, floor, ceiling, boxes) or import a room "
           "mesh (File > Import room mesh...)";
  }
  return {};
}

bool estimateIsStale(const EstimateResult& result, const DocumentState& doc) {
  return !(result.model == doc.model) || !(result.probe == doc.settings.probe);
}

void Estimator::start(const Project& project, const DocumentState& doc, const LoadedProbe& shown,
                      const std::filesystem::path& project_file) {
  job_.stop();
  // One copy of the map per probe (tens of MB, milliseconds), shared with the job, so a probe
  // the viewer drops while the job runs stays alive for it.
  if (!map_ || map_source_ != &shown || !(map_probe_ == shown.source)) {
    map_ = std::make_shared<const EnvironmentMap>(shown.map);
    map_source_ = &shown;
    map_probe_ = shown.source;
  }
  EstimateRequest request{project, map_, doc.model, doc.settings.probe, project_file};
  job_.start([request = std::move(request)](JobControl& control) {
    control.setPhase("room");
    return runEstimate(request, [&control](double fraction, std::string_view stage) {
      control.setProgress(static_cast<float>(std::clamp(fraction, 0.0, 1.0)));
      control.setPhase(std::string(stage));
      return !control.cancelled();
    });
  });
}

std::optional<Estimator::Finished> Estimator::poll() {
  std::optional<Expected<std::shared_ptr<const EstimateResult>>> done = job_.take();
  if (!done) return std::nullopt;
  Finished finished;
  if (done->ok()) {
    last_ = std::move(*done).value();
    finished.ok = true;
    finished.message = estimateSummary(*last_);
  } else {
    finished.message = done->error().message;
    finished.cancelled = isCancelled(finished.message);
  }
  return finished;
}

void Estimator::reset() {
  job_.stop();
  last_.reset();
}

std::string estimateSummary(const EstimateResult& result) {
  const Radiometry& r = result.radiometry;
  int estimated = 0;
  for (const MaterialReflectance& m : r.reflectance.materials) estimated += m.estimated;
  char buf[360];
  std::snprintf(buf, sizeof buf,
                "%d patches (%d refined), %d of %zu materials estimated, %zu emitter patches, %d "
                "hole-filling iterations (%s, change %.2g), %zu important lights carrying "
                "%.0f%%, %zu notes, in %.2f s%s",
                r.observed.patches.size(), r.observed.patches.refined, estimated,
                r.reflectance.materials.size(), r.reflectance.emitters.size(),
                static_cast<int>(r.reflectance.iterations.size()),
                r.reflectance.converged ? "converged" : "not converged", r.reflectance.final_change,
                r.lights.lights.size(), 100.0 * r.lights.carried_share, result.notes.size(),
                result.seconds, result.from_cache ? " (from the cache)" : "");
  return buf;
}

std::vector<std::pair<glm::dvec3, glm::dvec3>> meshEdges(const RoomMesh& mesh) {
  std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;
  const RoomPolyMesh& m = mesh.mesh;
  edges.reserve(m.n_edges());
  for (const auto& e : m.edges()) {
    const auto h = m.halfedge_handle(e, 0);
    const OpenMesh::Vec3d a = m.point(m.from_vertex_handle(h));
    const OpenMesh::Vec3d b = m.point(m.to_vertex_handle(h));
    edges.push_back({glm::dvec3(a[0], a[1], a[2]), glm::dvec3(b[0], b[1], b[2])});
  }
  return edges;
}

bool previewShows(const ImportedMeshPreview& preview, const ProjectRoomMesh& room_mesh) {
  return preview.path == room_mesh.path && preview.metres_per_unit == room_mesh.metres_per_unit &&
         preview.flip_faces == room_mesh.flip_faces;
}

namespace {

// The preview's key (file, scale, flip) of `room_mesh`, without edges.
ImportedMeshPreview previewKey(const ProjectRoomMesh& room_mesh) {
  ImportedMeshPreview key;
  key.path = room_mesh.path;
  key.metres_per_unit = room_mesh.metres_per_unit;
  key.flip_faces = room_mesh.flip_faces;
  return key;
}

}  // namespace

bool updateImportedMeshPreview(ImportedMeshPreview& preview, const ProjectRoomMesh& room_mesh) {
  if (previewShows(preview, room_mesh)) return preview.error.empty();
  preview = previewKey(room_mesh);
  Expected<RoomMeshRead> read =
      readRoomMeshFile(room_mesh.path, room_mesh.metres_per_unit, room_mesh.flip_faces);
  if (!read) {
    preview.error = read.error().message;
    return false;
  }
  preview.edges = std::move(read->edges);
  return true;
}

Expected<RoomMeshRead> readRoomMeshFile(const std::filesystem::path& path, double metres_per_unit,
                                        bool flip_faces) {
  MeshImportOptions options;
  options.metres_per_unit = metres_per_unit > 0.0 ? metres_per_unit : 1.0;
  options.flip_faces = flip_faces;
  RoomMeshRead read;
  Expected<RoomMesh> mesh = importRoomMesh(path, options, &read.report);
  if (!mesh) return mesh.error();
  read.room = roomMeshFor(path, *mesh, metres_per_unit, flip_faces);
  read.edges = meshEdges(*mesh);
  read.material_groups = mesh->materials.size();
  return read;
}

void MeshPreviewer::update(const ProjectRoomMesh* room_mesh) {
  if (std::optional<Expected<RoomMeshRead>> done = job_.take()) {
    ImportedMeshPreview shown = reading_;
    if (*done) {
      shown.edges = std::move((*done)->edges);
    } else {
      shown.error = done->error().message;
    }
    preview_ = std::move(shown);
  }
  if (!room_mesh || previewShows(preview_, *room_mesh)) return;
  if (job_.active() && previewShows(reading_, *room_mesh)) return;
  reading_ = previewKey(*room_mesh);
  const ProjectRoomMesh mesh = *room_mesh;
  job_.start([mesh](JobControl&) {
    return readRoomMeshFile(mesh.path, mesh.metres_per_unit, mesh.flip_faces);
  });
}

void MeshPreviewer::show(const RoomMeshRead& read) {
  job_.stop();
  preview_ = previewKey(read.room);
  preview_.edges = read.edges;
}

ProjectRoomMesh roomMeshFor(const std::filesystem::path& path, const RoomMesh& mesh,
                            double metres_per_unit, bool flip_faces) {
  ProjectRoomMesh room;
  room.path = path;
  room.metres_per_unit = metres_per_unit;
  room.flip_faces = flip_faces;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  for (const auto& v : mesh.mesh.vertices()) {
    const OpenMesh::Vec3d p = mesh.mesh.point(v);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  if (lo.x > hi.x) return room;  // no vertices: the default centre
  const double height = hi.z - lo.z;
  room.probe_centre_m =
      glm::dvec3(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z + std::min(1.2, 0.5 * height));
  return room;
}

}  // namespace relume
