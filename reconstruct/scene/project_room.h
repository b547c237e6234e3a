#pragma once
// What a project describes, ready for the radiometry (radiometry/radiometry.h): its room (an
// imported mesh, or the modelled primitives solved and meshed), its probe as a lat-long map, and
// the options its radiometry settings ask for.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/base/progress.h"
#include "reconstruct/base/result.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/scene/project.h"

namespace relume {

/// The options a project's settings ask for (project.h RadiometrySettings).
RadiometryOptions radiometryOptions(const RadiometrySettings& settings);

/// The room a project describes, ready for radiometry: its imported mesh (Project::room_mesh)
/// placed by the project's probe pose, or else its primitives solved (solveRoom) and meshed
/// (buildRoomMesh) with the probe where the solve put it.
struct ProjectRoom {
  RoomMesh mesh;
  ProbePose pose;
  glm::dvec3 bounds_min{0.0}, bounds_max{0.0};  // of the mesh, world metres
  std::optional<RoomSolution> solution;         // when modelled
  std::vector<std::string> notes;
};
Expected<ProjectRoom> buildProjectRoom(const Project& project);

/// The project's probe as a lat-long map: loadProbe (probe_source.h) of project.probe, as the
/// window and every subcommand open it. Errors name the probe file, or kCancelledMessage.
Expected<EnvironmentMap> loadProjectMap(const Project& project, const ProgressFn& progress = {},
                                        const std::atomic<bool>* cancel = nullptr);

}  // namespace relume
