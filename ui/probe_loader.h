#pragma once
// Loading a probe for the viewer: read the file, resolve the mapping options (auto mapping,
// ball detection, orientation) into a ProbeGeometry, convert to a lat-long map. Headless and
// GL-free: it runs on a background thread (BackgroundJob) and in tests.
#include <memory>
#include <optional>
#include <string>

#include <glm/mat3x3.hpp>

#include "reconstruct/hdr_io.h"
#include "reconstruct/probe_mapping.h"
#include "ui/background_job.h"
#include "ui/viewer_settings.h"

namespace relume {

struct LoadedProbe {
  ProbeSelection selection;
  ImageFormat format = ImageFormat::kExr;
  std::string details;  // the reader's, e.g. "half RGBA, DWAB compression"
  bool low_dynamic_range = false;
  RepairReport repairs;
  int probe_width = 0, probe_height = 0;
  ProbeGeometry geometry;  // what the options resolved to
  std::string notes;       // how auto options were resolved, e.g. "auto: 2:1 -> equirect"
  EnvironmentMap env;
  ImageStats stats;  // of the lat-long map
  double seconds = 0.0;
};

// The mapping guess (guessMapping) and the orientation (probeFromMappingAngles) are
// reconstruct/probe_mapping.h's, shared with the command line.

/// Resolves options against a probe image. Errors say what is wrong with them.
Expected<ProbeGeometry> resolveGeometry(const MappingOptions& options, const Image& probe,
                                        std::string* notes);

/// Reads and converts; reports progress and honours cancellation through `control` (may be null).
Expected<LoadedProbe> loadProbe(const ProbeSelection& selection, JobControl* control);

}  // namespace relume
