#pragma once
// The probe source (DESIGN.md section 3: "one function turns a probe description into its
// lat-long map, for the window, every subcommand and the radiometry alike"). A ProbeSource says
// which file and how to read it; readProbe() reads the image and resolves what was left open
// against it (the mapping from the image's shape, the ball's circle by detection);
// convertProbe() turns it into the lat-long map; loadProbe() does both. The window (ui/), every
// subcommand (app/) and a project's radiometry (scene/project_room.h) open probes only through
// these, so the same source gives the same map, bit for bit, wherever it is opened.
#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/base/exposure.h"
#include "reconstruct/base/image.h"
#include "reconstruct/base/progress.h"
#include "reconstruct/base/result.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/probe_mapping.h"

namespace relume {

/// A probe file and how to read it.
struct ProbeSource {
  std::filesystem::path path;
  /// Unset: guessed from the image's shape (guessMapping: 2:1 within 1 % an equirect panorama,
  /// exactly 4:3 a cube cross, anything else a mirror ball, orthographic).
  std::optional<ProbeMapping> mapping;
  /// Mirror ball or angular map: the disc in image pixels (y down). Unset: a mirror ball's is
  /// found in the image when detect_circle (the largest centred disc when none is found); an
  /// angular map's, and a mirror ball's without detect_circle, is the largest centred disc.
  std::optional<BallCircle> circle;
  bool detect_circle = true;
  float camera_fov_y_deg = 20.0f;  // perspective mirror ball: the camera's vertical field of view
  float blind_spot_deg = 20.0f;    // mirror balls: half-angle of the unusable cone behind the ball
  /// The probe's orientation, degrees: probe_from_mapping = probeFromMappingAngles(yaw, pitch,
  /// roll) = Rz(-yaw) Rx(pitch) Ry(roll) (probe_mapping.h). A positive yaw turns what the mapping
  /// sees straight ahead to the right.
  float yaw_deg = 0.0f;
  float pitch_deg = 0.0f;
  float roll_deg = 0.0f;
  /// The lat-long map's size. Width 0: defaultLatLongWidth() of the resolved geometry; height 0:
  /// width / 2.
  int latlong_width = 0;
  int latlong_height = 0;

  bool operator==(const ProbeSource&) const = default;
  /// Empty when every field is in range and they agree with each other, else what is wrong,
  /// naming the field ("circle: the radius must be positive").
  std::string check() const;
  /// True when the orientation is the identity.
  bool unrotated() const { return yaw_deg == 0.0f && pitch_deg == 0.0f && roll_deg == 0.0f; }
};

/// The largest lat-long width a source may ask for.
inline constexpr int kMaxLatLongWidth = 65536;

/// A probe image read, with the geometry its source resolved to.
struct ProbeImage {
  std::filesystem::path path;
  LoadedImage loaded;
  ProbeGeometry geometry;
  /// How each open choice was resolved, one line each: "mapping: mirrorball (guessed: the image
  /// is not 2:1 or 4:3)", "circle: centre (512.0, 511.5), radius 500.2 (detected)".
  std::vector<std::string> notes;
};

/// Reads the probe and resolves its geometry. Errors name the file: unreadable, an inconsistent
/// source (check()), a circle outside the image, a cube cross that is not 4:3.
Expected<ProbeImage> readProbe(const ProbeSource& source);

/// A lat-long width that keeps the probe's detail: the input's width for an equirect or cube
/// cross, twice the disc's diameter for a ball or angular map; even, in [64, 8192].
int defaultLatLongWidth(const ProbeGeometry& geometry);

/// The lat-long size `source` asks for from a probe of `geometry` (width, height).
std::pair<int, int> latLongSize(const ProbeSource& source, const ProbeGeometry& geometry);

/// The probe as a lat-long map of latLongSize(). An equirect with no rotation at its own size is
/// used as it is (confidence 1): resampling would only blur it. Progress runs from 0 to 1;
/// `cancel` (may be null) stops the conversion with kCancelledMessage.
Expected<EnvironmentMap> convertProbe(const ProbeImage& probe, const ProbeSource& source,
                                      const ProgressFn& progress = {},
                                      const std::atomic<bool>* cancel = nullptr);

/// A probe opened: what was read, how it was resolved, and its lat-long map.
struct LoadedProbe {
  ProbeSource source;  // as given
  ImageFormat format = ImageFormat::kExr;
  std::string details;  // the reader's, e.g. "half RGBA, DWAB compression"
  bool low_dynamic_range = false;
  RepairReport repairs;
  int image_width = 0, image_height = 0;
  ProbeGeometry geometry;          // what the source resolved to
  std::vector<std::string> notes;  // readProbe's
  EnvironmentMap map;
  ImageStats stats;            // of the lat-long map
  AutoExposure auto_exposure;  // of the lat-long map, weighted by solid angle
  double seconds = 0.0;
};

/// readProbe + convertProbe. Progress: reading (0 .. 0.1), converting (0.1 .. 1).
Expected<LoadedProbe> loadProbe(const ProbeSource& source, const ProgressFn& progress = {},
                                const std::atomic<bool>* cancel = nullptr);

/// A source that reopens `loaded` exactly, with nothing left to resolve: the mapping, the
/// circle and the lat-long size it resolved to (what a project stores).
ProbeSource resolvedSource(const LoadedProbe& loaded);

}  // namespace relume
