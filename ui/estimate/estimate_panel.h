#pragma once
// The Estimate panel (issue 4, "UI"): the radiometry settings (patch size, rays per patch,
// hole-filling iterations, important lights automatic or fixed, irradiance volume) and the
// imported room mesh's placement, edited on a copy of the model so that the viewer makes each
// edit one undo step; the Estimate button with the running job's progress, stage and Cancel; and
// the results: the material groups with their reflectances and standard errors, the paper's
// Table 1 (every hole-filling iteration), emitters, the important lights (hovering or selecting
// one highlights it in the view), the notes, and the overlay's options.
#include <string>

#include "ui/estimate/estimate_overlay.h"
#include "ui/estimate/estimate_state.h"
#include "ui/modelling_document.h"

namespace relume {

/// The panel's own state (not undoable: display options and the last message).
struct EstimatePanelState {
  EstimateOverlayOptions overlay;
  int selected_light = -1;  // index into the result's lights, -1: none
  std::string message;      // the last estimate's failure (or summary)
  bool message_is_error = false;
  /// Folds the settings away on the next draw (set when an estimate finishes: the results
  /// take the room; the user opens them again with a click).
  bool fold_settings = false;
};

struct EstimatePanelInput {
  bool running = false;
  float progress = 0.0f;
  std::string stage;
  const EstimateResult* result = nullptr;  // the last estimate, null: none yet
  bool stale = false;                      // the result was made for another model or probe
  std::string blocker;                     // why Estimate cannot start now ("" when it can)
  std::string mesh_error;                  // the imported mesh could not be read
  double overlay_ms = 0.0;                 // the overlay's CPU time last frame
  int overlay_polygons = 0;
};

struct EstimatePanelResult {
  bool estimate = false;     // start an estimate
  bool cancel = false;       // cancel the running one
  bool import_mesh = false;  // show File > Import room mesh...
  int hovered_light = -1;    // a light row under the mouse this frame
  std::string merge_key;     // a continuous control being edited (one undo step)
  std::string message;       // an action's note for the status bar
  /// Where the panel's main controls are, "iterations slider at X,Y; Estimate button at X,Y"
  /// (window pixels; a slider's left end), for tests that click them with real input.
  std::string anchor;
};

EstimatePanelResult DrawEstimatePanel(const char* title, bool* open, ModelState& model,
                                      EstimatePanelState& state, const EstimatePanelInput& in);

}  // namespace relume
