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

std::string ProbeArgs::check() const {
  if (circle_given && detect_given)
    return "--circle CX,CY,R and --detect-circle exclude each other";
  const ProbeSource& s = source;
  if (s.circle && s.circle->radius <= 0.0f) return "--circle: the radius must be positive";
  if (s.mapping && !isDiscMapping(*s.mapping) && (circle_given || detect_given)) {
    return std::string("--circle/--detect-circle apply to mirror balls and angular maps, not ") +
           mappingName(*s.mapping);
  }
  if (!(s.camera_fov_y_deg > 0.0f && s.camera_fov_y_deg < 180.0f)) {
    return "--camera-fov: the ball camera's field of view must be in (0, 180) degrees";
  }
  if (!(s.blind_spot_deg >= 0.0f && s.blind_spot_deg < 180.0f)) {
    return "--blind-spot must be in [0, 180) degrees";
  }
  return {};
}

bool ProbeArgs::parse(const std::string& option, ArgCursor& args) {
  if (option == "--mapping") {
    const std::string name = args.value(option);
    source.mapping = parseMapping(name);
    if (!source.mapping) {
      throw UsageError(
          "--mapping: expected equirect, mirrorball, mirrorball-perspective, angular or "
          "cubecross, got '" +
          name + "'");
    }
  } else if (option == "--circle") {
    const std::string value = args.value(option);
    if (value == "detect") {
      detect_given = true;
      source.circle.reset();
      source.detect_circle = true;
    } else if (value == "inscribed") {
      source.circle.reset();
      source.detect_circle = false;
    } else {
      const std::vector<float> v = parseFloatList(option, value, 3);
      circle_given = true;
      source.circle = BallCircle{{v[0], v[1]}, v[2]};
    }
  } else if (option == "--detect-circle") {
    args.noValue(option);
    detect_given = true;
    source.detect_circle = true;
  } else if (option == "--camera-fov") {
    source.camera_fov_y_deg = parsePositiveFloat(option, args.value(option));
  } else if (option == "--blind-spot") {
    source.blind_spot_deg = parseFloat(option, args.value(option));
  } else if (option == "--rotate") {
    const std::vector<float> v = parseFloatList(option, args.value(option), 3);
    source.yaw_deg = v[0];
    source.pitch_deg = v[1];
    source.roll_deg = v[2];
  } else {
    return false;
  }
  return true;
}

std::string describeRead(const ProbeImage& probe) {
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
