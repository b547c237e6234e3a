#include "app/cli_probe.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"

namespace relume::cli {

namespace {

bool isDiscMapping(ProbeMapping mapping) {
  return mapping == ProbeMapping::kMirrorBallOrthographic ||
         mapping == ProbeMapping::kMirrorBallPerspective || mapping == ProbeMapping::kAngularMap;
}

std::string describeCircle(const BallCircle& circle) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << "centre (" << circle.centre.x << ", " << circle.centre.y << "), radius "
      << circle.radius;
  return out.str();
}

// A rotation by `angle` radians about a unit axis, as a 3x3 matrix.
}  // namespace

std::string MappingOptions::check() const {
  if (circle && detect_circle) return "--circle and --detect-circle exclude each other";
  if (circle && circle->radius <= 0.0f) return "--circle: the radius must be positive";
  if (mapping && !isDiscMapping(*mapping) && (circle || detect_circle)) {
    return std::string("--circle/--detect-circle apply to mirror balls and angular maps, not ") +
           mappingName(*mapping);
  }
  if (!(camera_fov_deg > 0.0f && camera_fov_deg < 180.0f)) {
    return "camera field of view must be in (0, 180) degrees";
  }
  if (!(blind_spot_deg >= 0.0f && blind_spot_deg < 180.0f)) {
    return "--blind-spot must be in [0, 180) degrees";
  }
  return {};
}

bool MappingOptions::parse(const std::string& option, ArgCursor& args,
                           const std::string& camera_fov_option) {
  if (option == "--mapping") {
    const std::string name = args.value(option);
    mapping = parseMapping(name);
    if (!mapping) {
      throw UsageError(
          "--mapping: expected equirect, mirrorball, mirrorball-perspective, angular or "
          "cubecross, got '" +
          name + "'");
    }
  } else if (option == "--circle") {
    const std::vector<float> v = parseFloatList(option, args.value(option), 3);
    circle = BallCircle{{v[0], v[1]}, v[2]};
  } else if (option == "--detect-circle") {
    args.noValue(option);
    detect_circle = true;
  } else if (option == camera_fov_option) {
    camera_fov_deg = parsePositiveFloat(option, args.value(option));
  } else if (option == "--blind-spot") {
    blind_spot_deg = parseFloat(option, args.value(option));
  } else if (option == "--rotate") {
    const std::vector<float> v = parseFloatList(option, args.value(option), 3);
    rotate_deg = glm::vec3(v[0], v[1], v[2]);
  } else {
    return false;
  }
  return true;
}

Expected<Probe> loadProbe(const std::filesystem::path& path, const MappingOptions& options) {
  Expected<LoadedImage> loaded = readImage(path);
  if (!loaded) return loaded.error();
  Probe probe;
  probe.path = path;
  probe.loaded = std::move(loaded).value();
  const int width = probe.loaded.image.width;
  const int height = probe.loaded.image.height;
  const std::string file = path.string();

  ProbeGeometry& geometry = probe.geometry;
  geometry.width = width;
  geometry.height = height;
  geometry.camera_fov_y_deg = options.camera_fov_deg;
  geometry.blind_spot_deg = options.blind_spot_deg;
  geometry.probe_from_mapping =
      probeFromMappingAngles(options.rotate_deg.x, options.rotate_deg.y, options.rotate_deg.z);

  bool detect = options.detect_circle;
  if (options.mapping) {
    geometry.mapping = *options.mapping;
    probe.notes.push_back(std::string("mapping: ") + mappingName(geometry.mapping));
  } else {
    geometry.mapping = guessMapping(width, height);
    const char* why = geometry.mapping == ProbeMapping::kEquirect ? "the image is 2:1"
                      : geometry.mapping == ProbeMapping::kCubeCross
                          ? "the image is 4:3"
                          : "the image is not 2:1 or 4:3";
    probe.notes.push_back(std::string("mapping: ") + mappingName(geometry.mapping) +
                          " (guessed: " + why + ")");
    detect = isDiscMapping(geometry.mapping) && !options.circle;
  }

  if (!isDiscMapping(geometry.mapping)) {
    if (options.circle || options.detect_circle) {
      return Error{file + ": --circle/--detect-circle need a mirror ball or angular map, but the " +
                   std::to_string(width) + " x " + std::to_string(height) + " image is read as " +
                   mappingName(geometry.mapping) + " (give --mapping mirrorball)"};
    }
    if (geometry.mapping == ProbeMapping::kCubeCross && width * 3 != height * 4) {
      return Error{file + ": a cube cross must be 4:3 (4 faces wide, 3 tall), not " +
                   std::to_string(width) + " x " + std::to_string(height)};
    }
  } else if (options.circle) {
    const BallCircle& c = *options.circle;
    const bool centre_inside = c.centre.x >= 0.0f && c.centre.y >= 0.0f &&
                               c.centre.x <= static_cast<float>(width) &&
                               c.centre.y <= static_cast<float>(height);
    if (!centre_inside || c.radius <= 0.0f ||
        c.radius > static_cast<float>(std::max(width, height))) {
      return Error{file + ": the circle (" + describeCircle(c) + ") lies outside the " +
                   std::to_string(width) + " x " + std::to_string(height) + " image"};
    }
    geometry.circle = c;
    probe.notes.push_back("circle: " + describeCircle(c) + " (given)");
  } else if (detect) {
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
    return Error{file + ": " + problem};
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

Expected<EnvironmentMap> toLatLong(const Probe& probe, int width, int height) {
  const Image& image = probe.loaded.image;
  const int out_height = height > 0 ? height : std::max(1, width / 2);
  EnvironmentMap map;
  if (probe.geometry.mapping == ProbeMapping::kEquirect &&
      probe.geometry.probe_from_mapping == glm::mat3(1.0f) && width == image.width &&
      out_height == image.height) {
    map.radiance = image;
    map.confidence = ScalarImage(width, out_height, 1.0f);
  } else {
    ConvertOptions options;
    options.width = width;
    options.height = out_height;
    Expected<EnvironmentMap> converted = convertToLatLong(image, probe.geometry, options);
    if (!converted) {
      const std::string file = probe.path.string();
      const std::string& message = converted.error().message;
      return Error{message.find(file) == std::string::npos ? file + ": " + message : message};
    }
    map = std::move(converted).value();
  }
  map.low_dynamic_range = probe.loaded.low_dynamic_range;
  return map;
}

std::string describeRead(const Probe& probe) {
  std::ostringstream out;
  out << "read " << probe.path.string() << ": " << formatName(probe.loaded.format);
  if (!probe.loaded.details.empty()) out << " (" << probe.loaded.details << ")";
  out << ", " << probe.loaded.image.width << " x " << probe.loaded.image.height;
  return out.str();
}

ViewRenderer::ViewRenderer(bool force_cpu) {
  if (force_cpu) {
    note_ = "CPU reference renderer (--cpu)";
    return;
  }
  Expected<std::unique_ptr<GlContext>> context = createHeadlessContext();
  if (!context) {
    fallBackToCpu("no GL context: " + context.error().message);
    return;
  }
  context_ = std::move(context).value();
  try {
    context_->makeCurrent();
    renderer_ = std::make_unique<PanoramaRenderer>();
    note_ = "GL: " + context_->description();
  } catch (const std::exception& e) {
    fallBackToCpu(std::string("GL renderer failed: ") + e.what());
  }
}

ViewRenderer::~ViewRenderer() {
  if (context_) context_->makeCurrent();
  renderer_.reset();
}

void ViewRenderer::fallBackToCpu(const std::string& why) {
  if (context_) context_->makeCurrent();
  renderer_.reset();
  context_.reset();
  note_ = "CPU reference renderer (" + why + ")";
}

void ViewRenderer::setEnvironment(const Image& latlong) {
  latlong_ = &latlong;
  if (!renderer_) return;
  context_->makeCurrent();
  if (const Status status = renderer_->setEnvironment(latlong); !status) {
    fallBackToCpu("uploading the map failed: " + status.message());
  }
}

Image ViewRenderer::render(const ViewCamera& camera, int width, int height) {
  RELUME_REQUIRE(latlong_ != nullptr, "setEnvironment first");
  if (renderer_) {
    try {
      context_->makeCurrent();
      RenderTarget target(width, height, ColorFormat::kRgba32F);
      target.bind();
      PanoramaView view;
      view.camera = camera;
      view.tone_map = false;  // linear radiance; tone mapping happens on export
      renderer_->draw(view, width, height);
      Image image = target.readback();
      if (const std::string errors = takeGlErrors("panorama view"); !errors.empty()) {
        fallBackToCpu(errors);
      } else {
        return image;
      }
    } catch (const std::exception& e) {
      fallBackToCpu(std::string("GL rendering failed: ") + e.what());
    }
  }
  return renderViewCpu(*latlong_, camera, width, height, kCpuViewSamplesPerAxis);
}

}  // namespace relume::cli
