// Render mode's frame time against its error (issue 11, "Speed against error"): the Blender test
// room with the Cycles-rendered diffuse sphere (tests/fixtures/blender/augment), for 1 to 64
// important lights, fast and accurate shading, at 400x400 and 1280x720 while the sphere moves,
// beside Cycles' own time to reach the same shadow error on the same panorama (samples per
// pixel swept in the same run, when `blender` is installed).
//
// Error (solid-angle weighted, on the 512x256 panorama, against Cycles at 1536 samples): the mean
// absolute luminance error in the sphere's shadow region and the object's mean luminance error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <epoxy/gl.h>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bench_report.h"
#include "benchmarks.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_import.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/scene/augmentation.h"
#include "render/augment_renderer.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_scene.h"
#include "render/render_target.h"

namespace relume::bench {
namespace {

namespace fs = std::filesystem;

Image readOrThrow(const fs::path& path) {
  Expected<LoadedImage> image = readImage(path);
  if (!image) throw std::runtime_error(image.error().message);
  return std::move(image.value().image);
}

struct Regions {
  std::vector<uint8_t> object, shadow;  // per pixel
};

Regions regionsOf(const Image& mask, const Image& regions) {
  Regions r;
  r.object.resize(mask.pixels.size());
  r.shadow.resize(mask.pixels.size());
  for (size_t i = 0; i < mask.pixels.size(); ++i) {
    const float m = mask.pixels[i].x, g = regions.pixels[i].x;
    r.object[i] = m >= 0.999f ? 1 : 0;
    r.shadow[i] = (m == 0.0f && g > 0.1f && g < 0.7f) ? 1 : 0;  // 128 of the regions PNG
  }
  return r;
}

struct ErrorFigures {
  double shadow = 0.0;  // mean |Y - Y_truth| over the shadow region
  double object = 0.0;  // |mean Y / mean Y_truth - 1| over the object
};

ErrorFigures errorsOf(const Image& image, const Image& truth, const Regions& regions) {
  double w_shadow = 0.0, e_shadow = 0.0, w_object = 0.0, y_object = 0.0, t_object = 0.0;
  for (int y = 0; y < truth.height; ++y) {
    const double w = latlong::pixelSolidAngle(y, truth.width, truth.height);
    for (int x = 0; x < truth.width; ++x) {
      const size_t i = static_cast<size_t>(y) * truth.width + x;
      const double a = luminance(image.pixels[i]), b = luminance(truth.pixels[i]);
      if (regions.shadow[i]) {
        w_shadow += w;
        e_shadow += w * std::abs(a - b);
      }
      if (regions.object[i]) {
        w_object += w;
        y_object += w * a;
        t_object += w * b;
      }
    }
  }
  return {e_shadow / std::max(w_shadow, 1e-12),
          std::abs(y_object / std::max(t_object, 1e-12) - 1.0)};
}

/// `image` averaged over blocks of factor x factor pixels (its size a multiple of factor).
Image boxDownsample(const Image& image, int factor) {
  Image out(image.width / factor, image.height / factor);
  const float weight = 1.0f / static_cast<float>(factor * factor);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      glm::vec3 sum(0.0f);
      for (int dy = 0; dy < factor; ++dy) {
        for (int dx = 0; dx < factor; ++dx) {
          sum += image.pixels[static_cast<size_t>(y * factor + dy) * image.width + x * factor + dx];
        }
      }
      out.pixels[static_cast<size_t>(y) * out.width + x] = weight * sum;
    }
  }
  return out;
}

/// Cycles at `samples` per pixel: the sphere panorama rendered by the fixtures' script, and the
/// render's own seconds (without Blender's start-up). Nothing when Blender is missing or fails.
bool renderCycles(const fs::path& source, const fs::path& work, int samples, Image* image,
                  double* seconds) {
  const fs::path out = work / ("cycles-" + std::to_string(samples));
  fs::create_directories(out);
  // The script renders only the sphere when the other renders are there to reuse: a copy of the
  // committed fixtures, less the sphere's render, so that a failed render cannot pass for the
  // fixture's.
  const fs::path fixtures = source / "tests" / "fixtures" / "blender" / "augment";
  std::error_code ec;
  for (const fs::directory_entry& file : fs::directory_iterator(fixtures, ec)) {
    fs::copy_file(file.path(), out / file.path().filename(), fs::copy_options::overwrite_existing,
                  ec);
    if (ec) return false;
  }
  if (ec) return false;
  fs::remove(out / "sphere.exr", ec);
  // --python-exit-code: a failing script (a missing module) fails the command.
  const std::string command = "cd '" + source.string() +
                              "' && blender -b --factory-startup --python-exit-code 1 "
                              "-P tools/blender/make_augmentation_fixtures.py -- "
                              "--out '" +
                              out.string() + "' --samples " + std::to_string(samples) +
                              " --mask-samples 1 --only sphere > '" +
                              (out / "blender.log").string() + "' 2>&1";
  if (std::system(command.c_str()) != 0) return false;
  std::ifstream in(out / "truth.json");
  if (!in) return false;
  const nlohmann::json truth = nlohmann::json::parse(in, nullptr, false);
  if (truth.is_discarded()) return false;
  for (const nlohmann::json& r : truth["renders"]) {
    if (r["name"] == "sphere") *seconds = r["render_seconds"].get<double>();
  }
  Expected<LoadedImage> read = readImage(out / "sphere.exr");
  if (!read) return false;
  *image = std::move(read.value().image);
  return *seconds > 0.0;
}

/// Seconds Cycles needs for `error`, log-log interpolated along its sweep (samples ascending);
/// negative when even its largest sample count does not reach it.
double cyclesSecondsFor(double error, const std::vector<std::pair<double, double>>& sweep) {
  if (sweep.empty()) return -1.0;
  if (error >= sweep.front().second) return sweep.front().first;
  for (size_t i = 1; i < sweep.size(); ++i) {
    const auto [t0, e0] = sweep[i - 1];
    const auto [t1, e1] = sweep[i];
    if (error >= e1) {
      const double f = (std::log(error) - std::log(e0)) / (std::log(e1) - std::log(e0));
      return std::exp(std::log(t0) + f * (std::log(t1) - std::log(t0)));
    }
  }
  return -1.0;
}

}  // namespace

std::string benchAugment(const BenchContext& context) {
  const fs::path fixtures = context.source_dir / "tests" / "fixtures" / "blender";
  const nlohmann::json truth = [&] {
    std::ifstream in(fixtures / "augment" / "truth.json");
    return nlohmann::json::parse(in);
  }();
  Expected<RoomMesh> mesh = importRoomMesh(fixtures / "radiometry_room" / "room.obj");
  if (!mesh) throw std::runtime_error(mesh.error().message);
  EnvironmentMap map;
  map.radiance = readOrThrow(fixtures / "augment" / "empty.exr");
  map.confidence = ScalarImage(map.radiance.width, map.radiance.height, 1.0f);
  const Image cycles_truth = readOrThrow(fixtures / "augment" / "sphere.exr");
  const Regions regions = regionsOf(readOrThrow(fixtures / "augment" / "sphere_mask.exr"),
                                    readOrThrow(fixtures / "augment" / "sphere_regions.png"));
  ProbePose pose;
  const auto& p = truth["probe"]["position_m"];
  pose.centre_in_world = glm::dvec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const auto& v : mesh->mesh.vertices()) {
    const auto& q = mesh->mesh.point(v);
    lo = glm::min(lo, glm::dvec3(q[0], q[1], q[2]));
    hi = glm::max(hi, glm::dvec3(q[0], q[1], q[2]));
  }
  // Up to 64 lights: every emitter patch a candidate (no clustering), so the count can reach it.
  RadiometryOptions options;
  options.lights.cluster = false;
  options.lights.count = 64;
  options.lights.max_count = 64;
  Expected<Radiometry> radiometry = estimateRadiometry(*mesh, map, pose, lo, hi, options);
  if (!radiometry) throw std::runtime_error(radiometry.error().message);

  auto gl = createHeadlessContext();
  if (!gl) throw std::runtime_error(gl.error().message);
  const std::string device = (*gl)->description();
  auto scene = RenderScene::build(*mesh, *radiometry, map.radiance, pose);
  if (!scene) throw std::runtime_error(scene.error().message);
  const nlohmann::json& sphere = truth["objects"][0];
  const auto& sp = sphere["position_m"];
  const glm::vec3 at(sp[0].get<float>(), sp[1].get<float>(), sp[2].get<float>());
  const ObjectMesh sphere_mesh =
      makeSphereObject(sphere["source"]["radius_m"].get<double>(), glm::vec3(0.6f), 64);
  auto gpu = ObjectGpuMesh::upload(sphere_mesh);
  if (!gpu) throw std::runtime_error(gpu.error().message);
  AugmentRenderer renderer;
  PanoramaRenderer viewer;
  if (Status s = viewer.setEnvironment(map.radiance); !s) throw std::runtime_error(s.message());
  // The camera at the probe, looking at the sphere.
  const glm::vec3 d = glm::normalize(at + glm::vec3(0, 0, 0.25f) - glm::vec3(pose.centre_in_world));
  ViewCamera camera;
  camera.yaw_deg = glm::degrees(std::atan2(d.x, d.y));
  camera.pitch_deg = glm::degrees(std::asin(d.z));
  camera.fov_y_deg = 70.0f;

  const std::vector<int> light_counts =
      context.quick ? std::vector<int>{1, 8, 32} : std::vector<int>{1, 2, 4, 8, 16, 32, 64};
  const int lights_found = (*scene)->lightCount();
  // What is measured: the default (soft shadows, the shadow layer's scale automatic: 1/2 at
  // 400x400, 1/3 at 1280x720) for every light count; at 32 lights also the shadow layer at full,
  // half and quarter resolution, and hard shadows (each light a point at its centre, one
  // shadow-map tap: the straightforward method's shadows, without its stencil volumes) as the
  // baseline of the error.
  struct Config {
    ShadingMode mode;
    int lights;
    int shadow_scale;
    bool soft;
  };
  std::vector<Config> configs;
  for (ShadingMode mode : {ShadingMode::kFast, ShadingMode::kAccurate}) {
    for (int n : light_counts) {
      if (n > lights_found) continue;
      configs.push_back({mode, n, 0, true});
      if (n == std::min(32, lights_found)) {
        configs.push_back({mode, n, 1, true});
        configs.push_back({mode, n, 2, true});
        configs.push_back({mode, n, 4, true});
        configs.push_back({mode, n, 0, false});
      }
    }
  }
  const glm::ivec2 sizes[2] = {{400, 400}, {1280, 720}};
  const auto shadowsName = [&](const Config& c) {
    std::string name =
        std::string(c.soft ? "soft" : "hard (baseline)") + ", " + shadowScaleName(c.shadow_scale);
    if (c.shadow_scale == 0) {
      name += " (" + shadowScaleName(resolvedShadowScale(0, camera.focalPixels(sizes[0].y))) +
              " at 400x400, " +
              shadowScaleName(resolvedShadowScale(0, camera.focalPixels(sizes[1].y))) +
              " at 1280x720)";
    }
    return name;
  };
  struct Row {
    Config config;
    ErrorFigures error;
    ErrorFigures error_720;     // at about the 1280x720 view's pixels a degree
    double ms[2] = {0.0, 0.0};  // 400x400, 1280x720
    // While the view turns instead (a new camera every frame: nothing of the view kept); measured
    // at 32 lights, else negative.
    double turning_ms[2] = {-1.0, -1.0};
    AugmentTimings stages;  // the last 400x400 frame's GPU stages
  };
  std::vector<Row> rows;
  const int frames = context.quick ? 4 : 12;
  // The error at about the 400x400 view's angular resolution (5.7 pixels a degree; the 512x256
  // panorama has 1.4): the panorama rendered 4x larger, averaged down to Cycles' pixels.
  // And at about the 1280x720 view's (10 pixels a degree): 7x larger, where the automatic shadow
  // scale is 1/3 as in that view.
  constexpr int kErrorSupersampling = 4, kErrorSupersampling720 = 7;
  const auto panoramaErrors = [&](const AugmentSettings& settings, int factor) {
    const int width = factor * map.radiance.width, height = factor * map.radiance.height;
    RenderTarget panorama(width, height);
    panorama.bind();
    const std::vector<AugmentObject> still = {{gpu->get(), glm::translate(glm::mat4(1.0f), at)}};
    renderer.drawPanorama(**scene, still, settings, width, height);
    return errorsOf(boxDownsample(panorama.readback(), factor), cycles_truth, regions);
  };
  for (const Config& config : configs) {
    AugmentSettings settings;
    settings.lights = config.lights;
    settings.mode = config.mode;
    settings.shadow_scale = config.shadow_scale;
    settings.soft_shadows = config.soft;
    Row row{config, {}, {}, {0.0, 0.0}, {-1.0, -1.0}, {}};
    row.error = panoramaErrors(settings, kErrorSupersampling);
    row.error_720 = panoramaErrors(settings, kErrorSupersampling720);
    // The frame time while the sphere moves (a drag: a new position every frame).
    for (int s = 0; s < 2; ++s) {
      RenderTarget target(sizes[s].x, sizes[s].y, ColorFormat::kRgba16F);
      PanoramaView view;
      view.camera = camera;
      view.tone_map = false;
      int frame = 0;
      // Seconds for `frames` frames, the view's yaw turning by up to turn_deg (0: the view still).
      const auto dragSeconds = [&](float turn_deg) {
        return medianSeconds(
            [&] {
              for (int f = 0; f < frames; ++f, ++frame) {
                const glm::vec3 moved = at + glm::vec3(0.02f * std::sin(0.3f * frame), 0.0f, 0.0f);
                const std::vector<AugmentObject> objects = {
                    {gpu->get(), glm::translate(glm::mat4(1.0f), moved)}};
                view.camera.yaw_deg = camera.yaw_deg + turn_deg * std::sin(0.1f * frame);
                const ViewLayers layers = renderer.renderLayers(
                    **scene, objects, settings, view.camera, sizes[s].x, sizes[s].y);
                target.bind();
                viewer.draw(view, sizes[s].x, sizes[s].y, layers);
              }
              glFinish();
            },
            3);
      };
      row.ms[s] = 1e3 * dragSeconds(0.0f) / frames;
      if (s == 0) row.stages = renderer.timings();
      if (config.lights != std::min(32, lights_found)) continue;
      // The same frames while the view turns (the sphere still moving): the photograph's view,
      // the room's surfaces in the shadow layer and the lights' visibility past the room are
      // drawn anew every frame.
      row.turning_ms[s] = 1e3 * dragSeconds(2.0f) / frames;
    }
    rows.push_back(row);
    std::fprintf(stderr,
                 "  augment: %s, %d lights, %s: shadow error %.5f (%.5f at 1280x720's detail), "
                 "%.1f / %.1f ms\n",
                 config.mode == ShadingMode::kFast ? "fast" : "accurate", config.lights,
                 shadowsName(config).c_str(), row.error.shadow, row.error_720.shadow, row.ms[0],
                 row.ms[1]);
  }

  // The peer: Cycles at rising samples per pixel, the same panorama, in this run.
  std::vector<std::pair<double, double>> sweep;  // seconds, shadow error
  Table cycles_table({"Cycles samples per pixel", "render (s)", "shadow error", "object error"});
  const bool have_blender = std::system("command -v blender > /dev/null 2>&1") == 0;
  if (have_blender) {
    const std::vector<int> spp =
        context.quick ? std::vector<int>{1, 4, 16} : std::vector<int>{1, 4, 16, 64, 256};
    for (int s : spp) {
      Image image;
      double seconds = 0.0;
      if (!renderCycles(context.source_dir, context.work_dir, s, &image, &seconds)) continue;
      const ErrorFigures e = errorsOf(image, cycles_truth, regions);
      sweep.emplace_back(seconds, e.shadow);
      cycles_table.addRow({std::to_string(s), format(seconds, 1), format(e.shadow, 5),
                           format(100.0 * e.object, 1) + " %"});
      std::fprintf(stderr, "  augment: Cycles %d spp: %.1f s, shadow error %.5f\n", s, seconds,
                   e.shadow);
    }
  }

  const ErrorFigures nothing = errorsOf(map.radiance, cycles_truth, regions);
  Table table({"shading", "lights", "shadows",
               "shadow error (doing nothing " + format(nothing.shadow, 5) + ")",
               "shadow error at 1280x720's detail", "object error", "400x400 frame (ms)", "fps",
               "400x400 GPU maps / objects / shadows (ms)", "1280x720 frame (ms)", "fps",
               "Cycles to the same shadow error (s)", "Cycles / Relume 400x400"});
  for (const Row& r : rows) {
    const double cycles = cyclesSecondsFor(r.error.shadow, sweep);
    table.addRow({r.config.mode == ShadingMode::kFast ? "fast" : "accurate",
                  std::to_string(r.config.lights), shadowsName(r.config), format(r.error.shadow, 5),
                  format(r.error_720.shadow, 5), format(100.0 * r.error.object, 1) + " %",
                  format(r.ms[0], 1), format(1e3 / r.ms[0], 1),
                  format(r.stages.shadow_maps_ms, 1) + " / " + format(r.stages.objects_ms, 1) +
                      " / " + format(r.stages.shadows_ms, 1),
                  format(r.ms[1], 1), format(1e3 / r.ms[1], 1),
                  sweep.empty() ? "no blender"
                  : cycles < 0  ? "> " + format(sweep.back().first, 1)
                                : format(cycles, 1),
                  sweep.empty() ? ""
                  : cycles < 0  ? "> " + format(sweep.back().first / (r.ms[0] * 1e-3), 0) + "x"
                                : format(cycles / (r.ms[0] * 1e-3), 0) + "x"});
  }
  std::ostringstream md;
  md << "### Render mode: frame time against error (`relume_bench --only augment`)\n\n"
     << "The Blender test room with the diffuse sphere of `tests/fixtures/blender/augment` "
        "(Relume renders it from Cycles' empty-room panorama), "
     << lights_found
     << " important lights found (every emitter patch a candidate). Error against Cycles at 1536 "
        "samples per pixel, solid-angle weighted on the 512x256 panorama (Relume's rendered at "
        "2048x1024, about the 400x400 view's pixels a degree, and averaged down; and at "
        "3584x1792, about the 1280x720 view's): the mean absolute luminance error in the "
        "sphere's shadow region, and the object's mean luminance error. Shadows: soft from each "
        "light's disk, or hard (each light a point at its centre, one shadow-map tap: the "
        "shadows of the straightforward method, stencil shadow volumes from point lights, though "
        "its frame time is not that method's); the shadow layer's scale automatic (a shadow "
        "pixel of about "
     << format(kAutoShadowPixelDeg, 2)
     << " degrees at the view's centre) or at full resolution, 1/2 or 1/4 of the view's, "
        "upsampled along the room's surfaces. "
        "Frame: the sphere moves every frame, object shadow maps, overlay, shadow layer and the "
        "viewer's composite, median of 3 runs of "
     << frames << " frames, on " << device
     << ". While the view stands still the photograph's view, the room's surfaces in the shadow "
        "layer and each light's visibility past the room are kept from the frame before (as in "
        "the window while an object is dragged); the frames while the view turns draw them anew "
        "every frame (table below).\n\n"
     << table.markdown() << "\n";
  Table turning_table({"shading", "lights", "shadows", "400x400 frame, view still (ms)",
                       "400x400 frame, view turning (ms)", "1280x720 frame, view still (ms)",
                       "1280x720 frame, view turning (ms)"});
  for (const Row& r : rows) {
    if (r.turning_ms[0] < 0.0) continue;
    turning_table.addRow({r.config.mode == ShadingMode::kFast ? "fast" : "accurate",
                          std::to_string(r.config.lights), shadowsName(r.config),
                          format(r.ms[0], 1), format(r.turning_ms[0], 1), format(r.ms[1], 1),
                          format(r.turning_ms[1], 1)});
  }
  md << "The same frames while the view turns as well (the camera's yaw changes every frame):\n\n"
     << turning_table.markdown() << "\n";
  if (!sweep.empty()) {
    md << "Cycles, the same panorama (512x256, 2 threads, render time without start-up), in this "
          "run:\n\n"
       << cycles_table.markdown() << "\n";
  }
  // The targets, from the rows with 32 lights (or the most there are).
  md << "\n#### Targets (32 important lights)\n\n";
  const auto baselineOf = [&](const Row& r) -> const Row* {
    for (const Row& b : rows) {
      if (!b.config.soft && b.config.mode == r.config.mode && b.config.lights == r.config.lights) {
        return &b;
      }
    }
    return nullptr;
  };
  for (const Row& r : rows) {
    if (r.config.lights != std::min(32, lights_found) || !r.config.soft) continue;
    const char* mode = r.config.mode == ShadingMode::kFast ? "fast" : "accurate";
    const double fps400 = 1e3 / r.ms[0], fps720 = 1e3 / r.ms[1];
    md << "- " << mode << ", " << shadowsName(r.config)
       << ": 400x400 at 30 fps or more: " << (fps400 >= 30.0 ? "**met**" : "not met") << " ("
       << format(fps400, 1)
       << " fps); 1280x720 at 15 fps or more: " << (fps720 >= 15.0 ? "**met**" : "not met") << " ("
       << format(fps720, 1) << " fps)";
    if (const Row* b = baselineOf(r)) {
      const bool met =
          r.error.shadow <= b->error.shadow && r.error_720.shadow <= b->error_720.shadow;
      md << "; shadow error no more than the hard-shadow baseline's (" << format(b->error.shadow, 5)
         << ", at 1280x720's detail " << format(b->error_720.shadow, 5)
         << "): " << (met ? "**met**" : "not met") << " (" << format(r.error.shadow, 5) << ", "
         << format(r.error_720.shadow, 5) << ")";
    }
    const double cycles = cyclesSecondsFor(r.error.shadow, sweep);
    if (cycles > 0.0) {
      const double ratio = cycles / (r.ms[0] * 1e-3);
      md << "; at least 100x faster than Cycles at its shadow error: "
         << (ratio >= 100.0 ? "**met**" : "not met") << " (" << format(ratio, 0) << "x)";
    } else if (sweep.empty()) {
      md << "; against Cycles: no blender in this run";
    } else {
      // Cycles' largest sample count does not reach this error: its time there is a lower bound.
      const double ratio = sweep.back().first / (r.ms[0] * 1e-3);
      md << "; at least 100x faster than Cycles at its shadow error: "
         << (ratio >= 100.0 ? "**met**" : "not known") << " (more than " << format(ratio, 0)
         << "x: Cycles' " << format(sweep.back().first, 1)
         << " s at its largest sample count does not reach it)";
    }
    md << ".\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace relume::bench
