#include "app/cli_solve.h"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <map>
#include <string>

#include <glm/mat3x3.hpp>

#include "reconstruct/base/file_io.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/scene/project.h"

namespace relume::cli {

namespace {

namespace fs = std::filesystem;

std::string withSigma(const Dimension& d) {
  return fixed(d.metres) + " +- " + fixed(d.sigma_m) + " m";
}

int fail(const std::string& message) { return commandFailure("solve", message); }

// "corner 1", "top 3", "floor_edge": what pick `index` of primitive `id` looked at.
std::string pickLabel(const Project& project, int id, int index) {
  for (const Primitive& p : project.primitives) {
    if (p.id != id || index < 0 || static_cast<size_t>(index) >= p.picks.size()) continue;
    const PrimitivePick& pick = p.picks[static_cast<size_t>(index)];
    std::string label = pickRoleName(pick.role);
    if (pick.role == PickRole::kCorner || pick.role == PickRole::kTop) {
      label += " " + std::to_string(pick.corner);
    }
    return label;
  }
  return "?";
}

std::string primitiveLabel(const Project& project, int id) {
  for (const Primitive& p : project.primitives) {
    if (p.id != id) continue;
    std::string label = std::string(primitiveKindName(p.kind)) + " " + std::to_string(id);
    if (!p.name.empty()) label += " '" + p.name + "'";
    return label;
  }
  return "primitive " + std::to_string(id);
}

void printSummary(const Project& project, const RoomSolution& s) {
  std::cout << "axes (world axes in the probe frame):\n";
  for (int k = 0; k < 3; ++k) {
    // Row k of world_from_probe is world axis k seen from the probe.
    const glm::dvec3 axis(s.world_from_probe[0][k], s.world_from_probe[1][k],
                          s.world_from_probe[2][k]);
    std::cout << "  " << axisName(static_cast<Axis>(k)) << " (" << fixed(axis.x, 4) << ", "
              << fixed(axis.y, 4) << ", " << fixed(axis.z, 4) << ")";
    if (const auto& v = s.calibration.axes[k]) {
      std::cout << "  from " << v->lines_used << " lines, rms " << fixed(v->rms_residual_deg, 3)
                << " deg";
    } else {
      std::cout << "  (no lines: completes the frame)";
    }
    std::cout << "\n";
  }
  std::cout << "  tilt from the probe's up axis " << fixed(s.calibration.tilt_deg, 2) << " deg\n";

  if (project.scale) {
    std::cout << "scale: " << scaleKindName(project.scale->kind) << " = "
              << fixed(project.scale->metres) << " m";
  } else {
    std::cout << "scale: none given (model units: the probe 1 unit above the floor)";
  }
  std::cout << "; " << fixed(s.metres_per_unit, 4) << " m per unit; probe "
            << withSigma(s.probe_height) << " above the floor\n";

  const auto dimension = [](const Dimension& d) {
    return d.metres > 0.0 ? withSigma(d) : std::string("open");
  };
  std::cout << "room: width (X) " << dimension(s.room.width) << ", length (Y) "
            << dimension(s.room.length) << ", height " << dimension(s.room.height) << "\n";

  std::cout << "primitives (" << s.primitives.size() << " of " << project.primitives.size()
            << " placed):\n";
  for (const SolvedPrimitive& p : s.primitives) {
    std::cout << "  " << primitiveLabel(project, p.id) << ": ";
    switch (p.kind) {
      case PrimitiveKind::kFloor:
        std::cout << "z = 0";
        break;
      case PrimitiveKind::kCeiling:
        std::cout << "z = " << withSigma(p.offset);
        break;
      case PrimitiveKind::kWall:
        std::cout << (p.wall_axis == Axis::kX ? "x = " : "y = ") << withSigma(p.offset);
        break;
      case PrimitiveKind::kRectangle:
        std::cout << fixed(p.size[0].metres) << " x " << fixed(p.size[1].metres) << " m (+- "
                  << fixed(p.size[0].sigma_m) << ", " << fixed(p.size[1].sigma_m) << ")";
        break;
      case PrimitiveKind::kBox:
        std::cout << fixed(p.size[0].metres) << " x " << fixed(p.size[1].metres) << " x "
                  << fixed(p.size[2].metres) << " m (+- " << fixed(p.size[0].sigma_m) << ", "
                  << fixed(p.size[1].sigma_m) << ", " << fixed(p.size[2].sigma_m) << ")";
        break;
    }
    std::cout << "\n";
  }

  std::cout << "residuals: picks rms " << fixed(s.rms_pick_residual_deg, 4) << " deg, lines rms "
            << fixed(s.rms_line_residual_deg, 4) << " deg (noise taken as " << fixed(s.sigma_deg, 4)
            << " deg)\n";
  std::vector<PickResidual> worst = s.picks;
  std::sort(worst.begin(), worst.end(), [](const PickResidual& a, const PickResidual& b) {
    return a.residual_deg > b.residual_deg;
  });
  worst.resize(std::min<size_t>(worst.size(), 3));
  for (const PickResidual& r : worst) {
    std::cout << "  worst: " << primitiveLabel(project, r.primitive_id) << " pick " << r.pick_index
              << " (" << pickLabel(project, r.primitive_id, r.pick_index)
              << "): " << fixed(r.residual_deg, 4) << " deg" << (r.outlier ? " (outlier)" : "")
              << "\n";
  }
}

}  // namespace

const CommandSpec<SolveArgs>& SolveArgs::spec() {
  using A = SolveArgs;
  static const CommandSpec<A> spec{
      {positional("PROJECT", true, &A::project, "room.relume.json")},
      R"(Re-solves a scene project (docs/project-format.md) headless: the room's axes from the lines, the
scale from the known distance, and every primitive from its picks, in one least-squares solve.
Prints the axes, the scale, the room's dimensions with their uncertainty, each primitive's size,
the worst pick residuals and any warnings.
)",
      {{"",
        {
            path("--mesh", "FILE",
                 "write the room mesh: Wavefront OBJ (with an .mtl beside it) or binary PLY with "
                 "per-face material and primitive ids; may be given more than once",
                 &A::meshes, "room.obj"),
            path("--report", "FILE",
                 "write the solve report as JSON (axes, scale, planes, primitives, residuals, "
                 "uncertainties; docs/project-format.md, \"Solve report\")",
                 &A::report, "solve.json"),
        },
        [](const A& a) { return a.check(); }}},
      {},
      R"(Exit status: 0 solved, 1 the project does not load or solve or an output cannot be written,
2 a usage error.
)"};
  return spec;
}

std::string SolveArgs::check() const {
  for (const fs::path& mesh : meshes) {
    const std::string ext = lowerExtension(mesh);
    if (ext != ".obj" && ext != ".ply") {
      return "--mesh '" + mesh.string() + "': unsupported extension '" + ext +
             "' (use .obj or .ply)";
    }
  }
  return {};
}

int runSolve(const SolveArgs& a) {
  std::vector<std::string> warnings;
  Expected<Project> project = loadProject(a.project, &warnings);
  if (!project) return fail(project.error().message);
  for (const std::string& w : warnings) std::cerr << "relume solve: warning: " << w << "\n";
  std::cout << a.project.string() << ": " << project->lines.size() << " lines, "
            << project->primitives.size() << " primitives\n";

  Expected<RoomSolution> solved = solveRoom(project->roomInputs());
  if (!solved) return fail(a.project.string() + ": " + solved.error().message);
  const RoomSolution& solution = *solved;
  printSummary(*project, solution);

  std::vector<std::string> all_warnings = solution.warnings;
  if (!a.meshes.empty()) {
    Expected<RoomMesh> mesh = buildRoomMesh(solution, project->primitives, project->materials);
    if (!mesh) return fail(a.project.string() + ": " + mesh.error().message);
    all_warnings.insert(all_warnings.end(), mesh->warnings.begin(), mesh->warnings.end());
    const MeshCheck check = checkRoomMesh(*mesh);
    for (const fs::path& path : a.meshes) {
      if (Status s = writeRoomMesh(*mesh, path); !s) return fail(s.message());
      std::cout << "mesh: " << path.string() << ": " << check.faces << " faces, " << check.vertices
                << " vertices, " << fixed(check.area_m2, 2) << " m^2 (" << mesh->omitted_faces
                << " hidden faces, " << fixed(mesh->omitted_area_m2, 2) << " m^2, left out; "
                << check.boundary_edges << " open edges)\n";
    }
    if (check.t_junctions > 0 || check.non_manifold_edges > 0 || check.non_manifold_vertices > 0) {
      all_warnings.push_back(
          "the mesh has " + std::to_string(check.t_junctions) + " T-junctions and " +
          std::to_string(check.non_manifold_edges + check.non_manifold_vertices) +
          " non-manifold edges or vertices");
    }
  }
  if (a.report) {
    if (Status s = writeFileAtomically(*a.report, roomReportJson(solution, project->roomInputs()));
        !s) {
      return fail(s.message());
    }
    std::cout << "report: " << a.report->string() << "\n";
  }
  for (const std::string& w : all_warnings) std::cerr << "relume solve: warning: " << w << "\n";
  std::cout << "solved in " << fixed(solution.solve_ms, 1) << " ms (" << solution.iterations
            << " iterations), " << all_warnings.size() << " warnings\n";
  return 0;
}

}  // namespace relume::cli
