#pragma once
// The view panel: exposure (with the automatic one), tone curve, field of view, yaw/pitch readout,
// the sharpened display copy (paper section 3) and reset.
#include <string>

#include "reconstruct/base/exposure.h"
#include "ui/viewer_settings.h"

namespace relume {

struct ViewPanelResult {
  /// Non-empty while a continuous control (slider drag, text field) is active: the caller merges
  /// the edits of one gesture into one undo step under this key.
  std::string merge_key;
};

/// Edits `settings` in place. `sharpen_busy`: a sharpened copy is being computed. `automatic`:
/// the shown probe's automatic exposure (null before one is shown), offered beside the slider.
ViewPanelResult DrawViewPanel(const char* title, bool* open, ViewerSettings& settings,
                              bool sharpen_busy, const AutoExposure* automatic = nullptr);

}  // namespace relume
