#pragma once
// What the subcommands share: the probe-mapping options, loading a probe and resolving its
// geometry (guessing the mapping, detecting the ball), conversion to a lat-long map, and
// rendering perspective views headless on GL with a CPU fallback.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "app/cli_args.h"
#include "reconstruct/hdr_io.h"
#include "reconstruct/image.h"
#include "reconstruct/probe_mapping.h"
#include "reconstruct/result.h"
#include "reconstruct/view_camera.h"

namespace relume {
class GlContext;
class PanoramaRenderer;
}  // namespace relume

namespace relume::cli {

/// How to read a probe image: the mapping options of `convert`, `view` and `views`.
struct MappingOptions {
  /// Unset: guessed from the image (2:1 -> equirect, else a mirror ball whose circle is detected,
  /// falling back to the inscribed circle).
  std::optional<ProbeMapping> mapping;
  std::optional<BallCircle> circle;  // --circle CX,CY,R in pixels (y down)
  bool detect_circle = false;        // --detect-circle
  float camera_fov_deg = 20.0f;      // perspective mirror ball: the camera's vertical fov
  float blind_spot_deg = 20.0f;      // mirror balls: half-angle of the invalid cone behind
  glm::vec3 rotate_deg{0.0f};        // --rotate YAW,PITCH,ROLL (see probeFromMappingAngles)

  /// Empty when consistent, else what is wrong (a usage error).
  std::string check() const;
  /// When `option` is a mapping option, consumes its value and returns true. `camera_fov_option`
  /// is the name the camera fov goes by (`convert`: --fov; `view`, whose --fov is the view's:
  /// --camera-fov).
  bool parse(const std::string& option, ArgCursor& args, const std::string& camera_fov_option);
};

/// probe_from_mapping for a probe photographed turned by yaw, pitch, roll degrees:
/// R = Rz(-yaw) * Rx(pitch) * Ry(roll), applied to native directions right to left: first roll
/// about the native forward axis (+Y; positive tilts native up towards native right, +X), then
/// pitch about +X (positive tilts forward up towards +Z), then yaw about +Z (positive turns
/// forward right, towards +X, as ViewCamera's yaw does). So with --rotate 90,0,0 what the
/// mapping sees straight ahead lands at u = 0.75 of the lat-long map.

/// A probe image with its resolved geometry and how that geometry was chosen.
struct Probe {
  std::filesystem::path path;
  LoadedImage loaded;
  ProbeGeometry geometry;
  std::vector<std::string> notes;  // e.g. "mapping: mirrorball (guessed: image is not 2:1)"
};

/// Reads the probe and resolves its geometry. Errors name the file (readImage's message) or the
/// impossible geometry (a circle outside the image).
Expected<Probe> loadProbe(const std::filesystem::path& path, const MappingOptions& options);

/// A lat-long width that keeps the probe's detail: the input's width for an equirect or cube
/// cross, twice the disc's diameter for a ball or angular map; even, in [64, 8192].
int defaultLatLongWidth(const ProbeGeometry& geometry);

/// The probe as a lat-long map of width x height (height 0: width / 2). An equirect with the
/// identity rotation at its own size is used as it is (confidence 1).
Expected<EnvironmentMap> toLatLong(const Probe& probe, int width, int height);

/// One-line report of a probe's read: "read F: EXR (half RGBA, ...), 1024 x 512".
std::string describeRead(const Probe& probe);

/// Perspective views of a lat-long map: the GL panorama pass on a headless EGL context (linear,
/// tone_map = false, float read-back), or the CPU reference (renderViewCpu) when no context can
/// be made, the renderer fails, or the CPU is asked for. note() says which and why.
class ViewRenderer {
 public:
  explicit ViewRenderer(bool force_cpu);
  ~ViewRenderer();
  ViewRenderer(const ViewRenderer&) = delete;
  ViewRenderer& operator=(const ViewRenderer&) = delete;

  /// Keeps a reference to `latlong` (which must outlive the renderer's use) and uploads it.
  void setEnvironment(const Image& latlong);
  /// Linear radiance of the view.
  Image render(const ViewCamera& camera, int width, int height);
  bool usingGl() const { return renderer_ != nullptr; }
  /// "GL: llvmpipe ..." or "CPU reference renderer (no GL context: ...)".
  const std::string& note() const { return note_; }

 private:
  void fallBackToCpu(const std::string& why);

  // Declared before renderer_ so that the renderer is destroyed while its context lives.
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<PanoramaRenderer> renderer_;
  const Image* latlong_ = nullptr;
  std::string note_;
};

/// Supersampling per axis of the CPU view: 2x2 stratified rays per pixel stand in for the GL
/// pass's mip-mapped minification.
inline constexpr int kCpuViewSamplesPerAxis = 2;

}  // namespace relume::cli
