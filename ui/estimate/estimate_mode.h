#pragma once
// Estimate mode: the radiometry of the modelled (or imported) room, run as a background job with
// progress and cancel (estimate_state.h); the Estimate panel (its settings, the result, the
// important lights), the room mesh import (read off the UI thread), and the overlays of the
// result (patches, reflectances, lights) and of the imported mesh's edges.
#include <memory>
#include <optional>
#include <string>

#include "ui/estimate/estimate_panel.h"
#include "ui/estimate/estimate_state.h"
#include "ui/estimate/room_mesh_dialog.h"
#include "ui/frame_timer.h"
#include "ui/mode.h"

namespace relume {

class EstimateMode final : public ModeController {
 public:
  EstimateMode(ModeServices services, const std::filesystem::path& folder);
  const char* name() const override { return "estimate"; }

  void input(Frame& frame) override;
  void panels(Frame& frame) override;
  void update(Frame& frame) override;
  void overlay(Frame& frame, ImDrawList* background) override;
  void finish(double frame_ms) override;
  void documentReplaced(const DocumentState& doc) override;
  bool busy() const override;
  void stop() override;
  void report(EventLog& log) const override;

 private:
  void importFinished(Frame& frame, Expected<RoomMeshRead> read);

  ModeServices services_;
  Estimator estimator_;
  EstimatePanelState panel_;
  EstimatePanelResult panel_result_;  // this frame's
  RoomMeshDialogState dialog_;
  BackgroundJob<RoomMeshRead> import_job_;  // File > Import room mesh, off the UI thread
  MeshPreviewer previewer_;                 // the imported mesh's edges
  std::optional<bool> announced_stale_;     // for "estimate: stale" / "estimate: current"
  FrameTimer overlay_timer_;                // CPU time to build and record the overlay
  FrameTimer frames_with_overlay_;     // whole frames once there is a result, with patches drawn
  FrameTimer frames_without_overlay_;  // and without (overlay off)
  double overlay_ms_ = 0.0;
  int overlay_polygons_ = 0;
};

}  // namespace relume
