#pragma once
// The modelling panel: the tool bar, the calibration lines with their residuals and flags, the
// primitives with their sizes and uncertainties, the selected primitive's editor, the scale
// editor, the material groups and the solve summary. It edits a copy of the model (the viewer
// turns a difference into an undo step) and the tool options.
#include <string>

#include "ui/modelling/loupe.h"
#include "ui/modelling/modelling_tools.h"
#include "ui/modelling_document.h"

namespace relume {

struct ModellingPanelResult {
  std::string merge_key;  // a continuous control or text field being edited
  std::string message;    // an action's note for the status bar
  /// Where the Line tool's button is ("Line tool at X,Y", window pixels), for tests that hover
  /// or click it with real input.
  std::string anchor;
};

/// `solution` is the last solve of the model (null: `solve_error` says why).
ModellingPanelResult DrawModellingPanel(const char* title, bool* open, ModelState& model,
                                        ToolOptions& options, Selection& selection,
                                        const RoomSolution* solution,
                                        const std::string& solve_error, double solve_ms,
                                        LoupeSettings* loupe = nullptr);

/// The solve summary as text lines (tilt, scale, room dimensions +- sigma, RMS residuals); also
/// what the viewer announces.
std::string solveSummary(const RoomSolution& solution);

}  // namespace relume
