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
Project modelledProject() {
  const json& t = truth();
  const json& room = t["room"];
  const json& bounds = room["bounds"];
  synthetic::RoomTruth rt;
  rt.x_lo = bounds["x0"];
  rt.x_hi = bounds["x1"];
  rt.y_lo = bounds["y0"];
  rt.y_hi = bounds["y1"];
  rt.height = bounds["ceiling_height"];
  const glm::dvec3 probe = vec3(t["probes"][0]["position"]);
  // RoomTruth's world has the probe above the origin, as the Blender scene does.
  EXPECT_NEAR(probe.x, 0.0, 1e-12);
  EXPECT_NEAR(probe.y, 0.0, 1e-12);
  rt.probe_height = probe.z;
  rt.world_from_probe = glm::dmat3(1.0);
  rt.boxes.clear();
  rt.rects.clear();
  synthetic::SyntheticOptions so;
  so.scale = synthetic::SyntheticOptions::Scale::kFloorToCeiling;
  synthetic::SyntheticRoom sr(rt, so);

  Project project = sr.project();  // lines, floor (0), ceiling (1), walls 2..5, the scale
  project.materials.clear();
  std::map<std::string, int> material;
  for (const json& m : t["materials"]) {
    material[m["name"]] = static_cast<int>(project.materials.size());
    const glm::dvec3 a = m["emitter"].get<bool>() ? glm::dvec3(1.0) : vec3(m["albedo"]);
    project.materials.push_back({m["name"], glm::vec3(a)});
  }
  const std::map<std::string, int> wall_id = {
      {"wall_x0", 2}, {"wall_x1", 3}, {"wall_y0", 4}, {"wall_y1", 5}};
  for (Primitive& p : project.primitives) {
    p.material = p.kind == PrimitiveKind::kFloor     ? material.at("floor")
                 : p.kind == PrimitiveKind::kCeiling ? material.at("ceiling")
                                                     : material.at("wall");
  }
  int next_id = 10;
  for (const json& r : room["rectangles"]) {
    Primitive rect;
    rect.id = next_id++;
    rect.kind = PrimitiveKind::kRectangle;
    rect.name = r["name"];
    rect.material = material.at(r["material"]);
    const glm::dvec3 lo = vec3(r["min"]), hi = vec3(r["max"]);
    const json& s = r["support"];
    int ua = 0, va = 1;
    if (s["kind"] == "ceiling") {
      rect.support = {SupportRef::Kind::kCeiling, -1};
    } else if (s["kind"] == "floor") {
      rect.support = {SupportRef::Kind::kFloor, -1};
    } else {
      rect.support = {SupportRef::Kind::kWall, wall_id.at(s["wall"])};
      ua = s["axis"] == "x" ? 1 : 0;  // wall x = d: (u, v) = (y, z); wall y = d: (x, z)
      va = 2;
    }
    for (int k = 0; k < 4; ++k) {
      glm::dvec3 p = lo;
      p[ua] = k == 0 || k == 2 ? lo[ua] : hi[ua];
      p[va] = k == 0 || k == 3 ? lo[va] : hi[va];
      rect.picks.push_back(sr.pick(p, PickRole::kCorner, k));
    }
    project.primitives.push_back(rect);
  }
  std::map<std::string, int> box_id;
  for (const json& b : room["boxes"]) {
    Primitive box;
    box.id = next_id++;
    box_id[b["name"]] = box.id;
    box.kind = PrimitiveKind::kBox;
    box.name = b["name"];
    box.material = material.at(b["material"]);
    if (b["support"] != "floor") box.support = {SupportRef::Kind::kBoxTop, box_id.at(b["support"])};
    for (const json& w : b["flush_walls"]) box.snaps.push_back({wall_id.at(w)});
    const glm::dvec3 lo = vec3(b["min"]), hi = vec3(b["max"]);
    const auto corner = [&](int k, double z) {
      return glm::dvec3(k == 0 || k == 2 ? lo.x : hi.x, k == 0 || k == 3 ? lo.y : hi.y, z);
    };
    box.picks.push_back(sr.pick(corner(0, lo.z), PickRole::kCorner, 0));
    box.picks.push_back(sr.pick(corner(1, lo.z), PickRole::kCorner, 1));
    box.picks.push_back(sr.pick(corner(0, hi.z), PickRole::kTop, 0));
    project.primitives.push_back(box);
  }
  return project;
}

TEST(RadiometryBlender, ModelledRoomReflectancesMatchCycles) {
  const Project project = modelledProject();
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
