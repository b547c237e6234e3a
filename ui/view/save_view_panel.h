#pragma once
// "Save as": what to save (the current view, the converted lat-long map, a cube cross of it for
// inspection, or the confidence channel) and a path field; the extension picks the format
// (.png tone-mapped 8-bit, .exr/.hdr/.pfm linear).
#include <string>

#include "reconstruct/base/result.h"
#include "reconstruct/base/tonemap.h"
#include "reconstruct/probe/probe_mapping.h"
#include "reconstruct/probe/view_camera.h"

namespace relume {

class PanoramaRenderer;

enum class SaveWhat { kView, kLatLong, kCubeCross, kConfidence };

struct SaveViewState {
  SaveWhat what = SaveWhat::kView;
  int cube_face = 256;  // kCubeCross: face size in pixels (the cross is 4 x 3 faces)
  std::string path = "relume-view.png";
  std::string message;
  bool message_is_error = false;
  bool focus_path = false;  // focus the path field on the next draw (set when opened)
};

/// Returns true when the user asked to save to state.path.
bool DrawSaveViewPanel(const char* title, bool* open, SaveViewState& state);

/// Writes what `request` asks for: the view (rendered by `renderer` without the UI at width x
/// height), the lat-long map `env` (an EXR gets the confidence as alpha), a cube cross of it, or
/// its confidence. PNG is tone-mapped with `tone`; EXR/HDR/PFM stay linear. Needs a current GL
/// context for the view. Errors name the path or say that no probe is loaded.
Status saveRequested(const SaveViewState& request, const EnvironmentMap* env,
                     const PanoramaRenderer& renderer, const ViewCamera& camera,
                     const ToneMap& tone, int width, int height);

}  // namespace relume
