#pragma once
// The view panel: exposure, tone curve, field of view, yaw/pitch readout, the sharpened display
// copy (paper section 3) and reset.
#include <string>

#include "ui/viewer_settings.h"

namespace relume {

struct ViewPanelResult {
  /// Non-empty while a continuous control (slider drag, text field) is active: the caller merges
  /// the edits of one gesture into one undo step under this key.
  std::string merge_key;
};

/// Edits `settings` in place. `sharpen_busy`: a sharpened copy is being computed.
ViewPanelResult DrawViewPanel(const char* title, bool* open, ViewerSettings& settings,
                              bool sharpen_busy);

}  // namespace relume
