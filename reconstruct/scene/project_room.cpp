// The room and the probe map a project describes, and the radiometry options its settings ask
// for (project_room.h).
#include "reconstruct/scene/project_room.h"

#include <algorithm>
#include <limits>

#include "reconstruct/model/mesh_import.h"

namespace relume {

RadiometryOptions radiometryOptions(const RadiometrySettings& settings) {
  RadiometryOptions options;
  options.patches.max_area_m2 = settings.patch_area_m2;
  options.patches.min_area_m2 = std::min(settings.min_patch_area_m2, settings.patch_area_m2);
  options.form_factors.rays_per_patch = settings.rays_per_patch;
  options.reflectance.max_iterations = settings.max_iterations;
  options.lights.count = settings.light_count;
  options.lights.flux_fraction = settings.light_flux_fraction;
  options.volume.resolution_x = options.volume.resolution_y = options.volume.resolution_z =
      settings.volume_resolution;
  options.volume.rays_per_point = settings.volume_rays;
  return options;
}

namespace {

void meshBounds(const RoomMesh& mesh, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const auto& v : mesh.mesh.vertices()) {
    const auto& p = mesh.mesh.point(v);
    const glm::dvec3 q(p[0], p[1], p[2]);
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  if (mesh.mesh.n_vertices() == 0) lo = hi = glm::dvec3(0.0);
}

}  // namespace

Expected<ProjectRoom> buildProjectRoom(const Project& project) {
  ProjectRoom room;
  if (project.room_mesh) {
    const ProjectRoomMesh& imported = *project.room_mesh;
    MeshImportOptions options;
    options.metres_per_unit = imported.metres_per_unit;
    options.flip_faces = imported.flip_faces;
    MeshImportReport report;
    Expected<RoomMesh> mesh = importRoomMesh(imported.path, options, &report);
    if (!mesh) return mesh.error();
    room.mesh = std::move(mesh.value());
    room.pose.centre_in_world = imported.probe_centre_m;
    room.pose.world_from_probe = imported.worldFromProbe();
    for (const std::string& w : report.warnings) room.notes.push_back("import: " + w);
  } else {
    if (project.primitives.empty()) {
      return Error{"the project has no room: model it (primitives) or import a room mesh"};
    }
    Expected<RoomSolution> solution = solveRoom(project.roomInputs());
    if (!solution) return Error{"solve: " + solution.error().message};
    Expected<RoomMesh> mesh =
        buildRoomMesh(solution.value(), project.primitives, project.materials);
    if (!mesh) return Error{"room mesh: " + mesh.error().message};
    room.mesh = std::move(mesh.value());
    room.pose.centre_in_world = probeCentre(solution.value());
    room.pose.world_from_probe = solution->world_from_probe;
    for (const std::string& w : solution->warnings) room.notes.push_back("solve: " + w);
    for (const std::string& w : room.mesh.warnings) room.notes.push_back("mesh: " + w);
    room.solution = std::move(solution.value());
  }
  if (room.mesh.mesh.n_faces() == 0) return Error{"the room mesh has no faces"};
  meshBounds(room.mesh, room.bounds_min, room.bounds_max);
  return room;
}

Expected<EnvironmentMap> loadProjectMap(const Project& project, const ProgressFn& progress,
                                        const std::atomic<bool>* cancel) {
  Expected<LoadedProbe> loaded = loadProbe(project.probe, progress, cancel);
  if (!loaded) return loaded.error();
  return std::move(loaded->map);
}

}  // namespace relume
