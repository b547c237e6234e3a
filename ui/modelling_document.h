#pragma once
// The modelling document (STYLE.md "A headless data model, a thin view"): the part of the scene
// project the modelling tools edit (calibration lines, primitives, the known distance, material
// groups) together with the viewer's settings, as one plain struct, so that every action is one
// snapshot on one undo stack. Helpers here keep the edits consistent (fresh ids, no dangling
// references after a delete) and re-solve the room when the model changes.
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/base/result.h"
#include "reconstruct/model/room_model.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/scene/augmentation.h"
#include "reconstruct/scene/project.h"
#include "ui/viewer_settings.h"

namespace relume {

/// The modelling part of a Project, with what the Estimate step reads (its settings and an
/// imported room mesh), so that editing them is undoable and saved like any other edit.
struct ModelState {
  std::vector<ModelLine> lines;
  std::vector<Primitive> primitives;
  std::optional<KnownDistance> scale;
  std::vector<MaterialGroup> materials = defaultMaterialGroups();
  RadiometrySettings radiometry;
  std::optional<ProjectRoomMesh> room_mesh;  // used instead of the primitives when set

  bool operator==(const ModelState&) const = default;
};

/// Everything the undo stack covers: the view, the model and render mode's edits. The
/// augmentation is apart from the model: moving an object changes no room, so it leaves the
/// estimate current (estimateIsStale compares the model).
struct DocumentState {
  ViewerSettings settings;
  ModelState model;
  Augmentation augmentation;  // the placed objects and the render settings (Project::augmentation)
  bool operator==(const DocumentState&) const = default;
};

/// The model of a project, and a project with `model` written into `base`.
ModelState modelOfProject(const Project& project);
Project projectWithModel(Project base, const ModelState& model);

/// An id not used by any line (resp. primitive) of `model`.
int nextLineId(const ModelState& model);
int nextPrimitiveId(const ModelState& model);

/// Index of the line (primitive) with `id`, or -1.
int findLine(const ModelState& model, int id);
int findPrimitive(const ModelState& model, int id);
/// The primitive of `kind` created first, or -1.
int findPrimitiveOfKind(const ModelState& model, PrimitiveKind kind);

/// The material group named `name`, or 0 (the groups always have at least one).
int materialNamed(const ModelState& model, const std::string& name);
/// The material group a new primitive of `kind` (on `support`) gets by default.
int defaultMaterialFor(const ModelState& model, PrimitiveKind kind, const SupportRef& support);

/// Deletes the primitive `id` and what cannot exist without it: rectangles and boxes standing on
/// it, snaps onto it, and (for the ceiling) the walls' ceiling-edge picks. Returns a description
/// ("deleted box 4 and 1 rectangle on it"), empty when there was no such primitive.
std::string deletePrimitive(ModelState& model, int id);
/// Deletes the line `id`; false when there is none.
bool deleteLine(ModelState& model, int id);

/// Deletes material group `index` (never the last one): primitives that used it take group 0,
/// later indices shift down.
void deleteMaterial(ModelState& model, int index);

/// A short name for a primitive in lists and messages: its name, else "box 4".
std::string primitiveLabel(const Primitive& primitive);

/// Re-solves the room when the model changes (solveRoom is fast for a small room, well under a
/// frame) and keeps the last result.
class ModelSolver {
 public:
  /// The solution for `model` (solved now if it differs from the last one), or null with the
  /// error in error().
  const RoomSolution* update(const ModelState& model);
  const RoomSolution* solution() const { return solution_ ? &*solution_ : nullptr; }
  const std::string& error() const { return error_; }
  /// Time of the last solve, milliseconds.
  double lastMs() const { return last_ms_; }
  int solveCount() const { return solves_; }

 private:
  std::optional<ModelState> solved_for_;
  std::optional<RoomSolution> solution_;
  std::string error_;
  double last_ms_ = 0.0;
  int solves_ = 0;
};

}  // namespace relume
