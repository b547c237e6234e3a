// Radiometry against a renderer nobody here wrote (issue 4, DESIGN.md section 5): a closed room
// with known Lambertian albedos and known emitters, rendered from inside by Blender's Cycles
// (tools/blender/make_radiometry_room.py; the probe, the exact mesh and the truth are fixtures).
// Relume estimates every material's reflectance from the probe and the mesh, once with the exact
// mesh imported and once with the room modelled from picks, as a user would.
//
// Targets (issue 4): within 0.02 per channel of the truth for materials the probe mostly sees,
// within 0.05 for mostly hidden ones, with the exact mesh. The paper's own Table 1 was off by up
// to 0.16.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_import.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/scene/synthetic_room.h"
#include "support/blender_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

using json = nlohmann::json;

const json& truth() {
  static const json t = [] {
    std::ifstream in(test::fixturePath("blender/radiometry_room/truth.json"));
    return json::parse(in);
  }();
  return t;
}

glm::dvec3 vec3(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

EnvironmentMap probeMap(const std::string& file) {
  Expected<LoadedImage> read = readImage(test::fixturePath("blender/radiometry_room/" + file));
  EXPECT_TRUE(read.ok()) << (read.ok() ? "" : read.error().message);
  EnvironmentMap map;
  map.radiance = std::move(read.value().image);
  map.confidence = ScalarImage(map.radiance.width, map.radiance.height, 1.0f);
  return map;
}

/// The options of the accuracy run: the target settings (and the project defaults).
RadiometryOptions testOptions() {
  RadiometryOptions options;
  options.compute_volume = false;  // the volume has its own tests
  return options;
}

struct Comparison {
  double worst_seen = 0.0, worst_hidden = 0.0;
  std::string table;  // for the failure message and the log
};

/// Compares the estimate with the truth, material by material (by name). A material is "mostly
/// seen" when the probe sees at least half its area (truth.json, visible_area_fraction).
Comparison compare(const Radiometry& r, const std::vector<MaterialGroup>& groups,
                   const json& probe_truth, double tol_seen, double tol_hidden) {
  Comparison c;
  const json& visible = probe_truth["visible_area_fraction"];
  for (const json& m : truth()["materials"]) {
    const std::string name = m["name"];
    const auto it = std::find_if(groups.begin(), groups.end(),
                                 [&](const MaterialGroup& g) { return g.name == name; });
    EXPECT_NE(it, groups.end()) << "material " << name << " missing from the mesh";
    if (it == groups.end()) continue;
    const size_t index = static_cast<size_t>(it - groups.begin());
    const MaterialReflectance& est = r.reflectance.materials[index];
    if (m["emitter"].get<bool>()) {
      EXPECT_GT(est.emitter_patches, 0) << name << " should be found as an emitter";
      continue;
    }
    const glm::dvec3 albedo = vec3(m["albedo"]);
    const double seen_fraction = visible.contains(name) ? visible[name].get<double>() : 0.0;
    const bool mostly_seen = seen_fraction >= 0.5;
    double err = 0.0;
    for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(est.reflectance[k] - albedo[k]));
    (mostly_seen ? c.worst_seen : c.worst_hidden) =
        std::max(mostly_seen ? c.worst_seen : c.worst_hidden, err);
    char line[256];
    std::snprintf(line, sizeof line,
                  "  %-9s seen %4.0f%%  est %.3f %.3f %.3f  truth %.3f %.3f %.3f  err %.4f%s\n",
                  name.c_str(), 100.0 * seen_fraction, est.reflectance.r, est.reflectance.g,
                  est.reflectance.b, albedo.r, albedo.g, albedo.b, err,
                  err > (mostly_seen ? tol_seen : tol_hidden) ? "  <-- over" : "");
    c.table += line;
    EXPECT_LE(err, mostly_seen ? tol_seen : tol_hidden) << name;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(est.reflectance[k])) << name;
  }
  return c;
}

TEST(RadiometryBlender, ImportedMeshReflectancesMatchCycles) {
  Expected<RoomMesh> mesh = importRoomMesh(test::fixturePath("blender/radiometry_room/room.obj"));
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  const json& probe = truth()["probes"][0];
  const EnvironmentMap map = probeMap(probe["file"]);
  ProbePose pose;
  pose.centre_in_world = vec3(probe["position"]);
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const auto& v : mesh->mesh.vertices()) {
    const auto& p = mesh->mesh.point(v);
    lo = glm::min(lo, glm::dvec3(p[0], p[1], p[2]));
    hi = glm::max(hi, glm::dvec3(p[0], p[1], p[2]));
  }
  Expected<Radiometry> r = estimateRadiometry(*mesh, map, pose, lo, hi, testOptions());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Comparison c = compare(*r, mesh->materials, probe, 0.02, 0.05);
  std::printf("imported mesh, %d patches, %zu iterations, %.0f ms:\n%s", r->observed.patches.size(),
              r->reflectance.iterations.size(), r->timings.total_ms, c.table.c_str());
  EXPECT_TRUE(r->reflectance.converged);
  // Both lamps (and the window) are found, and the lamps lead the important lights.
  ASSERT_FALSE(r->lights.lights.empty());
  EXPECT_TRUE(r->lights.lights[0].emitter);
}

// The same room from a second probe position (a cheaper 512 x 256 render that sees the crate
// twice as well): the estimate meets the same targets, so it does not depend on where the
// photograph was taken.
TEST(RadiometryBlender, SecondProbePositionMeetsTheSameTargets) {
  Expected<RoomMesh> mesh = importRoomMesh(test::fixturePath("blender/radiometry_room/room.obj"));
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  ASSERT_GE(truth()["probes"].size(), 2u);
  const json& probe = truth()["probes"][1];
  const EnvironmentMap map = probeMap(probe["file"]);
  ProbePose pose;
  pose.centre_in_world = vec3(probe["position"]);
  const json& b = truth()["room"]["bounds"];
  const glm::dvec3 lo(b["x0"].get<double>(), b["y0"].get<double>(), 0.0);
  const glm::dvec3 hi(b["x1"].get<double>(), b["y1"].get<double>(),
                      b["ceiling_height"].get<double>());
  Expected<Radiometry> r = estimateRadiometry(*mesh, map, pose, lo, hi, testOptions());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Comparison c = compare(*r, mesh->materials, probe, 0.02, 0.05);
  std::printf("second probe, %d patches, %zu iterations, %.0f ms:\n%s", r->observed.patches.size(),
              r->reflectance.iterations.size(), r->timings.total_ms, c.table.c_str());
}

/// The room as a user models it: calibration lines, floor, ceiling, walls from floor-edge
/// picks, the door, window and lamps as rectangles and the furniture as boxes, every pick the
/// exact direction from the probe to the true corner; scale from the floor-to-ceiling height.

TEST(RadiometryBlender, ModelledRoomReflectancesMatchCycles) {
  const Project project = test::modelledBlenderRoom(truth());
  Expected<RoomSolution> solution = solveRoom(project.roomInputs());
  ASSERT_TRUE(solution.ok()) << solution.error().message;
  Expected<RoomMesh> mesh = buildRoomMesh(*solution, project.primitives, project.materials);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  const json& probe = truth()["probes"][0];
  const EnvironmentMap map = probeMap(probe["file"]);
  ProbePose pose;
  pose.centre_in_world = probeCentre(*solution);
  pose.world_from_probe = solution->world_from_probe;
  const json& b = truth()["room"]["bounds"];
  const glm::dvec3 lo(b["x0"].get<double>(), b["y0"].get<double>(), 0.0);
  const glm::dvec3 hi(b["x1"].get<double>(), b["y1"].get<double>(),
                      b["ceiling_height"].get<double>());
  Expected<Radiometry> r = estimateRadiometry(*mesh, map, pose, lo, hi, testOptions());
  ASSERT_TRUE(r.ok()) << r.error().message;
  // Exact picks give the exact room (to solver precision), so the same targets hold.
  const Comparison c = compare(*r, mesh->materials, probe, 0.02, 0.05);
  std::printf("modelled room, %d patches, %zu iterations, %.0f ms:\n%s", r->observed.patches.size(),
              r->reflectance.iterations.size(), r->timings.total_ms, c.table.c_str());
}

}  // namespace
}  // namespace relume
