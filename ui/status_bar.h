#pragma once
// The status bar along the bottom of the window: the probe's file, format, size, dynamic range,
// repairs, an LDR warning, the last message, the modelling tool and project, and the frame time.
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

void DrawStatusBar(const StatusBarInfo& info);

}  // namespace relume
