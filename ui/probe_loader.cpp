#include "ui/probe_loader.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

namespace relume {

Expected<ProbeGeometry> resolveGeometry(const MappingOptions& options, const Image& probe,
                                        std::string* notes) {
  ProbeGeometry geometry;
  geometry.width = probe.width;
  geometry.height = probe.height;
  geometry.mapping =
      options.auto_mapping ? guessMapping(probe.width, probe.height) : options.mapping;
  std::string note;
  if (options.auto_mapping) {
    note = "auto mapping: " + std::string(mappingName(geometry.mapping)) + " (" +
           std::to_string(probe.width) + "x" + std::to_string(probe.height) + ")";
  }
  const bool disc = geometry.mapping == ProbeMapping::kMirrorBallOrthographic ||
                    geometry.mapping == ProbeMapping::kMirrorBallPerspective ||
                    geometry.mapping == ProbeMapping::kAngularMap;
  if (disc) {
    if (!options.auto_circle) {
      geometry.circle = options.circle;
    } else if (geometry.mapping != ProbeMapping::kAngularMap) {
      geometry.circle = detectBallCircle(probe);
      if (geometry.circle) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "; ball found at (%.1f, %.1f) r %.1f",
                      geometry.circle->centre.x, geometry.circle->centre.y,
                      geometry.circle->radius);
        note += buf;
      } else {
        note += "; no ball found, using the largest centred disc";
      }
    }
  }
  geometry.camera_fov_y_deg = options.camera_fov_y_deg;
  geometry.blind_spot_deg = options.blind_spot_deg;
  geometry.probe_from_mapping =
      probeFromMappingAngles(options.yaw_deg, options.pitch_deg, options.roll_deg);
  if (const std::string problem = geometry.check(); !problem.empty()) {
    return Error{"mapping options: " + problem};
  }
  if (notes) *notes = note;
  return geometry;
}

Expected<LoadedProbe> loadProbe(const ProbeSelection& selection, JobControl* control) {
  const auto t0 = std::chrono::steady_clock::now();
  if (selection.path.empty()) return Error{"no probe file given"};
  if (control)
    control->setPhase("reading " + std::filesystem::path(selection.path).filename().string());
  Expected<LoadedImage> read = readImage(selection.path);
  if (!read) return read.error();
  if (control && control->cancelled()) return Error{"cancelled"};
  LoadedImage& image = read.value();

  LoadedProbe out;
  out.selection = selection;
  out.format = image.format;
  out.details = image.details;
  out.low_dynamic_range = image.low_dynamic_range;
  out.repairs = image.repairs;
  out.probe_width = image.image.width;
  out.probe_height = image.image.height;
  Expected<ProbeGeometry> geometry = resolveGeometry(selection.mapping, image.image, &out.notes);
  if (!geometry) return Error{selection.path + ": " + geometry.error().message};
  out.geometry = geometry.value();

  const MappingOptions& m = selection.mapping;
  const int width = m.output_width > 0                                ? m.output_width
                    : out.geometry.mapping == ProbeMapping::kEquirect ? image.image.width
                                                                      : 2048;
  const bool identity = m.yaw_deg == 0.0f && m.pitch_deg == 0.0f && m.roll_deg == 0.0f;
  if (out.geometry.mapping == ProbeMapping::kEquirect && identity && width == image.image.width &&
      image.image.height * 2 == image.image.width) {
    // Already the lat-long convention at the requested size: resampling would only blur.
    out.env.radiance = std::move(image.image);
    out.env.confidence = ScalarImage(out.env.radiance.width, out.env.radiance.height, 1.0f);
    out.env.low_dynamic_range = out.low_dynamic_range;
  } else {
    if (control) control->setPhase("converting to lat-long");
    ConvertOptions options;
    options.width = width;
    if (control) {
      options.on_progress = [control](float f) { control->setProgress(f); };
      options.cancel = control->cancelFlag();
    }
    Expected<EnvironmentMap> env = convertToLatLong(image.image, out.geometry, options);
    if (!env) return Error{selection.path + ": " + env.error().message};
    out.env = std::move(env.value());
    out.env.low_dynamic_range = out.low_dynamic_range;
  }
  if (control && control->cancelled()) return Error{"cancelled"};
  out.stats = computeStats(out.env.radiance);
  if (control) control->setProgress(1.0f);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace relume
