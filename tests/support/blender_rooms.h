#pragma once
// The Blender radiometry room (tests/fixtures/blender/radiometry_room, its truth.json) modelled
// the way a user models it: lines, floor, ceiling and walls of a synthetic room seen from the
// probe, then the truth's rectangles and boxes picked at their exact corners, with the truth's
// albedos as materials. Shared by the radiometry and the render-mode comparisons with Cycles
// (header-only).
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reconstruct/scene/project.h"
#include "reconstruct/scene/synthetic_room.h"

namespace relume::test {

/// The project (primitives and materials; picks exact) of the room in `t`, the parsed
/// radiometry_room/truth.json.
inline Project modelledBlenderRoom(const nlohmann::json& t) {
  using json = nlohmann::json;
  const auto vec3 = [](const json& j) {
    return glm::dvec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  };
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

}  // namespace relume::test
