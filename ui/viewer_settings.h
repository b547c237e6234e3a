#pragma once
// The viewer's settings as plain structs (STYLE.md: Filament's viewer::Settings): everything an
// edit can change, so that one snapshot is one undo step.
#include <string>

#include "reconstruct/probe_mapping.h"
#include "reconstruct/tonemap.h"
#include "reconstruct/view_camera.h"

namespace relume {

/// How to read a probe file: the mapping (or auto), its circle and orientation, output size.
struct MappingOptions {
  bool auto_mapping = true;  // guess from the aspect ratio (see guessMapping)
  ProbeMapping mapping = ProbeMapping::kEquirect;
  bool auto_circle = true;  // mirror ball: detect the ball; angular map: the largest centred disc
  BallCircle circle;        // manual circle (pixels), used when !auto_circle
  float camera_fov_y_deg = 20.0f;  // kMirrorBallPerspective
  float blind_spot_deg = 20.0f;    // mirror balls
  float yaw_deg = 0.0f;  // probe orientation: probe_from_mapping = Rz(yaw) Rx(pitch) Ry(roll)
  float pitch_deg = 0.0f;
  float roll_deg = 0.0f;
  int output_width = 0;  // lat-long width; 0: the probe's width for equirect, else 2048

  bool operator==(const MappingOptions&) const = default;
};

/// Which probe is shown: a file and how it was mapped. Empty path: none.
struct ProbeSelection {
  std::string path;
  MappingOptions mapping;
  bool operator==(const ProbeSelection&) const = default;
};

/// Everything the undo stack covers.
struct ViewerSettings {
  ViewCamera camera;
  ToneMap tone;
  bool sharpen = false;  // show the Laplacian-sharpened display copy (paper section 3)
  float sharpen_amount = 0.5f;
  ProbeSelection probe;

  bool operator==(const ViewerSettings&) const = default;
};

/// The field of view range of the viewer, degrees.
inline constexpr float kMinFovDeg = 10.0f;
inline constexpr float kMaxFovDeg = 120.0f;

}  // namespace relume
