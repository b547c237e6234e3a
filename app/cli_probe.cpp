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

// ProbeSource::check() names a field; the command line names its option.
constexpr std::pair<const char*, const char*> kOptionOfField[] = {
    {"circle", "--circle"},         {"camera field of view", "--camera-fov"},
    {"blind spot", "--blind-spot"}, {"orientation", "--rotate"},
    {"lat-long width", "--width"},  {"lat-long height", "--height"},
};

std::string showList(std::initializer_list<float> values) {
  std::string out;
  for (float v : values) out += (out.empty() ? "" : ",") + showNumber(v);
  return out;
}

// --circle CX,CY,R | detect | inscribed.
Option<ProbeArgs> circleOption() {
  return {"--circle",
          "C",
          "the ball's (or angular map's) circle: CX,CY,R in pixels (y down), detect (the default "
          "for a mirror ball: found in the image, else the inscribed circle) or inscribed (the "
          "largest centred disc; the only choice besides CX,CY,R for an angular map)",
          "100,90,80",
          ValueKind::kForm,
          [](ProbeArgs& a, const std::string& value) {
            if (value == "detect") {
              a.detect_given = true;
              a.source.circle.reset();
              a.source.detect_circle = true;
            } else if (value == "inscribed") {
              a.source.circle.reset();
              a.source.detect_circle = false;
            } else {
              const std::vector<float> v = parseFloatList("--circle", value, 3);
              a.circle_given = true;
              a.source.circle = BallCircle{{v[0], v[1]}, v[2]};
            }
          },
          [](const ProbeArgs& a) {
            const ProbeSource& s = a.source;
            if (s.circle)
              return showList({s.circle->centre.x, s.circle->centre.y, s.circle->radius});
            return std::string(s.detect_circle ? "detect" : "inscribed");
          }};
}

Option<ProbeArgs> detectCircleOption() {
  return {"--detect-circle",
          "",
          "the same as --circle detect",
          "",
          ValueKind::kFlag,
          [](ProbeArgs& a, const std::string&) {
            a.detect_given = true;
            a.source.detect_circle = true;
          },
          [](const ProbeArgs& a) { return std::string(a.source.detect_circle ? "yes" : "no"); }};
}

// --rotate YAW,PITCH,ROLL.
Option<ProbeSource> rotateOption() {
  return {"--rotate",
          "Y,P,R",
          "the probe's orientation in degrees: probe_from_mapping = Rz(-yaw) * Rx(pitch) * "
          "Ry(roll); applied to a direction, first roll about forward (+Y, positive tilts up "
          "towards right), then pitch about +X (positive tilts forward up), then yaw about +Z "
          "(positive turns right)",
          "10,20,30",
          ValueKind::kForm,
          [](ProbeSource& s, const std::string& value) {
            const std::vector<float> v = parseFloatList("--rotate", value, 3);
            s.yaw_deg = v[0];
            s.pitch_deg = v[1];
            s.roll_deg = v[2];
          },
          [](const ProbeSource& s) {
            return showList({s.yaw_deg, s.pitch_deg, s.roll_deg});
          }};
}

}  // namespace

std::vector<std::pair<std::string, ProbeMapping>> mappingChoices(
    std::initializer_list<ProbeMapping> mappings) {
  std::vector<std::pair<std::string, ProbeMapping>> out;
  for (ProbeMapping m : mappings) out.emplace_back(mappingName(m), m);
  return out;
}

OptionGroup<ProbeArgs> probeOptions() {
  using M = ProbeMapping;
  constexpr auto kSource = &ProbeArgs::source;
  return {
      "Probe mapping options",
      {
          lift(choice("--mapping", "M",
                      "equirect | mirrorball | mirrorball-perspective | angular | cubecross "
                      "(default: guessed from the shape: 2:1 is equirect, exactly 4:3 a cube "
                      "cross, anything else a mirror ball)",
                      &ProbeSource::mapping,
                      mappingChoices({M::kEquirect, M::kMirrorBallOrthographic,
                                      M::kMirrorBallPerspective, M::kAngularMap, M::kCubeCross}),
                      "guessed", "angular"),
               kSource),
          circleOption(),
          detectCircleOption(),
          lift(number("--camera-fov", "DEG",
                      "mirrorball-perspective: the camera's vertical field of view (default "
                      "{default})",
                      &ProbeSource::camera_fov_y_deg, positive(), "30"),
               kSource),
          lift(number("--blind-spot", "DEG",
                      "half-angle of the invalid cone behind a mirror ball (default {default})",
                      &ProbeSource::blind_spot_deg, anyNumber(), "25"),
               kSource),
          lift(rotateOption(), kSource),
      },
      checkProbeArgs};
}

OptionGroup<ProbeArgs> latLongSizeOptions() {
  const OptionGroup<ProbeSource> size{
      "",
      {
          number("--width", "W",
                 "lat-long width (default: the input's width for an equirect, twice the ball's "
                 "diameter for a mirror ball or angular map)",
                 &ProbeSource::latlong_width, positive(), "300"),
          number("--height", "H", "lat-long height (default W / 2)", &ProbeSource::latlong_height,
                 positive(), "100"),
      },
      {}};
  return lift(size, &ProbeArgs::source);
}

std::string checkProbeArgs(const ProbeArgs& args) {
  if (args.circle_given && args.detect_given) {
    return "--circle CX,CY,R and --detect-circle exclude each other";
  }
  ProbeSource source = args.source;
  if (source.path.empty()) source.path = "IN";  // the file comes as a positional, read later
  const std::string problem = source.check();
  for (const auto& [field, option] : kOptionOfField) {
    const std::string prefix = std::string(field) + ": ";
    if (problem.starts_with(prefix)) return option + (": " + problem.substr(prefix.size()));
  }
  return problem;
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
