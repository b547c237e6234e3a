#pragma once
// Probe mappings: each format is one direction <-> pixel function pair (DESIGN.md section 4),
// and conversion of any of them to a filtered lat-long environment map with a confidence channel.
//
// Every mapping has a native frame; `probe_from_mapping` (a rotation, identity by default) takes
// it to the probe frame of reconstruct/probe/latlong.h (+Z up, +Y forward). Native frames:
//  - kEquirect: the lat-long convention itself.
//  - kMirrorBall*: the camera looks at the ball along native +Y; image right is native +X and
//    image up native +Z. The ball's centre pixel reflects native -Y (back towards the camera);
//    its rim reflects +Y, the blind spot directly behind the ball.
//  - kAngularMap (Debevec's light probe angular map): the centre looks along native -Y as a
//    mirror ball's would; the radius r in [0,1] of the disc is proportional to the angle from -Y
//    (r = 1 is +Y, 180 degrees).
//  - kCubeCross: a horizontal cross 4 faces wide and 3 tall (faces of size s, image 4s x 3s):
//    row 1 holds -X, +Y(forward), +X, -Y left to right; +Z (up) above +Y, -Z below it.
//    Unused cells are not part of the mapping.
#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"

namespace relume {

enum class ProbeMapping {
  kEquirect,
  kMirrorBallOrthographic,
  kMirrorBallPerspective,
  kAngularMap,
  kCubeCross,
};
const char* mappingName(ProbeMapping mapping);  // "equirect", "mirrorball",
                                                // "mirrorball-perspective", "angular", "cubecross"
std::optional<ProbeMapping> parseMapping(const std::string& name);
/// True for the mappings that image a disc (mirror balls, angular map).
bool isDiscMapping(ProbeMapping mapping);

/// The mapping an image's shape suggests: 2:1 (within 1 %) an equirect panorama, exactly 4:3 a
/// cube cross, anything else a photograph of a mirror ball (orthographic model).
ProbeMapping guessMapping(int width, int height);

/// The probe orientation `probe_from_mapping` from angles in degrees, Rz(-yaw) Rx(pitch) Ry(roll):
/// applied to a direction, first roll about forward (+Y), then pitch about +X (positive tilts
/// forward up), then yaw about +Z (positive turns right, as ViewCamera's yaw does).
glm::mat3 probeFromMappingAngles(float yaw_deg, float pitch_deg, float roll_deg);
/// The same rotation in double precision: the one yaw/pitch/roll convention of every frame
/// (the probe's orientation, an imported room mesh's world_from_probe, the view camera's yaw).
glm::dmat3 rotationFromYawPitchRoll(double yaw_deg, double pitch_deg, double roll_deg);

/// A disc in image pixels (continuous coordinates, y down).
struct BallCircle {
  glm::vec2 centre{0.0f};
  float radius = 0.0f;
  bool operator==(const BallCircle&) const = default;
};

struct ProbeGeometry {
  ProbeMapping mapping = ProbeMapping::kEquirect;
  int width = 0;  // the probe image's size in pixels
  int height = 0;
  /// The ball (mirror ball) or disc (angular map). Unset: the largest centred disc.
  std::optional<BallCircle> circle;
  /// kMirrorBallPerspective: vertical field of view of the pinhole camera, degrees. The camera
  /// looks through the image centre; the ball's distance follows from its image radius.
  float camera_fov_y_deg = 20.0f;
  /// Directions within this angle of the blind spot (the direction behind the ball, native +Y)
  /// are invalid for mirror balls: the rim stretches them beyond use.
  float blind_spot_deg = 20.0f;
  glm::mat3 probe_from_mapping{1.0f};

  bool operator==(const ProbeGeometry&) const = default;
  /// Empty when valid, else what is wrong (e.g. "circle radius 0").
  std::string check() const;
  /// The circle if given, else the default disc.
  BallCircle effectiveCircle() const;
};

/// Continuous pixel coordinates of a probe-frame direction, or nothing where the mapping does
/// not see it (outside the cross, beyond the ball's rim).
std::optional<glm::vec2> pixelFromDirection(const ProbeGeometry& geometry, glm::vec3 dir_in_probe);
/// Unit probe-frame direction seen at continuous pixel coordinates, or nothing outside the
/// ball/disc/cross.
std::optional<glm::vec3> directionFromPixel(const ProbeGeometry& geometry, glm::vec2 pixel);

/// A lat-long environment map (float RGB) with per-pixel confidence in [0,1]: 0 where the probe
/// did not see the direction (blind spot, outside the image), falling towards the stretched rim.
struct EnvironmentMap {
  Image radiance;
  ScalarImage confidence;
  bool low_dynamic_range = false;
};

struct ConvertOptions {
  int width = 2048;  // output lat-long size; height 0 means width / 2
  int height = 0;
  /// Supersampling cap per axis for minification; the count adapts to each pixel's footprint.
  int max_samples_per_axis = 8;
  /// Called from worker threads with the fraction done in [0,1] (may be empty).
  std::function<void(float)> on_progress;
  /// When set and becoming true, conversion stops early and returns an Error "cancelled".
  const std::atomic<bool>* cancel = nullptr;

  bool check() const { return width > 0 && height >= 0 && max_samples_per_axis >= 1; }
  int outputHeight() const { return height > 0 ? height : std::max(1, width / 2); }
};

/// Resamples a probe image to a lat-long map: footprint-adaptive supersampling with bilinear
/// taps, so neither aliasing when the map is smaller nor blockiness when larger; seam and poles
/// handled by sampling in direction space. Errors name the problem with the geometry.
Expected<EnvironmentMap> convertToLatLong(const Image& probe, const ProbeGeometry& geometry,
                                          const ConvertOptions& options = {});

/// Renders a probe image of the given mapping from a lat-long map (the inverse conversion):
/// mirror-ball fixtures, cube crosses for inspection. Pixels outside the mapping are black.
Image latLongToProbe(const Image& latlong, const ProbeGeometry& geometry);

/// Finds the mirror ball's circle in a photograph (OpenCV: edges + Hough circles, refined by a
/// least-squares circle fit). Nothing when no plausible circle is found.
std::optional<BallCircle> detectBallCircle(const Image& probe);

/// The paper's display improvement (section 3): a Laplacian-sharpened copy for the viewer,
/// I - amount * Laplacian(I), computed on log radiance so lamps do not ring; radiometry keeps
/// the unsharpened map.
Image laplacianSharpen(const Image& latlong, float amount = 0.5f);

}  // namespace relume
