// The solve report (room_solve.h roomReportJson; docs/project-format.md, "Solve report").
#include <map>

#include <nlohmann/json.hpp>

#include "reconstruct/model/room_solve_internal.h"

namespace relume {
namespace {

using namespace room_solve_detail;

nlohmann::ordered_json vec(const glm::dvec3& v) {
  return nlohmann::ordered_json::array({v.x, v.y, v.z});
}
nlohmann::ordered_json dim(const Dimension& d) {
  return {{"metres", d.metres}, {"sigma_m", d.sigma_m}};
}
nlohmann::ordered_json matrix(const glm::dmat3& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m[0][r], m[1][r], m[2][r]});
  return rows;
}

}  // namespace

std::string roomReportJson(const RoomSolution& solution, const RoomInputs& room) {
  using json = nlohmann::ordered_json;  // fields in the documented order
  json report;
  report["format"] = "relume-solve-report";
  report["version"] = 1;
  report["world_from_probe"] = matrix(solution.world_from_probe);
  report["calibration_world_from_probe"] = matrix(solution.calibration.world_from_probe);
  report["tilt_deg"] = solution.calibration.tilt_deg;
  json axes = json::array();
  const Mat3 r = toEigen(solution.world_from_probe);
  for (int k = 0; k < 3; ++k) {
    json a;
    a["axis"] = axisName(static_cast<Axis>(k));
    a["dir_in_probe"] = vec(toGlm(Vec3(r.row(k).transpose())));
    const auto& v = solution.calibration.axes[k];
    a["given"] = v.has_value();
    if (v) {
      a["vanishing_dir_in_probe"] = vec(v->dir_in_probe);
      a["lines_used"] = v->lines_used;
      a["rms_residual_deg"] = v->rms_residual_deg;
      a["robust_sigma_deg"] = v->robust_sigma_deg;
      a["condition"] = v->condition;
      a["spread_deg"] = v->spread_deg;
      a["ill_conditioned"] = v->ill_conditioned;
    }
    a["non_orthogonality_deg"] = solution.calibration.non_orthogonality_deg[k];
    axes.push_back(a);
  }
  report["axes"] = axes;
  json scale;
  scale["kind"] = room.scale ? scaleKindName(room.scale->kind) : "none";
  scale["metres"] = room.scale ? room.scale->metres : 0.0;
  scale["metres_per_unit"] = solution.metres_per_unit;
  report["scale"] = scale;
  report["probe_height"] = dim(solution.probe_height);
  report["room"] = {{"width", dim(solution.room.width)},
                    {"length", dim(solution.room.length)},
                    {"height", dim(solution.room.height)}};
  std::map<int, const Primitive*> input;
  for (const Primitive& p : room.primitives) input[p.id] = &p;
  json primitives = json::array();
  for (const SolvedPrimitive& p : solution.primitives) {
    json j;
    j["id"] = p.id;
    j["kind"] = primitiveKindName(p.kind);
    const auto it = input.find(p.id);
    j["name"] = it != input.end() ? it->second->name : "";
    j["min"] = vec(p.min);
    j["max"] = vec(p.max);
    switch (p.kind) {
      case PrimitiveKind::kFloor:
        break;
      case PrimitiveKind::kCeiling:
        j["height"] = dim(p.offset);
        break;
      case PrimitiveKind::kWall:
        j["axis"] = axisName(p.wall_axis);
        j["offset"] = dim(p.offset);
        break;
      case PrimitiveKind::kBox:
        j["size"] = {
            {"width", dim(p.size[0])}, {"depth", dim(p.size[1])}, {"height", dim(p.size[2])}};
        break;
      case PrimitiveKind::kRectangle:
        j["size"] = {{"u", dim(p.size[0])}, {"v", dim(p.size[1])}};
        j["normal"] = vec(p.normal);
        break;
    }
    if (it != input.end() &&
        (p.kind == PrimitiveKind::kBox || p.kind == PrimitiveKind::kRectangle)) {
      j["support"] = {{"kind", supportKindName(it->second->support.kind)},
                      {"id", it->second->support.primitive_id}};
    }
    primitives.push_back(j);
  }
  report["primitives"] = primitives;
  json picks = json::array();
  for (const PickResidual& p : solution.picks) {
    json j = {{"primitive_id", p.primitive_id},
              {"pick_index", p.pick_index},
              {"residual_deg", p.residual_deg},
              {"outlier", p.outlier}};
    const auto it = input.find(p.primitive_id);
    if (it != input.end() && p.pick_index < static_cast<int>(it->second->picks.size())) {
      j["role"] = pickRoleName(it->second->picks[static_cast<std::size_t>(p.pick_index)].role);
    }
    picks.push_back(j);
  }
  report["picks"] = picks;
  json lines = json::array();
  for (std::size_t i = 0; i < solution.line_residual_deg.size(); ++i) {
    json j = {{"index", i}, {"residual_deg", solution.line_residual_deg[i]}};
    if (i < room.lines.size()) {
      j["id"] = room.lines[i].id;
      j["axis"] = axisName(room.lines[i].axis);
    }
    if (i < solution.calibration.lines.size()) {
      const LineReport& l = solution.calibration.lines[i];
      j["calibration_residual_deg"] = l.residual_deg;
      j["weight"] = l.weight;
      j["likely_misassigned"] = l.likely_misassigned;
    }
    lines.push_back(j);
  }
  report["lines"] = lines;
  report["residuals"] = {{"rms_pick_deg", solution.rms_pick_residual_deg},
                         {"rms_line_deg", solution.rms_line_residual_deg},
                         {"sigma_deg", solution.sigma_deg}};
  report["iterations"] = solution.iterations;
  report["solve_ms"] = solution.solve_ms;
  report["warnings"] = solution.warnings;
  return report.dump(2) + "\n";
}

}  // namespace relume
