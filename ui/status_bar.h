#pragma once
// The status bar along the bottom of the window: a message line of its own (the last tool prompt,
// refusal or action, wrapped, never cut off by the rest), and below it the modelling tool and
// project, the probe's file, format, size, dynamic range, repairs, an LDR warning, and the frame
// time.
#include <string>

namespace relume {

struct LoadedProbe;

struct StatusBarInfo {
  const LoadedProbe* probe = nullptr;  // none loaded yet
  std::string message;                 // the last failure or action, if any
  bool message_is_error = false;
  double frame_ms = 0.0;  // mean CPU time of recent frames
  std::string mode;       // the modelling tool and the project ("Line X | room.relume.json*")
};

/// One line per probe: "interior.exr | OpenEXR, half RGBA DWAB | 1024x512 | 16.2 stops | ...".
std::string probeSummary(const LoadedProbe& probe);

/// The most lines the message line wraps to (the whole message is in its tooltip).
inline constexpr float kStatusMessageMaxLines = 3.0f;

/// The bar's height for `info` in a window `width` wide (the message line included when there
/// is one), for the layout of the panels above it. Needs an ImGui frame.
float StatusBarHeight(const StatusBarInfo& info, float width);

void DrawStatusBar(const StatusBarInfo& info);

}  // namespace relume
