#pragma once
// The viewer's settings as plain structs (STYLE.md: Filament's viewer::Settings): everything an
// edit can change, so that one snapshot is one undo step.
#include <string>

#include "reconstruct/base/tonemap.h"
#include "reconstruct/probe/probe_source.h"
#include "reconstruct/probe/view_camera.h"

namespace relume {

/// Everything the undo stack covers.
struct ViewerSettings {
  ViewCamera camera;
  ToneMap tone;
  bool sharpen = false;  // show the Laplacian-sharpened display copy (paper section 3)
  float sharpen_amount = 0.5f;
  ProbeSource probe;  // which probe is shown and how it is read; empty path: none

  bool operator==(const ViewerSettings&) const = default;
};

/// The field of view range of the viewer, degrees.
inline constexpr float kMinFovDeg = 10.0f;
inline constexpr float kMaxFovDeg = 120.0f;

}  // namespace relume
