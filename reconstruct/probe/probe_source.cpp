#include "reconstruct/probe/probe_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

namespace relume {

namespace {

std::string describeCircle(const BallCircle& circle) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << "centre (" << circle.centre.x << ", " << circle.centre.y << "), radius "
      << circle.radius;
  return out.str();
}

std::string sizeText(int width, int height) {
  return std::to_string(width) + " x " + std::to_string(height);
}

// Prefixes `message` with the file unless it already names it.
Error namingFile(const std::filesystem::path& path, const std::string& message) {
  const std::string file = path.string();
  if (message == kCancelledMessage || message.find(file) != std::string::npos) {
    return Error{message};
  }
  return Error{file + ": " + message};
}

}  // namespace

std::string ProbeSource::check() const {
  if (path.empty()) return "no probe file given";
  if (circle) {
    if (!std::isfinite(circle->centre.x) || !std::isfinite(circle->centre.y)) {
      return "circle: the centre must be finite";
    }
    if (!(circle->radius > 0.0f) || !std::isfinite(circle->radius)) {
      return "circle: the radius must be positive";
    }
    if (mapping && !isDiscMapping(*mapping)) {
      return std::string("circle: applies to mirror balls and angular maps, not ") +
             mappingName(*mapping);
    }
  }
  if (!(camera_fov_y_deg > 0.0f && camera_fov_y_deg < 180.0f)) {
    return "camera field of view: must be in (0, 180) degrees";
  }
  if (!(blind_spot_deg >= 0.0f && blind_spot_deg < 180.0f)) {
    return "blind spot: must be in [0, 180) degrees";
  }
  if (!std::isfinite(yaw_deg) || !std::isfinite(pitch_deg) || !std::isfinite(roll_deg)) {
    return "orientation: yaw, pitch and roll must be finite";
  }
  if (latlong_width < 0 || latlong_width > kMaxLatLongWidth) {
    return "lat-long width: must be 0 (automatic) or in [1, " + std::to_string(kMaxLatLongWidth) +
           "]";
  }
  if (latlong_height < 0 || latlong_height > kMaxLatLongWidth) {
    return "lat-long height: must be 0 (half the width) or in [1, " +
           std::to_string(kMaxLatLongWidth) + "]";
  }
  return {};
}

Expected<ProbeImage> readProbe(const ProbeSource& source) {
  if (const std::string problem = source.check(); !problem.empty()) {
    return source.path.empty() ? Error{problem} : namingFile(source.path, problem);
  }
  Expected<LoadedImage> loaded = readImage(source.path);
  if (!loaded) return loaded.error();
  ProbeImage probe;
  probe.path = source.path;
  probe.loaded = std::move(loaded).value();
  const int width = probe.loaded.image.width;
  const int height = probe.loaded.image.height;

  for (const std::string& warning : probe.loaded.warnings) {
    probe.notes.push_back("warning: " + warning);
  }
  ProbeGeometry& geometry = probe.geometry;
  geometry.width = width;
  geometry.height = height;
  geometry.camera_fov_y_deg = source.camera_fov_y_deg;
  geometry.blind_spot_deg = source.blind_spot_deg;
  geometry.probe_from_mapping =
      probeFromMappingAngles(source.yaw_deg, source.pitch_deg, source.roll_deg);

  if (source.mapping) {
    geometry.mapping = *source.mapping;
    probe.notes.push_back(std::string("mapping: ") + mappingName(geometry.mapping));
  } else {
    geometry.mapping = guessMapping(width, height);
    const char* why = geometry.mapping == ProbeMapping::kEquirect ? "the image is 2:1"
                      : geometry.mapping == ProbeMapping::kCubeCross
                          ? "the image is 4:3"
                          : "the image is not 2:1 or 4:3";
    probe.notes.push_back(std::string("mapping: ") + mappingName(geometry.mapping) +
                          " (guessed: " + why + ")");
  }

  if (!isDiscMapping(geometry.mapping)) {
    if (source.circle) {
      return namingFile(source.path, "a circle needs a mirror ball or angular map, but the " +
                                         sizeText(width, height) + " image is read as " +
                                         mappingName(geometry.mapping) +
                                         " (give the mapping mirrorball)");
    }
    if (geometry.mapping == ProbeMapping::kCubeCross && width * 3 != height * 4) {
      return namingFile(source.path, "a cube cross must be 4:3 (4 faces wide, 3 tall), not " +
                                         sizeText(width, height));
    }
  } else if (source.circle) {
    const BallCircle& c = *source.circle;
    const bool centre_inside = c.centre.x >= 0.0f && c.centre.y >= 0.0f &&
                               c.centre.x <= static_cast<float>(width) &&
                               c.centre.y <= static_cast<float>(height);
    if (!centre_inside || c.radius > static_cast<float>(std::max(width, height))) {
      return namingFile(source.path, "the circle (" + describeCircle(c) + ") lies outside the " +
                                         sizeText(width, height) + " image");
    }
    geometry.circle = c;
    probe.notes.push_back("circle: " + describeCircle(c) + " (given)");
  } else if (source.detect_circle && geometry.mapping != ProbeMapping::kAngularMap) {
    if (std::optional<BallCircle> found = detectBallCircle(probe.loaded.image)) {
      geometry.circle = *found;
      probe.notes.push_back("circle: " + describeCircle(*found) + " (detected)");
    } else {
      probe.notes.push_back("circle: " + describeCircle(geometry.effectiveCircle()) +
                            " (no ball detected: using the inscribed circle)");
    }
  } else {
    probe.notes.push_back("circle: " + describeCircle(geometry.effectiveCircle()) +
                          " (the inscribed circle)");
  }

  if (const std::string problem = geometry.check(); !problem.empty()) {
    return namingFile(source.path, problem);
  }
  return probe;
}

int defaultLatLongWidth(const ProbeGeometry& geometry) {
  int width = geometry.width;
  if (isDiscMapping(geometry.mapping)) {
    width = static_cast<int>(std::lround(4.0f * geometry.effectiveCircle().radius));
  }
  return std::clamp(width + (width & 1), 64, 8192);
}

std::pair<int, int> latLongSize(const ProbeSource& source, const ProbeGeometry& geometry) {
  int width = source.latlong_width > 0 ? source.latlong_width : defaultLatLongWidth(geometry);
  if (source.latlong_width == 0 && source.latlong_height > 0) width = 2 * source.latlong_height;
  const int height = source.latlong_height > 0 ? source.latlong_height : std::max(1, width / 2);
  return {width, height};
}

Expected<EnvironmentMap> convertProbe(const ProbeImage& probe, const ProbeSource& source,
                                      const ProgressFn& progress, const std::atomic<bool>* cancel) {
  const Image& image = probe.loaded.image;
  const auto [width, height] = latLongSize(source, probe.geometry);
  EnvironmentMap map;
  if (!reportProgress(progress, 0.0, "converting to lat-long")) return Error{kCancelledMessage};
  if (probe.geometry.mapping == ProbeMapping::kEquirect && source.unrotated() &&
      width == image.width && height == image.height) {
    map.radiance = image;
    map.confidence = ScalarImage(width, height, 1.0f);
  } else {
    // The conversion reports from its worker threads; a refusal from `progress` becomes the
    // cancel flag it polls.
    std::atomic<bool> refused{false};
    ConvertOptions options;
    options.width = width;
    options.height = height;
    options.cancel = &refused;
    if (progress || cancel) {
      options.on_progress = [&](float fraction) {
        if ((cancel && cancel->load()) ||
            (progress && !progress(fraction, "converting to lat-long"))) {
          refused.store(true);
        }
      };
    }
    if (cancel && cancel->load()) return Error{kCancelledMessage};
    Expected<EnvironmentMap> converted = convertToLatLong(image, probe.geometry, options);
    if (!converted && refused.load()) return Error{kCancelledMessage};
    if (!converted) return namingFile(probe.path, converted.error().message);
    map = std::move(converted).value();
  }
  map.low_dynamic_range = probe.loaded.low_dynamic_range;
  if ((cancel && cancel->load()) || !reportProgress(progress, 1.0, "converting to lat-long")) {
    return Error{kCancelledMessage};
  }
  return map;
}

Expected<LoadedProbe> loadProbe(const ProbeSource& source, const ProgressFn& progress,
                                const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  const std::string reading = "reading " + source.path.filename().string();
  if (!reportProgress(progress, 0.0, reading)) return Error{kCancelledMessage};
  Expected<ProbeImage> read = readProbe(source);
  if (!read) return read.error();
  if ((cancel && cancel->load()) || !reportProgress(progress, 0.1, reading)) {
    return Error{kCancelledMessage};
  }
  const ProbeImage& probe = read.value();
  ProgressFn converting;
  if (progress) {
    converting = [&progress](double fraction, std::string_view stage) {
      return progress(0.1 + 0.9 * fraction, stage);
    };
  }
  Expected<EnvironmentMap> map = convertProbe(probe, source, converting, cancel);
  if (!map) return map.error();

  LoadedProbe out;
  out.source = source;
  out.format = probe.loaded.format;
  out.details = probe.loaded.details;
  out.low_dynamic_range = probe.loaded.low_dynamic_range;
  out.repairs = probe.loaded.repairs;
  out.image_width = probe.loaded.image.width;
  out.image_height = probe.loaded.image.height;
  out.geometry = probe.geometry;
  out.notes = probe.notes;
  out.map = std::move(map).value();
  out.stats = computeStats(out.map.radiance, out.low_dynamic_range);
  out.auto_exposure = autoExposure(out.map.radiance, true);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

ProbeSource resolvedSource(const LoadedProbe& loaded) {
  ProbeSource source = loaded.source;
  source.mapping = loaded.geometry.mapping;
  source.circle = loaded.geometry.circle;
  source.detect_circle = false;  // nothing left to find: the circle or the inscribed disc
  source.latlong_width = loaded.map.radiance.width;
  source.latlong_height = loaded.map.radiance.height;
  return source;
}

}  // namespace relume
