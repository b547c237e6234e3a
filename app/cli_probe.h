#pragma once
// What the subcommands share: the probe-mapping options, loading a probe and resolving its
// geometry (guessing the mapping, detecting the ball), conversion to a lat-long map, and
// rendering perspective views headless on GL with a CPU fallback.
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "app/cli_args.h"
#include "app/cli_options.h"
#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/probe_mapping.h"
#include "reconstruct/probe/probe_source.h"
#include "reconstruct/probe/view_camera.h"

namespace relume {
class GlContext;
class PanoramaRenderer;
}  // namespace relume

namespace relume::cli {

/// What the probe options of `convert`, `view` and `views` parse into: a ProbeSource
/// (reconstruct/probe/probe_source.h), and which circle options were given (they exclude each
/// other, which the source alone cannot tell).
struct ProbeArgs {
  ProbeSource source;
  bool circle_given = false;  // --circle CX,CY,R
  bool detect_given = false;  // --detect-circle or --circle detect
};

/// The probe mapping options (--mapping, --circle, --detect-circle, --camera-fov, --blind-spot,
/// --rotate), checked by checkProbeArgs.
OptionGroup<ProbeArgs> probeOptions();
/// `convert`'s --width and --height: the source's lat-long size (0: automatic).
OptionGroup<ProbeArgs> latLongSizeOptions();
/// Empty when the options agree, else the usage problem: the circle options that exclude each
/// other, or ProbeSource::check()'s message with the field named by its option ("blind spot:
/// must be in [0, 180) degrees" reads "--blind-spot: must be in [0, 180) degrees").
std::string checkProbeArgs(const ProbeArgs& args);

/// The named mappings of a --mapping or --to option, by mappingName().
std::vector<std::pair<std::string, ProbeMapping>> mappingChoices(
    std::initializer_list<ProbeMapping> mappings);

/// One-line report of a probe's read: "read F: EXR (half RGBA, ...), 1024 x 512".
std::string describeRead(const ProbeImage& probe);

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
