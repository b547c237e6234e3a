#include "app/cli.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "app/cli_args.h"
#include "app/cli_estimate.h"
#include "app/cli_options.h"
#include "app/cli_output.h"
#include "app/cli_probe.h"
#include "app/cli_render.h"
#include "app/cli_solve.h"
#include "reconstruct/base/exposure.h"
#include "reconstruct/base/file_io.h"
#include "reconstruct/base/image.h"
#include "reconstruct/base/tonemap.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/probe_mapping.h"
#include "reconstruct/probe/view_camera.h"

namespace relume::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kExitFailure = 1;  // the command was fine, the work failed (bad file, geometry)
constexpr int kExitUsage = 2;    // the command line was wrong

constexpr const char* kLdrWarning =
    "8-bit source: clipped lamps and windows make light estimates unreliable";

// The command table's lookups (defined with the table, after the commands).
struct Command;
void printUsage(std::ostream& out, const Command& command);

// ---------------------------------------------------------------------------------------------
// Shared helpers

// Prints what loading the probe found: the read, how the mapping was chosen, repairs, and the
// 8-bit warning (on stderr, so that it is seen even when stdout is piped away).
void reportProbe(const std::string& command, const ProbeImage& probe) {
  std::cout << describeRead(probe) << "\n";
  for (const std::string& note : probe.notes) {
    if (note.starts_with("warning: ")) {
      std::cerr << "relume " << command << ": " << note << "\n";  // the reader's warnings
    } else {
      std::cout << note << "\n";
    }
  }
  if (probe.loaded.repairs.total() > 0) std::cout << probe.loaded.repairs.summary() << "\n";
  if (probe.loaded.low_dynamic_range) {
    std::cerr << "relume " << command << ": warning: " << kLdrWarning << "\n";
  }
}

Image confidenceAsImage(const ScalarImage& confidence) {
  Image image(confidence.width, confidence.height);
  for (size_t i = 0; i < confidence.values.size(); ++i)
    image.pixels[i] = glm::vec3(confidence.values[i]);
  return image;
}

// ---------------------------------------------------------------------------------------------
// relume convert

struct ConvertArgs {
  fs::path input, output;
  ProbeArgs probe;  // with the lat-long size (--width, --height)
  std::optional<fs::path> confidence, sharpened;
  float sharpen = 0.5f;  // the amount for --sharpened
  std::optional<ProbeMapping> to;
  std::optional<int> face;
  std::optional<float> exposure;  // 8-bit outputs; unset: automatic

  static const CommandSpec<ConvertArgs>& spec();

  std::string check() const {
    if (std::string problem = checkOutputPath("OUT", output); !problem.empty()) return problem;
    if (confidence) {
      if (std::string p = checkOutputPath("--confidence", *confidence); !p.empty()) return p;
    }
    if (sharpened) {
      if (std::string p = checkOutputPath("--sharpened", *sharpened); !p.empty()) return p;
    }
    if (face && to == ProbeMapping::kEquirect) {
      return "--face needs --to cubecross, mirrorball or angular";
    }
    return {};
  }
};

const CommandSpec<ConvertArgs>& ConvertArgs::spec() {
  using A = ConvertArgs;
  using M = ProbeMapping;
  static const CommandSpec<A> spec = [] {
    OptionGroup<A> options = lift(latLongSizeOptions(), &A::probe);
    append(
        options.options,
        {
            path("--confidence", "F", "write the confidence (0 = unseen, 1 = well seen) to F",
                 &A::confidence, "conf.exr"),
            path("--sharpened", "F",
                 "also write a Laplacian-sharpened copy for display to F (paper, sec. 3)",
                 &A::sharpened, "sharp.exr"),
            number("--sharpen", "AMOUNT", "sharpening amount for --sharpened (default {default})",
                   &A::sharpen, nonNegative(), "0.8"),
            choice("--to", "M",
                   "write OUT in mapping M instead: equirect (default), cubecross, mirrorball "
                   "or angular (for inspection; made from the lat-long map)",
                   &A::to,
                   mappingChoices(
                       {M::kEquirect, M::kCubeCross, M::kMirrorBallOrthographic, M::kAngularMap}),
                   "equirect", "cubecross"),
            number("--face", "N",
                   "with --to: cube face size N (the cross is 4N x 3N), or the side of the "
                   "ball/disc image (default: lat-long width / 4, or its height)",
                   &A::face, 0, positive(), "16"),
            exposureOption("a PNG OUT: multiply radiance by 2^STOPS (default {default}: the "
                           "map's key brought to middle grey)",
                           &A::exposure),
        });
    options.check = [](const A& a) { return a.check(); };
    return CommandSpec<A>{
        {positional("IN", true, &A::input, "in.exr"),
         positional("OUT", true, &A::output, "out.exr")},
        R"(Converts a light probe IN (EXR, HDR, PFM, PNG, JPEG) to a lat-long map written to OUT
(.exr, .png, .hdr or .pfm by extension). An EXR gets the confidence as its alpha channel
unless --confidence writes it separately.
)",
        {options, lift(probeOptions(), &A::probe)},
        {{{"--sharpen", "--sharpened"}, {"--face", "--to"}},
         {},
         {{"--fov", "--fov is a view's field of view; the ball camera's is --camera-fov"}}},
        ""};
  }();
  return spec;
}

// The image OUT holds for --to: the lat-long map re-projected by latLongToProbe.
Image reprojected(const Image& latlong, ProbeMapping to, std::optional<int> face,
                  std::string* description) {
  ProbeGeometry target;
  target.mapping = to;
  if (to == ProbeMapping::kCubeCross) {
    const int n = face.value_or(std::max(1, latlong.width / 4));
    target.width = 4 * n;
    target.height = 3 * n;
    *description = "cube cross, faces " + std::to_string(n) + " x " + std::to_string(n);
  } else {
    const int n = face.value_or(latlong.height);
    target.width = target.height = n;
    *description = std::string(mappingName(to)) + " image";
  }
  return latLongToProbe(latlong, target);
}

int runConvert(const ConvertArgs& a) {
  ProbeSource source = a.probe.source;
  source.path = a.input;
  Expected<ProbeImage> probe = readProbe(source);
  if (!probe) return commandFailure("convert", probe.error().message);
  reportProbe("convert", *probe);
  const auto [width, height] = latLongSize(source, probe->geometry);

  const auto start = std::chrono::steady_clock::now();
  Expected<EnvironmentMap> map = convertProbe(*probe, source);
  if (!map) return commandFailure("convert", map.error().message);
  std::cout << "converted to a " << width << " x " << height << " lat-long map in "
            << elapsedSince(start) << "\n";

  Status written;
  std::string what;
  Image out_image;
  const bool eight_bit = lowerExtension(a.output) == ".png";
  const ToneMap tone =
      eight_bit ? toneFor({}, a.exposure, map->radiance, true, "the lat-long map") : ToneMap{};
  if (a.to && *a.to != ProbeMapping::kEquirect) {
    out_image = reprojected(map->radiance, *a.to, a.face, &what);
    written = writeImage(a.output, out_image, tone);
  } else if (lowerExtension(a.output) == ".exr" && !a.confidence) {
    what = "lat-long map, confidence as alpha";
    written = writeExr(a.output, map->radiance, &map->confidence);
  } else {
    what = "lat-long map";
    written = writeImage(a.output, map->radiance, tone);
  }
  if (!written) return commandFailure("convert", written.message());
  const Image& shown = out_image.empty() ? map->radiance : out_image;
  std::cout << "wrote " << a.output.string() << ": " << shown.width << " x " << shown.height << " ("
            << what << ")\n";

  if (a.confidence) {
    if (Status s = writeImage(*a.confidence, confidenceAsImage(map->confidence)); !s) {
      return commandFailure("convert", s.message());
    }
    std::cout << "wrote " << a.confidence->string() << ": confidence\n";
  }
  if (a.sharpened) {
    if (Status s = writeImage(*a.sharpened, laplacianSharpen(map->radiance, a.sharpen)); !s) {
      return commandFailure("convert", s.message());
    }
    std::cout << "wrote " << a.sharpened->string() << ": sharpened (amount " << a.sharpen << ")\n";
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// relume view

// What view and views share: the image size, the exposure of a PNG and the renderer.
struct RenderArgs {
  glm::ivec2 size{960, 540};
  std::optional<float> exposure;  // unset: automatic
  bool cpu = false;
};

// --size, --exposure and --cpu; `automatic` says what the automatic exposure does.
OptionGroup<RenderArgs> renderOptions(const std::string& automatic) {
  return {
      "",
      {
          {"--size", "WxH", "image size (default {default})", "40x30", ValueKind::kForm,
           [](RenderArgs& r, const std::string& v) { r.size = parseSize("--size", v); },
           [](const RenderArgs& r) {
             return std::to_string(r.size.x) + "x" + std::to_string(r.size.y);
           }},
          exposureOption("PNG: multiply radiance by 2^STOPS (default {default}: " + automatic + ")",
                         &RenderArgs::exposure),
          flag("--cpu", "render with the CPU reference renderer", &RenderArgs::cpu),
      },
      [](const RenderArgs& r) {
        return r.size.x > 16384 || r.size.y > 16384 ? "--size: at most 16384 x 16384"
                                                    : std::string();
      }};
}

// --fov DEG: a view's vertical field of view.
Option<ViewCamera> fovOption(const char* of_what) {
  return number("--fov", "DEG",
                std::string("vertical field of view of ") + of_what + " (default {default})",
                &ViewCamera::fov_y_deg, positiveInRange(1.0, 170.0), "100");
}

struct ViewArgs {
  fs::path input, output;
  ProbeArgs probe;
  ViewCamera camera;
  ToneMap tone;
  RenderArgs render;

  static const CommandSpec<ViewArgs>& spec() {
    using A = ViewArgs;
    static const CommandSpec<A> spec{
        {positional("IN", true, &A::input, "in.exr"), positional("OUT", true, &A::output, "v.png")},
        R"(Renders a perspective view from the probe centre to OUT: .exr stays linear, .png (and .hdr,
.pfm) by extension; PNG is tone mapped. Uses the GL renderer on a headless context and falls
back to the CPU reference renderer when no GL context can be made.
)",
        {{"",
          {
              lift(number("--yaw", "DEG", "turn right from the panorama centre (default {default})",
                          &ViewCamera::yaw_deg, anyNumber(), "33"),
                   &A::camera),
              lift(number("--pitch", "DEG", "tilt up (default {default})", &ViewCamera::pitch_deg,
                          inRange(-90.0, 90.0), "-20"),
                   &A::camera),
              lift(fovOption("the view"), &A::camera),
              lift(flag("--srgb", "PNG: sRGB transfer curve (the default)", &ToneMap::srgb),
                   &A::tone),
              lift(Option<ToneMap>{"--gamma", "G", "PNG: a plain 1/G power curve instead of sRGB",
                                   "1.8", ValueKind::kNumber,
                                   [](ToneMap& t, const std::string& v) {
                                     t.gamma = parseNumber<float>("--gamma", v, positive());
                                     t.srgb = false;
                                   },
                                   [](const ToneMap& t) { return showNumber(t.gamma); }},
                   &A::tone),
          },
          [](const A& a) { return checkOutputPath("OUT", a.output); }},
         lift(renderOptions("the view's key, its log-average luminance, brought to middle grey"),
              &A::render),
         lift(probeOptions(), &A::probe)},
        {{}, {{"--gamma", "--srgb"}}, {}},
        ""};
    return spec;
  }
};

int runView(const ViewArgs& a) {
  ProbeSource source = a.probe.source;
  source.path = a.input;
  Expected<ProbeImage> probe = readProbe(source);
  if (!probe) return commandFailure("view", probe.error().message);
  reportProbe("view", *probe);
  Expected<EnvironmentMap> map = convertProbe(*probe, source);
  if (!map) return commandFailure("view", map.error().message);

  const auto start = std::chrono::steady_clock::now();
  ViewRenderer renderer(a.render.cpu);
  renderer.setEnvironment(map->radiance);
  const Image view = renderer.render(a.camera, a.render.size.x, a.render.size.y);
  const std::string elapsed = elapsedSince(start);
  if (!renderer.usingGl() && !a.render.cpu) std::cout << "note: ";
  std::cout << "renderer: " << renderer.note() << "\n";

  const bool eight_bit = lowerExtension(a.output) == ".png";
  const ToneMap tone =
      eight_bit ? toneFor(a.tone, a.render.exposure, view, false, "the view") : a.tone;
  if (Status s = writeImage(a.output, view, tone); !s) return commandFailure("view", s.message());
  std::cout << "wrote " << a.output.string() << ": " << view.width << " x " << view.height
            << " view (yaw " << a.camera.yaw_deg << ", pitch " << a.camera.pitch_deg << ", fov "
            << a.camera.fov_y_deg << ") rendered in " << elapsed << "\n";
  return 0;
}

// ---------------------------------------------------------------------------------------------
// relume info

struct InfoArgs {
  fs::path input;
  bool json = false;

  static const CommandSpec<InfoArgs>& spec() {
    static const CommandSpec<InfoArgs> spec{
        {positional("IN", true, &InfoArgs::input, "in.exr")},
        R"(Describes an image: format and encoding, size, luminance range and dynamic range in stops,
the pixels that were repaired (NaN, Inf, negative), whether it is 8-bit, and the mapping
`convert` would guess (2:1 -> equirect, else a mirror ball, with or without a detected disc).
)",
        {{"", {flag("--json", "print one JSON object instead of text", &InfoArgs::json)}, {}}},
        {},
        ""};
    return spec;
  }
};

int runInfo(const InfoArgs& a) {
  ProbeSource source;
  source.path = a.input;
  Expected<ProbeImage> probe = readProbe(source);
  if (!probe) return commandFailure("info", probe.error().message);
  const LoadedImage& loaded = probe->loaded;
  const ImageStats stats = computeStats(loaded.image, loaded.low_dynamic_range);
  const ProbeGeometry& geometry = probe->geometry;
  const bool equirect = geometry.mapping == ProbeMapping::kEquirect;
  const bool detected = geometry.circle.has_value();
  const BallCircle circle = geometry.effectiveCircle();

  if (a.json) {
    nlohmann::json j;
    j["file"] = a.input.string();
    j["format"] = formatName(loaded.format);
    j["details"] = loaded.details;
    j["width"] = loaded.image.width;
    j["height"] = loaded.image.height;
    j["low_dynamic_range"] = loaded.low_dynamic_range;
    j["luminance"] = {
        {"min", stats.min_luminance}, {"max", stats.max_luminance}, {"mean", stats.mean_luminance}};
    j["dynamic_range"] = stats.dynamic_range;
    j["dynamic_range_stops"] = stats.dynamic_range_stops;
    j["robust_range_stops"] = stats.robust_range_stops;
    j["black_pixels"] = stats.black_pixels;
    j["repairs"] = {{"nan", loaded.repairs.nan_values},
                    {"inf", loaded.repairs.inf_values},
                    {"negative", loaded.repairs.negative_values},
                    {"most_negative", loaded.repairs.most_negative},
                    {"total", loaded.repairs.total()}};
    nlohmann::json mapping = {{"guess", mappingName(geometry.mapping)}};
    if (!equirect) {
      mapping["circle_detected"] = detected;
      mapping["circle"] = {
          {"cx", circle.centre.x}, {"cy", circle.centre.y}, {"radius", circle.radius}};
    }
    j["mapping"] = mapping;
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  std::ostringstream out;
  out << "file: " << a.input.string() << "\n";
  out << "format: " << formatName(loaded.format);
  if (!loaded.details.empty()) out << " (" << loaded.details << ")";
  out << "\nsize: " << loaded.image.width << " x " << loaded.image.height << "\n";
  out << std::setprecision(4) << "luminance: min " << stats.min_luminance << ", max "
      << stats.max_luminance << ", mean " << stats.mean_luminance << "\n";
  out << "dynamic range: " << stats.dynamic_range << " (" << std::fixed << std::setprecision(1)
      << stats.dynamic_range_stops << " stops), " << stats.black_pixels
      << (loaded.low_dynamic_range ? " pixels darker than 8 bits resolve\n" : " black pixels\n");
  if (loaded.low_dynamic_range) {
    out << "  (8-bit: counted from " << std::setprecision(4) << ldrResolvedFloor()
        << ", where one code step is a tenth of the value; at most " << std::setprecision(1)
        << std::log2(1.0 / ldrResolvedFloor()) << " stops)\n";
  }
  out << "robust range: " << stats.robust_range_stops
      << " stops (0.1st to 99.9th percentile of luminance)\n";
  out.unsetf(std::ios::fixed);
  out << "repairs: " << (loaded.repairs.total() ? loaded.repairs.summary() : "none") << "\n";
  out << "low dynamic range: "
      << (loaded.low_dynamic_range ? std::string("yes (") + kLdrWarning + ")" : "no") << "\n";
  // How a probe source would read it (readProbe's notes): the mapping guessed from the shape
  // (2:1 equirect, exactly 4:3 a cube cross, else a mirror ball) and a ball's circle.
  for (const std::string& note : probe->notes) out << note << "\n";
  std::cout << out.str();
  return 0;
}

// ---------------------------------------------------------------------------------------------
// relume views

struct ViewsArgs {
  fs::path folder, input;  // input empty: the bundled sample
  ProbeArgs probe;
  ViewCamera camera{0.0f, 0.0f, 90.0f};  // the field of view of every view
  RenderArgs render;                     // one exposure for all the views

  static const CommandSpec<ViewsArgs>& spec() {
    using A = ViewsArgs;
    static const CommandSpec<A> spec{
        {positional("OUTDIR", true, &A::folder, "views"),
         positional("IN", false, &A::input, "in.exr")},
        R"(Renders the standard views of the probe IN (default: the bundled samples/probes/interior.exr,
searched beside the executable and its parent folders, then in the current folder) into
OUTDIR (created): front, right, back, left, up and down as PNG and EXR, plus the whole
lat-long map as latlong.png and latlong.exr; prints the folder and the files.
)",
        {{"", {lift(fovOption("the views"), &A::camera)}, {}},
         lift(renderOptions("the panorama's key brought to middle grey, one exposure for all "
                            "the views"),
              &A::render),
         lift(probeOptions(), &A::probe)},
        {},
        ""};
    return spec;
  }
};

// The bundled sample: RELUME_SAMPLES if set, else samples/probes/interior.exr in the
// executable's folder or one of its parents, else in the current folder. Empty when not found.
fs::path findSampleProbe(std::vector<fs::path>* searched) {
  const fs::path relative = fs::path("samples") / "probes" / "interior.exr";
  std::vector<fs::path> candidates;
  if (const char* samples = std::getenv("RELUME_SAMPLES"); samples && *samples) {
    candidates.push_back(fs::path(samples) / "probes" / "interior.exr");
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      candidates.push_back(dir / relative);
      if (dir == dir.root_path()) break;
    }
  }
  candidates.push_back(fs::current_path(ec) / relative);
  for (const fs::path& candidate : candidates) {
    if (fs::is_regular_file(candidate, ec)) return candidate;
    searched->push_back(candidate);
  }
  return {};
}

struct StandardView {
  const char* name;
  float yaw_deg, pitch_deg;
};
constexpr StandardView kStandardViews[] = {
    {"front", 0.0f, 0.0f},  {"right", 90.0f, 0.0f}, {"back", 180.0f, 0.0f},
    {"left", -90.0f, 0.0f}, {"up", 0.0f, 90.0f},    {"down", 0.0f, -90.0f},
};

int runViews(const ViewsArgs& a) {
  fs::path input = a.input;
  if (input.empty()) {
    std::vector<fs::path> searched;
    input = findSampleProbe(&searched);
    if (input.empty()) {
      std::string message = "the bundled sample probe was not found; looked for";
      for (const fs::path& p : searched) message += "\n  " + p.string();
      return commandFailure("views", message + "\ngive one: relume views OUTDIR IN");
    }
  }
  ProbeSource source = a.probe.source;
  source.path = input;
  Expected<ProbeImage> probe = readProbe(source);
  if (!probe) return commandFailure("views", probe.error().message);
  reportProbe("views", *probe);
  Expected<EnvironmentMap> map = convertProbe(*probe, source);
  if (!map) return commandFailure("views", map.error().message);

  std::error_code ec;
  fs::create_directories(a.folder, ec);
  if (ec || !fs::is_directory(a.folder)) {
    return commandFailure("views", a.folder.string() + ": cannot create the folder" +
                                       (ec ? " (" + ec.message() + ")" : std::string()));
  }

  std::vector<fs::path> written;
  // One exposure for every view, so that they match: the whole panorama's key.
  const ToneMap tone = toneFor({}, a.render.exposure, map->radiance, true, "the panorama");
  auto write = [&](const fs::path& path, const Image& image) {
    Status s = writeImage(path, image, tone);
    if (s) written.push_back(path);
    return s;
  };
  ViewRenderer renderer(a.render.cpu);
  renderer.setEnvironment(map->radiance);
  for (const StandardView& v : kStandardViews) {
    ViewCamera camera = a.camera;
    camera.yaw_deg = v.yaw_deg;
    camera.pitch_deg = v.pitch_deg;
    const Image view = renderer.render(camera, a.render.size.x, a.render.size.y);
    for (const char* ext : {".png", ".exr"}) {
      if (Status s = write(a.folder / (std::string(v.name) + ext), view); !s) {
        return commandFailure("views", s.message());
      }
    }
  }
  for (const char* ext : {".png", ".exr"}) {
    if (Status s = write(a.folder / (std::string("latlong") + ext), map->radiance); !s) {
      return commandFailure("views", s.message());
    }
  }
  std::cout << "renderer: " << renderer.note() << "\n";
  std::cout << "wrote " << written.size() << " files into " << a.folder.string() << ":\n";
  for (const fs::path& p : written) std::cout << "  " << p.filename().string() << "\n";
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Dispatch

// relume help

struct HelpArgs {
  std::string command;  // empty: the list of commands

  static const CommandSpec<HelpArgs>& spec() {
    static const CommandSpec<HelpArgs> spec{
        {{"COMMAND", false, "convert", [](HelpArgs& a, const std::string& v) { a.command = v; }}},
        "",
        {},
        {},
        ""};
    return spec;
  }
};

int runHelp(const HelpArgs& a);

// The subcommands: dispatch, `relume help`, every usage text, the unknown-command message and
// the tests' view of every option come from this one table, and each command's options from
// its settings struct's spec().
struct Command {
  const char* name;
  const char* summary;
  CommandDoc (*doc)();
  // Parses and checks without running: every option's value (for the tests).
  std::map<std::string, std::string> (*parse)(const std::vector<std::string>& rest);
  int (*run)(const Command& command, const std::vector<std::string>& rest);
};

template <class Args>
CommandDoc docOf() {
  return describe(Args::spec());
}

template <class Args>
std::map<std::string, std::string> parseOf(const std::vector<std::string>& rest) {
  return shownValues(Args::spec(), parseCommandLine(Args::spec(), rest).settings);
}

// Parses and checks one command's arguments by its table, then runs it (or prints its usage).
template <class Args, int (*Run)(const Args&)>
int parseAndRun(const Command& command, const std::vector<std::string>& rest) {
  const Parsed<Args> parsed = parseCommandLine(Args::spec(), rest);
  if (parsed.help) {
    printUsage(std::cout, command);
    return 0;
  }
  return Run(parsed.settings);
}

template <class Args, int (*Run)(const Args&)>
constexpr Command command(const char* name, const char* summary) {
  return {name, summary, docOf<Args>, parseOf<Args>, parseAndRun<Args, Run>};
}

constexpr Command kCommands[] = {
    command<ConvertArgs, runConvert>(
        "convert", "convert a light probe to a lat-long environment map (or a cube cross)"),
    command<ViewArgs, runView>("view",
                               "render a perspective view of a probe to EXR (linear) or PNG"),
    command<InfoArgs, runInfo>(
        "info", "describe an image: format, size, dynamic range, repairs, likely mapping"),
    command<ViewsArgs, runViews>(
        "views", "render the standard views of a probe (default: the bundled sample)"),
    command<SolveArgs, runSolve>(
        "solve", "re-solve a scene project: room dimensions, mesh (OBJ/PLY), report (JSON)"),
    command<EstimateArgs, runEstimate>(
        "estimate", "estimate a project's radiometry: reflectances, lights, irradiance volume"),
    command<RenderProjectArgs, runRender>(
        "render", "render a project's augmentation (virtual objects, their shadows) headless"),
    command<HelpArgs, runHelp>("help",
                               "this text, or a command's usage ('relume COMMAND --help' too)"),
};

const Command* findCommand(const std::string& name) {
  for (const Command& c : kCommands) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

std::string mainUsage() {
  std::ostringstream out;
  out << "usage: relume [COMMAND [ARGS...]]\n\n"
         "With no command, relume opens the window. Commands (all headless, no display needed):\n";
  for (const Command& c : kCommands) {
    const std::string synopsis = std::string(c.name) + " " + c.doc().positionalSynopsis();
    out << "  " << std::left << std::setw(18) << synopsis << c.summary << "\n";
  }
  return out.str();
}

std::string usageOf(const Command& command) {
  if (std::string(command.name) == "help") return mainUsage();
  return usageText(command.name, command.doc());
}

void printUsage(std::ostream& out, const Command& command) { out << usageOf(command); }

std::string commandList() {
  std::string out;
  for (const Command& c : kCommands) {
    if (std::string(c.name) == "help") continue;
    out += (out.empty() ? "" : ", ") + std::string(c.name);
  }
  return out;
}

// The unknown-command message, with the nearest command when one is close.
std::string unknownCommand(const std::string& name) {
  std::string message = "unknown command '" + name + "'";
  if (const std::string near = nearestCommand(name); !near.empty()) {
    message += " (did you mean '" + near + "'?)";
  }
  return message + "; commands: " + commandList();
}

int runHelp(const HelpArgs& a) {
  if (a.command.empty()) {
    std::cout << mainUsage();
    return 0;
  }
  const Command* command = findCommand(a.command);
  if (!command) throw UsageError(unknownCommand(a.command));
  printUsage(std::cout, *command);
  return 0;
}

}  // namespace

bool isCommand(const std::string& name) { return findCommand(name) || isHelpFlag(name); }

std::string nearestCommand(const std::string& name) { return nearestName(name, commandNames()); }

std::vector<std::string> commandNames() {
  std::vector<std::string> names;
  for (const Command& c : kCommands) names.emplace_back(c.name);
  return names;
}

CommandDoc commandDoc(const std::string& name) {
  const Command* command = findCommand(name);
  RELUME_REQUIRE(command != nullptr, "no command '" + name + "'");
  return command->doc();
}

std::string commandUsage(const std::string& name) {
  const Command* command = findCommand(name);
  return command ? usageOf(*command) : std::string();
}

std::map<std::string, std::string> parseOnly(const std::vector<std::string>& args) {
  RELUME_REQUIRE(!args.empty(), "a command line starts with the command");
  const Command* command = findCommand(args[0]);
  if (!command) throw UsageError(unknownCommand(args[0]));
  return command->parse(std::vector<std::string>(args.begin() + 1, args.end()));
}

int runCommand(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::cerr << mainUsage();
    return kExitUsage;
  }
  const Command* command = findCommand(isHelpFlag(args[0]) ? "help" : args[0]);
  if (!command) {
    std::cerr << "relume: " << unknownCommand(args[0]) << "\nrun 'relume help' for usage\n";
    return kExitUsage;
  }
  const std::string label = command->name;
  try {
    return command->run(*command, std::vector<std::string>(args.begin() + 1, args.end()));
  } catch (const UsageError& e) {
    std::cerr << "relume " << label << ": " << e.what() << "\n";
    std::cerr << "run 'relume help" << (label == "help" ? std::string() : " " + label)
              << "' for usage\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    // A broken precondition or an exhausted resource: report it rather than crash.
    std::cerr << "relume " << label << ": failed: " << e.what() << "\n";
    return kExitFailure;
  }
}

int renderSampleViews(const std::filesystem::path& probe, const std::filesystem::path& folder) {
  std::vector<std::string> args = {"views", folder.string()};
  if (!probe.empty()) args.push_back(probe.string());
  return runCommand(args);
}

}  // namespace relume::cli
