#pragma once
// Modelling mode: calibration lines, primitives, the scale and the material groups, edited with
// the tools (modelling_tools.h) on the photograph and in the Modelling panel, re-solved whenever
// the model changes; the solved wireframe and the tools' previews drawn over the photograph, and
// the loupe beside the cursor.
#include <optional>
#include <string>

#include "ui/mode.h"
#include "ui/modelling/loupe.h"
#include "ui/modelling/modelling_tools.h"

namespace relume {

class ModellingMode final : public ModeController {
 public:
  explicit ModellingMode(ModeServices services) : services_(services) {}
  const char* name() const override { return "modelling"; }

  void input(Frame& frame) override;
  void panels(Frame& frame) override;
  void update(Frame& frame) override;
  void overlay(Frame& frame, ImDrawList* background) override;
  void undone(const DocumentState& doc) override;
  void documentReplaced(const DocumentState& doc) override;
  std::string statusField() const override;

  const ModelSolver& solver() const { return solver_; }

 private:
  void publish(ModeShared& shared) const;

  ModeServices services_;
  ToolOptions options_;
  ToolState state_;
  Selection selection_;
  ModelSolver solver_;
  ToolFrame tool_frame_;          // this frame's tool input (its preview is drawn)
  std::string announced_solve_;   // the last solve result logged
  LoupeSettings loupe_settings_;  // the magnifier (G toggles it)
  LoupeState loupe_;              // owns a texture: lives inside the GL context's lifetime
};

/// The one-line solve result the window logs ("solved: 6 primitives, tilt 0.40 deg, ...").
std::string oneLineSolve(const ModelSolver& solver);

}  // namespace relume
