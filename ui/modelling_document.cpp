#include "ui/modelling_document.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <exception>

namespace relume {

ModelState modelOfProject(const Project& project) {
  ModelState model;
  model.lines = project.lines;
  model.primitives = project.primitives;
  model.scale = project.scale;
  model.materials = project.materials;
  if (model.materials.empty()) model.materials = defaultMaterialGroups();
  model.radiometry = project.radiometry;
  model.room_mesh = project.room_mesh;
  return model;
}

Project projectWithModel(Project base, const ModelState& model) {
  base.lines = model.lines;
  base.primitives = model.primitives;
  base.scale = model.scale;
  base.materials = model.materials;
  base.radiometry = model.radiometry;
  base.room_mesh = model.room_mesh;
  return base;
}

int nextLineId(const ModelState& model) {
  int id = 0;
  for (const ModelLine& line : model.lines) id = std::max(id, line.id + 1);
  return id;
}

int nextPrimitiveId(const ModelState& model) {
  int id = 0;
  for (const Primitive& p : model.primitives) id = std::max(id, p.id + 1);
  return id;
}

int findLine(const ModelState& model, int id) {
  for (size_t i = 0; i < model.lines.size(); ++i) {
    if (model.lines[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int findPrimitive(const ModelState& model, int id) {
  for (size_t i = 0; i < model.primitives.size(); ++i) {
    if (model.primitives[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int findPrimitiveOfKind(const ModelState& model, PrimitiveKind kind) {
  for (size_t i = 0; i < model.primitives.size(); ++i) {
    if (model.primitives[i].kind == kind) return static_cast<int>(i);
  }
  return -1;
}

int materialNamed(const ModelState& model, const std::string& name) {
  for (size_t i = 0; i < model.materials.size(); ++i) {
    if (model.materials[i].name == name) return static_cast<int>(i);
  }
  return 0;
}

int defaultMaterialFor(const ModelState& model, PrimitiveKind kind, const SupportRef& support) {
  switch (kind) {
    case PrimitiveKind::kFloor:
      return materialNamed(model, "floor");
    case PrimitiveKind::kCeiling:
      return materialNamed(model, "ceiling");
    case PrimitiveKind::kWall:
      return materialNamed(model, "walls");
    case PrimitiveKind::kRectangle:
      return materialNamed(model,
                           support.kind == SupportRef::Kind::kWall ? "openings" : "furniture");
    case PrimitiveKind::kBox:
      return materialNamed(model, "furniture");
  }
  return 0;
}

std::string primitiveLabel(const Primitive& primitive) {
  if (!primitive.name.empty()) return primitive.name;
  return std::string(primitiveKindName(primitive.kind)) + " " + std::to_string(primitive.id);
}

std::string deletePrimitive(ModelState& model, int id) {
  const int index = findPrimitive(model, id);
  if (index < 0) return {};
  const std::string label = primitiveLabel(model.primitives[index]);
  // What goes with it, found transitively (a box on a box on this one).
  std::vector<int> doomed = {id};
  const bool ceiling = model.primitives[index].kind == PrimitiveKind::kCeiling;
  for (size_t k = 0; k < doomed.size(); ++k) {
    for (const Primitive& p : model.primitives) {
      const bool on_it =
          (p.kind == PrimitiveKind::kRectangle || p.kind == PrimitiveKind::kBox) &&
          ((p.support.primitive_id == doomed[k] && (p.support.kind == SupportRef::Kind::kWall ||
                                                    p.support.kind == SupportRef::Kind::kBoxTop)) ||
           (k == 0 && ceiling && p.support.kind == SupportRef::Kind::kCeiling));
      if (on_it && std::find(doomed.begin(), doomed.end(), p.id) == doomed.end()) {
        doomed.push_back(p.id);
      }
    }
  }
  std::erase_if(model.primitives, [&](const Primitive& p) {
    return std::find(doomed.begin(), doomed.end(), p.id) != doomed.end();
  });
  int picks_removed = 0;
  for (Primitive& p : model.primitives) {
    std::erase_if(p.snaps, [&](const WallSnap& s) {
      return std::find(doomed.begin(), doomed.end(), s.wall_id) != doomed.end();
    });
    if (ceiling && p.kind == PrimitiveKind::kWall) {
      picks_removed += static_cast<int>(std::erase_if(
          p.picks, [](const PrimitivePick& pick) { return pick.role == PickRole::kCeilingEdge; }));
    }
  }
  std::string text = "deleted " + label;
  if (doomed.size() > 1) {
    text += " and " + std::to_string(doomed.size() - 1) + " primitive" +
            (doomed.size() > 2 ? "s" : "") + " on it";
  }
  if (picks_removed > 0) {
    text += " (and " + std::to_string(picks_removed) + " ceiling-edge pick" +
            (picks_removed > 1 ? "s" : "") + " of the walls)";
  }
  return text;
}

bool deleteLine(ModelState& model, int id) {
  return std::erase_if(model.lines, [id](const ModelLine& l) { return l.id == id; }) > 0;
}

void deleteMaterial(ModelState& model, int index) {
  if (model.materials.size() <= 1 || index < 0 ||
      index >= static_cast<int>(model.materials.size())) {
    return;
  }
  model.materials.erase(model.materials.begin() + index);
  for (Primitive& p : model.primitives) {
    if (p.material == index) {
      p.material = 0;
    } else if (p.material > index) {
      --p.material;
    }
  }
}

namespace {

// Before the first calibration, a friendlier message than the solver's first complaint.
std::string missingCalibration(const ModelState& model) {
  std::array<int, 3> per_axis{};
  for (const ModelLine& line : model.lines) ++per_axis[static_cast<int>(line.axis)];
  int axes = 0;
  for (int n : per_axis) axes += n >= 2 ? 1 : 0;
  if (axes >= 2) return {};
  return "not calibrated: draw at least two lines on each of two axes (X " +
         std::to_string(per_axis[0]) + ", Y " + std::to_string(per_axis[1]) + ", Z " +
         std::to_string(per_axis[2]) + " lines so far)";
}

}  // namespace

const RoomSolution* ModelSolver::update(const ModelState& model_in) {
  // The Estimate step's settings and an imported mesh do not change the solve: editing them
  // (a slider held for many frames) does not re-solve.
  ModelState model = model_in;
  model.radiometry = {};
  model.room_mesh.reset();
  if (solved_for_ && *solved_for_ == model) return solution();
  solved_for_ = model;
  solution_.reset();
  error_ = missingCalibration(model);
  if (!error_.empty()) return nullptr;
  const auto start = std::chrono::steady_clock::now();
  try {
    Expected<RoomSolution> solved =
        solveRoom(RoomInputs{model.lines, model.primitives, model.scale});
    if (solved) {
      solution_ = std::move(solved).value();
    } else {
      error_ = solved.error().message;
    }
  } catch (const std::exception& e) {
    // A solver precondition must not take the user's session down with it.
    error_ = std::string("solve failed: ") + e.what();
  }
  last_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ++solves_;
  return solution();
}

}  // namespace relume
