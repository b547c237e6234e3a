#pragma once
// `relume render PROJECT OUT [--view YAW,PITCH,FOV | --panorama] [--size WxH] [--lights N]
// [--mode fast|accurate] [--shadow-scale N] [--before] [--object FILE@X,Y,Z[,YAW[,SCALE]]] [--sphere ...]
// [--box ...]`: what render mode shows, headless (render/augment_renderer.h): the project's
// photograph with its virtual objects (the project's augmentation and any given here), lit by
// the room, with their shadows on the real surfaces.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/cli_args.h"
#include "app/cli_options.h"
#include "reconstruct/probe/view_camera.h"
#include "reconstruct/scene/augmentation.h"

namespace relume::cli {

struct RenderProjectArgs {
  std::filesystem::path project, output;
  std::optional<ViewCamera> view;  // unset: the project's last view
  bool panorama = false;
  std::optional<glm::ivec2> size;  // unset: 960x540, a panorama the probe map's size
  std::optional<int> lights;       // unset: the project's
  std::optional<ShadingMode> mode;
  std::optional<int> shadow_scale;  // unset: the project's
  bool before = false;
  int frames = 2;  // rendered; the timings printed are the median of all but the first
  /// Objects given here, in the room's frame, added to the project's.
  std::vector<PlacedObject> objects;
  std::vector<std::pair<std::string, std::string>> object_texts;  // option, as given
  double metres_per_unit = 1.0;                                   // for the --object files
  std::optional<UpAxis> up;  // for the --object files; unset: Z
  std::optional<float> exposure;
  bool no_cache = false;
  bool quiet = false;

  static const CommandSpec<RenderProjectArgs>& spec();
};

/// "FILE@X,Y,Z[,YAW[,SCALE]]", "R@X,Y,Z[,ALBEDO]", "WxDxH@X,Y,Z[,YAW[,ALBEDO]]" (ALBEDO one
/// grey value or R:G:B in [0, 1]); throws UsageError naming `option` and what is wrong.
PlacedObject parseFileObject(const std::string& option, const std::string& text);
PlacedObject parseSphereObject(const std::string& option, const std::string& text);
PlacedObject parseBoxObject(const std::string& option, const std::string& text);

/// Renders; 0, or 1 when the project, its probe, its room, an object or the GL context fails
/// (named).
int runRender(const RenderProjectArgs& args);

}  // namespace relume::cli
