#include "app/cli_render.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/cli_estimate.h"
#include "app/cli_output.h"
#include "reconstruct/base/file_io.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/radiometry/radiometry_cache.h"
#include "reconstruct/scene/object_placement.h"
#include "reconstruct/scene/project.h"
#include "reconstruct/scene/project_room.h"
#include "render/augment_renderer.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_scene.h"
#include "render/render_target.h"

namespace relume::cli {
namespace {

namespace fs = std::filesystem;

int fail(const std::string& message) { return commandFailure("render", message); }

// "A@B": the text before and after the last '@'.
std::pair<std::string, std::string> splitAt(const std::string& option, const std::string& text,
                                            const char* form) {
  const size_t at = text.rfind('@');
  if (at == std::string::npos || at == 0 || at + 1 >= text.size()) {
    throw UsageError(option + ": expected " + form + ", got '" + text + "'");
  }
  return {text.substr(0, at), text.substr(at + 1)};
}

// Comma-separated finite numbers, between `min_count` and `max_count` of them.
std::vector<std::string> commaFields(const std::string& option, const std::string& text,
                                     size_t min_count, size_t max_count, const char* form) {
  std::vector<std::string> fields;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!text.empty() && text.back() == ',') fields.push_back("");
  if (fields.size() < min_count || fields.size() > max_count) {
    throw UsageError(option + ": expected " + form + ", got '" + text + "'");
  }
  return fields;
}

glm::vec3 parseAlbedo(const std::string& option, const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (parts.size() != 1 && parts.size() != 3) {
    throw UsageError(option + ": the albedo is one grey value or R:G:B, got '" + text + "'");
  }
  glm::vec3 albedo(0.0f);
  for (size_t c = 0; c < 3; ++c) {
    albedo[static_cast<int>(c)] =
        parseNumber<float>(option + " albedo", parts[parts.size() == 1 ? 0 : c], inRange(0, 1));
  }
  return albedo;
}

glm::dvec3 parsePosition(const std::string& option, const std::vector<std::string>& f) {
  return {parseNumber<double>(option + " X", f[0], anyNumber()),
          parseNumber<double>(option + " Y", f[1], anyNumber()),
          parseNumber<double>(option + " Z", f[2], anyNumber())};
}

std::string describeObject(const PlacedObject& o) {
  std::ostringstream out;
  out << "'" << o.name << "' (";
  switch (o.source.kind) {
    case ObjectSource::Kind::kFile:
      out << o.source.path.string();
      break;
    case ObjectSource::Kind::kSphere:
      out << "sphere, radius " << o.source.radius_m << " m";
      break;
    case ObjectSource::Kind::kBox:
      out << "box " << o.source.size_m.x << " x " << o.source.size_m.y << " x " << o.source.size_m.z
          << " m";
      break;
  }
  out << ") at " << o.position_m.x << ", " << o.position_m.y << ", " << o.position_m.z << ", yaw "
      << o.yaw_deg << ", scale " << o.scale;
  return out.str();
}

}  // namespace

PlacedObject parseFileObject(const std::string& option, const std::string& text) {
  constexpr const char* kForm = "FILE@X,Y,Z[,YAW[,SCALE]]";
  const auto [file, rest] = splitAt(option, text, kForm);
  const std::vector<std::string> f = commaFields(option, rest, 3, 5, kForm);
  PlacedObject o;
  o.source.kind = ObjectSource::Kind::kFile;
  o.source.path = file;
  o.position_m = parsePosition(option, f);
  if (f.size() > 3) o.yaw_deg = parseNumber<double>(option + " YAW", f[3], anyNumber());
  if (f.size() > 4) o.scale = parseNumber<double>(option + " SCALE", f[4], positive());
  o.name = fs::path(file).stem().string();
  return o;
}

PlacedObject parseSphereObject(const std::string& option, const std::string& text) {
  constexpr const char* kForm = "R@X,Y,Z[,ALBEDO]";
  const auto [radius, rest] = splitAt(option, text, kForm);
  const std::vector<std::string> f = commaFields(option, rest, 3, 4, kForm);
  PlacedObject o;
  o.source.kind = ObjectSource::Kind::kSphere;
  o.source.radius_m = parseNumber<double>(option + " R", radius, positive());
  o.position_m = parsePosition(option, f);
  if (f.size() > 3) o.source.albedo = parseAlbedo(option, f[3]);
  o.name = "sphere";
  return o;
}

PlacedObject parseBoxObject(const std::string& option, const std::string& text) {
  constexpr const char* kForm = "WxDxH@X,Y,Z[,YAW[,ALBEDO]]";
  const auto [size, rest] = splitAt(option, text, kForm);
  std::vector<std::string> dims;
  std::stringstream in(size);
  std::string d;
  while (std::getline(in, d, 'x')) dims.push_back(d);
  if (dims.size() != 3) {
    throw UsageError(option + ": the size is WxDxH in metres, got '" + size + "'");
  }
  const std::vector<std::string> f = commaFields(option, rest, 3, 5, kForm);
  PlacedObject o;
  o.source.kind = ObjectSource::Kind::kBox;
  for (int k = 0; k < 3; ++k) {
    o.source.size_m[k] =
        parseNumber<double>(option + " size", dims[static_cast<size_t>(k)], positive());
  }
  o.position_m = parsePosition(option, f);
  if (f.size() > 3) o.yaw_deg = parseNumber<double>(option + " YAW", f[3], anyNumber());
  if (f.size() > 4) o.source.albedo = parseAlbedo(option, f[4]);
  o.name = "box";
  return o;
}

const CommandSpec<RenderProjectArgs>& RenderProjectArgs::spec() {
  using A = RenderProjectArgs;
  const auto object_option = [](const char* name, const char* placeholder, const char* help,
                                const char* example,
                                PlacedObject (*parse)(const std::string&, const std::string&)) {
    return Option<A>{name,
                     placeholder,
                     help,
                     example,
                     ValueKind::kForm,
                     [name, parse](A& a, const std::string& v) {
                       a.objects.push_back(parse(name, v));
                       a.object_texts.emplace_back(name, v);
                     },
                     [name](const A& a) {
                       for (auto it = a.object_texts.rbegin(); it != a.object_texts.rend(); ++it) {
                         if (it->first == name) return it->second;
                       }
                       return std::string("none");
                     }};
  };
  static const CommandSpec<A> spec{
      {positional("PROJECT", true, &A::project, "room.relume.json"),
       positional("OUT", true, &A::output, "augmented.exr")},
      R"(Renders what the window's Render step shows, headless: the project's photograph with its
virtual objects (the project's "augmentation", plus any given here in the room's frame, metres,
Z up), lit by the room's irradiance volume and important lights, casting shadows onto the real
surfaces (paper section 4.1). Estimates the radiometry first when the cache beside the project
has none. OUT: .exr stays linear, .png (and .hdr, .pfm) by extension; PNG is tone mapped.
Objects stand on their origin, the bottom centre of their bounding box.
)",
      {{"View",
        {
            {"--view", "YAW,PITCH,FOV",
             "a perspective view from the probe centre, degrees (default: the project's view)",
             "30,-20,70", ValueKind::kForm,
             [](A& a, const std::string& v) {
               const std::vector<float> f = parseFloatList("--view", v, 3);
               checkNumber("--view PITCH", v, f[1], false, inRange(-90, 90));
               checkNumber("--view FOV", v, f[2], false, positiveInRange(1, 170));
               ViewCamera c;
               c.yaw_deg = f[0];
               c.pitch_deg = f[1];
               c.fov_y_deg = f[2];
               a.view = c;
             },
             [](const A& a) {
               if (!a.view) return std::string("project");
               return showNumber(a.view->yaw_deg) + "," + showNumber(a.view->pitch_deg) + "," +
                      showNumber(a.view->fov_y_deg);
             }},
            flag("--panorama", "the full lat-long panorama instead of a view", &A::panorama),
            {"--size", "WxH",
             "image size (default {default}: 960x540, a panorama the probe map's size)", "400x400",
             ValueKind::kForm, [](A& a, const std::string& v) { a.size = parseSize("--size", v); },
             [](const A& a) {
               return a.size ? std::to_string(a.size->x) + "x" + std::to_string(a.size->y)
                             : std::string("auto");
             }},
            exposureOption<A>(
                "PNG: multiply radiance by 2^STOPS (default {default}: the image's key to middle "
                "grey)",
                &A::exposure),
        },
        [](const A& a) {
          if (std::string p = checkOutputPath("OUT", a.output); !p.empty()) return p;
          if (a.size && (a.size->x > 16384 || a.size->y > 16384)) {
            return std::string("--size: at most 16384 x 16384");
          }
          return std::string();
        }},
       {"Augmentation",
        {
            number("--lights", "N",
                   "important lights with shadow maps (the objects hide the others as they hide "
                   "the indirect light), -1 all (the project's; default {default} in a new "
                   "project)",
                   &A::lights, RenderSettings{}.lights, inRange(-1, 1024), "8"),
            choice<A, ShadingMode>(
                "--mode", "fast|accurate", "object shading (default {default}: the project's)",
                &A::mode, {{"fast", ShadingMode::kFast}, {"accurate", ShadingMode::kAccurate}},
                "project", "fast"),
            number("--shadow-scale", "N",
                   "the shadow layer's pixel in the output's pixels: 1 full resolution, 2 half, "
                   "up to 4; 0 automatic, about a third of a degree (the project's; default "
                   "{default} in a new project)",
                   &A::shadow_scale, RenderSettings{}.shadow_scale, inRange(0, 4), "1"),
            flag("--before", "the photograph alone (the window's before/after)", &A::before),
            number("--frames", "N",
                   "frames rendered (default {default}); the stage timings printed are the "
                   "median of all but the first, which compiles the shaders",
                   &A::frames, inRange(2, 1000), "20"),
            object_option("--object", "FILE@X,Y,Z[,YAW[,SCALE]]",
                          "add an OBJ or PLY object (may repeat)", "chair.obj@1,0.5,0,90",
                          parseFileObject),
            object_option("--sphere", "R@X,Y,Z[,ALBEDO]",
                          "add a diffuse sphere of radius R m (ALBEDO grey or R:G:B, default 0.7)",
                          "0.25@1,0,0,0.6", parseSphereObject),
            object_option("--box", "WxDxH@X,Y,Z[,YAW[,ALBEDO]]", "add a diffuse box of W x D x H m",
                          "0.5x0.4x0.3@1,0,0,30,0.5", parseBoxObject),
            number("--units", "M", "metres per unit of the --object files (default {default})",
                   &A::metres_per_unit, positive(), "0.01"),
            choice<A, UpAxis>("--up", "z|y", "the --object files' up axis (default {default})",
                              &A::up, {{"z", UpAxis::kZ}, {"y", UpAxis::kY}}, "z", "y"),
            flag("--no-cache", "neither read nor write the radiometry cache beside the project",
                 &A::no_cache),
            flag("--quiet", "no progress on stderr", &A::quiet),
        },
        {}}},
      {{}, {{"--view", "--panorama"}}, {}},
      R"(Exit status: 0 rendered, 1 the project, its probe, its room, an object or the GL context
fails, 2 a usage error.
)"};
  return spec;
}

int runRender(const RenderProjectArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> warnings;
  Expected<Project> project = loadProject(a.project, &warnings);
  if (!project) return fail(project.error().message);
  for (const std::string& w : warnings) std::cerr << "relume render: warning: " << w << "\n";

  Expected<ProjectRoom> room = buildProjectRoom(*project);
  if (!room) return fail(a.project.string() + ": " + room.error().message);
  Expected<EnvironmentMap> map = loadProjectMap(*project);
  if (!map) return fail(map.error().message);

  // The radiometry, from the cache when it has this project's.
  RadiometryOptions options = radiometryOptions(project->radiometry);
  options.compute_volume = true;
  bool from_cache = false;
  Expected<Radiometry> radiometry = estimateForCommand("render", *room, *map, options, a.project,
                                                       !a.no_cache, a.quiet, &from_cache);
  if (!radiometry) return fail(a.project.string() + ": " + radiometry.error().message);
  std::cout << "estimate: " << radiometry->lights.lights.size() << " important lights"
            << (from_cache ? " (read from the cache)" : "") << "\n";

  // The objects: the project's, then the command line's.
  std::vector<PlacedObject> objects = project->augmentation.objects;
  for (PlacedObject o : a.objects) {
    if (o.source.kind == ObjectSource::Kind::kFile) {
      o.source.path = fs::absolute(o.source.path);
      o.source.import.metres_per_unit = a.metres_per_unit;
      o.source.import.up = a.up.value_or(UpAxis::kZ);
    }
    o.name += " " + std::to_string(objects.size() + 1);
    objects.push_back(o);
  }
  std::vector<ObjectMesh> meshes;
  Expected<PlacementScene> placement = PlacementScene::build(room->mesh);
  for (const PlacedObject& o : objects) {
    ObjectImportReport report;
    Expected<ObjectMesh> mesh = loadObjectMesh(o.source, &report);
    if (!mesh) return fail("object " + describeObject(o) + ": " + mesh.error().message);
    for (const std::string& w : report.warnings) {
      std::cerr << "relume render: warning: " << w << "\n";
    }
    if (placement) {
      const std::vector<NamedPoint> points = {{"the probe centre", room->pose.centre_in_world}};
      for (const PlacementIssue& issue : checkPlacement(*placement, o, boundsOf(*mesh), points)) {
        std::cerr << "relume render: warning: " << issue.message << "\n";
      }
    }
    std::cout << "object " << describeObject(o) << ": " << mesh->triangleCount()
              << " triangles (its shadows from " << mesh->shadow_proxy.triangles.size()
              << ", within " << fixed(1e3 * mesh->shadow_proxy.error_m, 1) << " mm)\n";
    meshes.push_back(std::move(mesh).value());
  }

  // The GL work, headless.
  Expected<std::unique_ptr<GlContext>> context = createHeadlessContext();
  if (!context) return fail("no GL context: " + context.error().message);
  Expected<std::unique_ptr<RenderScene>> scene =
      RenderScene::build(room->mesh, *radiometry, map->radiance, room->pose);
  if (!scene) return fail(scene.error().message);
  std::vector<std::unique_ptr<ObjectGpuMesh>> gpu_meshes;
  std::vector<AugmentObject> drawn;
  for (size_t i = 0; i < meshes.size(); ++i) {
    Expected<std::unique_ptr<ObjectGpuMesh>> gpu = ObjectGpuMesh::upload(meshes[i]);
    if (!gpu) return fail("object " + describeObject(objects[i]) + ": " + gpu.error().message);
    gpu_meshes.push_back(std::move(gpu).value());
    drawn.push_back({gpu_meshes.back().get(), glm::mat4(objects[i].worldFromObject())});
  }
  AugmentSettings settings;
  settings.lights = a.lights.value_or(project->augmentation.settings.lights);
  settings.mode = a.mode.value_or(project->augmentation.settings.mode);
  settings.shadow_scale = a.shadow_scale.value_or(project->augmentation.settings.shadow_scale);
  settings.before = a.before;
  AugmentRenderer renderer;

  // The first frame compiles the shaders (75-310 ms each on llvmpipe, DESIGN.md section 6); the
  // others are what a frame of the window costs: their median timings are the ones printed.
  Image image;
  std::vector<AugmentTimings> timings;
  std::vector<double> frame_ms;
  const ViewCamera camera = a.view.value_or(project->view.camera);
  PanoramaRenderer viewer;
  if (!a.panorama) {
    if (Status s = viewer.setEnvironment(map->radiance); !s) return fail(s.message());
  }
  for (int frame = 0; frame < a.frames; ++frame) {
    const auto frame_start = std::chrono::steady_clock::now();
    if (a.panorama) {
      const glm::ivec2 size =
          a.size.value_or(glm::ivec2((*scene)->mapWidth(), (*scene)->mapHeight()));
      RenderTarget target(size.x, size.y);
      target.bind();
      renderer.drawPanorama(**scene, drawn, settings, size.x, size.y);
      image = target.readback();
    } else {
      const glm::ivec2 size = a.size.value_or(glm::ivec2(960, 540));
      const ViewLayers layers =
          renderer.renderLayers(**scene, drawn, settings, camera, size.x, size.y);
      RenderTarget target(size.x, size.y);
      target.bind();
      PanoramaView view;
      view.camera = camera;
      view.tone_map = false;
      viewer.draw(view, size.x, size.y, layers);
      image = target.readback();
    }
    if (frame > 0) {
      timings.push_back(renderer.timings());
      frame_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frame_start)
              .count());
    }
  }
  if (const std::string errors = takeGlErrors("GL"); !errors.empty()) return fail(errors);

  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const auto stage = [&](double AugmentTimings::*member) {
    std::vector<double> v;
    for (const AugmentTimings& f : timings) v.push_back(f.*member);
    return median(v);
  };
  AugmentTimings t = timings.back();
  t.shadow_maps_ms = stage(&AugmentTimings::shadow_maps_ms);
  t.objects_ms = stage(&AugmentTimings::objects_ms);
  t.shadows_ms = stage(&AugmentTimings::shadows_ms);
  t.composite_ms = stage(&AugmentTimings::composite_ms);
  t.total_ms = stage(&AugmentTimings::total_ms);
  std::cout << (a.frames == 2
                    ? std::string("frame (the second, shaders compiled): ")
                    : "frames (median of " + std::to_string(a.frames - 1) + ", shaders compiled): ")
            << t.lights << " shadowed lights, "
            << (settings.mode == ShadingMode::kFast ? "fast" : "accurate") << ", shadows at "
            << shadowScaleName(settings.shadow_scale)
            << (settings.shadow_scale == 0 && t.shadow_scale > 0
                    ? " (" + shadowScaleName(t.shadow_scale) + ")"
                    : std::string())
            << "; GPU shadow maps " << fixed(t.shadow_maps_ms, 2) << " ms, objects "
            << fixed(t.objects_ms, 2) << " ms, shadows " << fixed(t.shadows_ms, 2)
            << " ms, composite " << fixed(t.composite_ms, 2) << " ms (GPU, timer queries), total "
            << fixed(t.total_ms, 2) << " ms; the frame with its read-back "
            << fixed(median(frame_ms), 1) << " ms (wall clock)\n";
  const bool eight_bit = lowerExtension(a.output) == ".png";
  const ToneMap tone = eight_bit ? toneFor(project->view.tone, a.exposure, image, a.panorama,
                                           a.panorama ? "the panorama" : "the view")
                                 : project->view.tone;
  if (Status s = writeImage(a.output, image, tone); !s) return fail(s.message());
  std::cout << "wrote " << a.output.string() << ": " << image.width << " x " << image.height
            << (a.panorama ? " panorama" : " view") << " with " << objects.size() << " objects in "
            << elapsedSince(start) << "\n";
  return 0;
}

}  // namespace relume::cli
