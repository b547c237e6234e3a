#include "app/cli.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "app/cli_args.h"
#include "app/cli_estimate.h"
#include "app/cli_probe.h"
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

// ---------------------------------------------------------------------------------------------
// Usage texts

constexpr const char* kMappingUsage = R"(
Probe mapping options:
  --mapping M        equirect | mirrorball | mirrorball-perspective | angular | cubecross
                     (default: guessed from the shape: 2:1 is equirect, exactly 4:3 a cube
                     cross, anything else a mirror ball)
  --circle C         the ball's (or angular map's) circle: CX,CY,R in pixels (y down),
                     detect (the default for a mirror ball: found in the image, else the
                     inscribed circle) or inscribed (the largest centred disc; the only
                     choice besides CX,CY,R for an angular map)
  --detect-circle    the same as --circle detect
  --camera-fov DEG   mirrorball-perspective: the camera's vertical field of view (default 20)
  --blind-spot DEG   half-angle of the invalid cone behind a mirror ball (default 20)
  --rotate Y,P,R     the probe's orientation in degrees: probe_from_mapping =
                     Rz(-yaw) * Rx(pitch) * Ry(roll); applied to a direction, first roll
                     about forward (+Y, positive tilts up towards right), then pitch about
                     +X (positive tilts forward up), then yaw about +Z (positive turns right)
)";

constexpr const char* kConvertUsage = R"(usage: relume convert IN OUT [options]

Converts a light probe IN (EXR, HDR, PFM, PNG, JPEG) to a lat-long map written to OUT
(.exr, .png, .hdr or .pfm by extension). An EXR gets the confidence as its alpha channel
unless --confidence writes it separately.

Options:
  --width W          lat-long width (default: the input's width for an equirect, twice the
                     ball's diameter for a mirror ball or angular map)
  --height H         lat-long height (default W / 2)
  --confidence F     write the confidence (0 = unseen, 1 = well seen) to F
  --sharpened F      also write a Laplacian-sharpened copy for display to F (paper, sec. 3)
  --sharpen AMOUNT   sharpening amount for --sharpened (default 0.5)
  --to M             write OUT in mapping M instead: equirect (default), cubecross,
                     mirrorball or angular (for inspection; made from the lat-long map)
  --face N           with --to: cube face size N (the cross is 4N x 3N), or the side of the
                     ball/disc image (default: lat-long width / 4, or its height)
  --exposure STOPS   a PNG OUT: multiply radiance by 2^STOPS (default auto: the map's key
                     brought to middle grey)
)";

constexpr const char* kViewUsage = R"(usage: relume view IN OUT [options]

Renders a perspective view from the probe centre to OUT: .exr stays linear, .png (and .hdr,
.pfm) by extension; PNG is tone mapped. Uses the GL renderer on a headless context and falls
back to the CPU reference renderer when no GL context can be made.

Options:
  --yaw DEG          turn right from the panorama centre (default 0)
  --pitch DEG        tilt up (default 0)
  --fov DEG          vertical field of view of the view (default 70)
  --size WxH         image size (default 960x540)
  --exposure STOPS   PNG: multiply radiance by 2^STOPS (default auto: the view's key, its
                     log-average luminance, brought to middle grey)
  --srgb             PNG: sRGB transfer curve (the default)
  --gamma G          PNG: a plain 1/G power curve instead of sRGB
  --cpu              render with the CPU reference renderer
)";

constexpr const char* kInfoUsage = R"(usage: relume info IN [--json]

Describes an image: format and encoding, size, luminance range and dynamic range in stops,
the pixels that were repaired (NaN, Inf, negative), whether it is 8-bit, and the mapping
`convert` would guess (2:1 -> equirect, else a mirror ball, with or without a detected disc).

Options:
  --json             print one JSON object instead of text
)";

constexpr const char* kViewsUsage = R"(usage: relume views OUTDIR [IN] [options]

Renders the standard views of the probe IN (default: the bundled samples/probes/interior.exr,
searched beside the executable and its parent folders, then in the current folder) into
OUTDIR (created): front, right, back, left, up and down as PNG and EXR, plus the whole
lat-long map as latlong.png and latlong.exr; prints the folder and the files.

Options:
  --size WxH         view size (default 960x540)
  --fov DEG          vertical field of view of the views (default 90)
  --exposure STOPS   PNG exposure (default auto: the panorama's key brought to middle grey,
                     one exposure for all the views)
  --cpu              render with the CPU reference renderer
)";

// The command table's lookups (defined with the table, after the commands).
struct Command;
const Command* findCommand(const std::string& name);
void printUsage(std::ostream& out, const Command& command);
std::string mainUsage();

// ---------------------------------------------------------------------------------------------
// Shared helpers

bool isHelpFlag(const std::string& arg) { return arg == "--help" || arg == "-h"; }

// Empty when writeImage can write `path`, else the usage error.
std::string checkOutputPath(const std::string& what, const fs::path& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".exr" || ext == ".png" || ext == ".hdr" || ext == ".pfm") return {};
  return what + " '" + path.string() + "': unsupported extension '" + ext +
         "' (use .exr, .png, .hdr or .pfm)";
}

// "123 ms" since `start`; formatted apart so that std::cout's flags never change.
std::string elapsedSince(std::chrono::steady_clock::time_point start) {
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream out;
  out << std::fixed << std::setprecision(0) << ms << " ms";
  return out.str();
}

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

// --exposure STOPS or auto: unset means automatic.
std::optional<float> parseExposure(const std::string& option, const std::string& value) {
  if (value == "auto") return std::nullopt;
  return parseFloat(option, value);
}

// The tone of an 8-bit output: `exposure` when given, else the automatic exposure of `image`
// (autoExposure; a lat-long map weighted by solid angle), said on stdout.
ToneMap toneFor(ToneMap tone, const std::optional<float>& exposure, const Image& image,
                bool latlong, const char* of_what) {
  if (exposure) {
    tone.exposure_stops = *exposure;
    return tone;
  }
  const AutoExposure automatic = autoExposure(image, latlong);
  tone.exposure_stops = automatic.exposure_stops;
  std::ostringstream out;
  out << std::showpos << std::fixed << std::setprecision(2) << automatic.exposure_stops;
  std::cout << "exposure: auto " << out.str() << " stops (the key of " << of_what << ", "
            << std::setprecision(3) << automatic.key << ", to middle grey; " << std::setprecision(1)
            << std::fixed << 100.0 * automatic.clipped_fraction
            << " % clipped; --exposure overrides)\n";
  std::cout.unsetf(std::ios::fixed);
  return tone;
}

// ---------------------------------------------------------------------------------------------
// relume convert

struct ConvertArgs {
  bool help = false;
  fs::path input, output;
  ProbeArgs probe;
  std::optional<int> width, height;
  std::optional<fs::path> confidence, sharpened;
  std::optional<float> sharpen;  // amount; default 0.5 when --sharpened is given
  std::optional<ProbeMapping> to;
  std::optional<int> face;
  std::optional<float> exposure;  // 8-bit outputs; unset: automatic

  static ConvertArgs parse(ArgCursor& args) {
    ConvertArgs a;
    std::vector<std::string> positionals;
    while (!args.done()) {
      const std::string arg = args.next();
      if (isHelpFlag(arg)) {
        a.help = true;
      } else if (a.probe.parse(arg, args)) {
      } else if (arg == "--fov") {
        throw UsageError("--fov is a view's field of view; the ball camera's is --camera-fov");
      } else if (arg == "--width") {
        a.width = parsePositiveInt(arg, args.value(arg));
      } else if (arg == "--height") {
        a.height = parsePositiveInt(arg, args.value(arg));
      } else if (arg == "--confidence") {
        a.confidence = args.value(arg);
      } else if (arg == "--sharpened") {
        a.sharpened = args.value(arg);
      } else if (arg == "--sharpen") {
        a.sharpen = parseFloat(arg, args.value(arg));
      } else if (arg == "--to") {
        const std::string name = args.value(arg);
        a.to = parseMapping(name);
        if (!a.to) {
          throw UsageError("--to: expected equirect, cubecross, mirrorball or angular, got '" +
                           name + "'");
        }
      } else if (arg == "--face") {
        a.face = parsePositiveInt(arg, args.value(arg));
      } else if (arg == "--exposure") {
        a.exposure = parseExposure(arg, args.value(arg));
      } else {
        collectPositional(arg, &positionals);
      }
    }
    if (a.help) return a;
    checkPositionalCount(positionals, 2, 2, "IN OUT");
    a.input = positionals[0];
    a.output = positionals[1];
    return a;
  }

  std::string check() const {
    if (std::string problem = probe.check(); !problem.empty()) return problem;
    if (std::string problem = checkOutputPath("OUT", output); !problem.empty()) return problem;
    if (confidence) {
      if (std::string p = checkOutputPath("--confidence", *confidence); !p.empty()) return p;
    }
    if (sharpened) {
      if (std::string p = checkOutputPath("--sharpened", *sharpened); !p.empty()) return p;
    }
    if (sharpen && !sharpened) return "--sharpen needs --sharpened FILE";
    if (sharpen && *sharpen < 0.0f) return "--sharpen: the amount must be >= 0";
    if (face && (!to || *to == ProbeMapping::kEquirect)) {
      return "--face needs --to cubecross, mirrorball or angular";
    }
    if (to && *to == ProbeMapping::kMirrorBallPerspective) {
      return "--to mirrorball-perspective is not supported (use mirrorball)";
    }
    return {};
  }
};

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
  source.latlong_width = a.width.value_or(0);
  source.latlong_height = a.height.value_or(0);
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
    const float amount = a.sharpen.value_or(0.5f);
    if (Status s = writeImage(*a.sharpened, laplacianSharpen(map->radiance, amount)); !s) {
      return commandFailure("convert", s.message());
    }
    std::cout << "wrote " << a.sharpened->string() << ": sharpened (amount " << amount << ")\n";
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// relume view

struct ViewArgs {
  bool help = false;
  fs::path input, output;
  ProbeArgs probe;
  ViewCamera camera;
  glm::ivec2 size{960, 540};
  ToneMap tone;
  std::optional<float> exposure;  // unset: automatic
  bool gamma_given = false, srgb_given = false;
  bool cpu = false;

  static ViewArgs parse(ArgCursor& args) {
    ViewArgs a;
    std::vector<std::string> positionals;
    while (!args.done()) {
      const std::string arg = args.next();
      if (isHelpFlag(arg)) {
        a.help = true;
      } else if (a.probe.parse(arg, args)) {
      } else if (arg == "--yaw") {
        a.camera.yaw_deg = parseFloat(arg, args.value(arg));
      } else if (arg == "--pitch") {
        a.camera.pitch_deg = parseFloat(arg, args.value(arg));
      } else if (arg == "--fov") {
        a.camera.fov_y_deg = parsePositiveFloat(arg, args.value(arg));
      } else if (arg == "--size") {
        a.size = parseSize(arg, args.value(arg));
      } else if (arg == "--exposure") {
        a.exposure = parseExposure(arg, args.value(arg));
      } else if (arg == "--gamma") {
        a.tone.gamma = parsePositiveFloat(arg, args.value(arg));
        a.tone.srgb = false;
        a.gamma_given = true;
      } else if (arg == "--srgb") {
        args.noValue(arg);
        a.srgb_given = true;
      } else if (arg == "--cpu") {
        args.noValue(arg);
        a.cpu = true;
      } else {
        collectPositional(arg, &positionals);
      }
    }
    if (a.help) return a;
    checkPositionalCount(positionals, 2, 2, "IN OUT");
    a.input = positionals[0];
    a.output = positionals[1];
    return a;
  }

  std::string check() const {
    if (std::string problem = probe.check(); !problem.empty()) return problem;
    if (std::string problem = checkOutputPath("OUT", output); !problem.empty()) return problem;
    if (gamma_given && srgb_given) return "--gamma and --srgb exclude each other";
    if (!(camera.fov_y_deg >= 1.0f && camera.fov_y_deg <= 170.0f)) {
      return "--fov: the field of view must be in [1, 170] degrees";
    }
    if (camera.pitch_deg < -90.0f || camera.pitch_deg > 90.0f) {
      return "--pitch: must be in [-90, 90] degrees";
    }
    if (size.x > 16384 || size.y > 16384) return "--size: at most 16384 x 16384";
    return {};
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
  ViewRenderer renderer(a.cpu);
  renderer.setEnvironment(map->radiance);
  const Image view = renderer.render(a.camera, a.size.x, a.size.y);
  const std::string elapsed = elapsedSince(start);
  if (!renderer.usingGl() && !a.cpu) std::cout << "note: ";
  std::cout << "renderer: " << renderer.note() << "\n";

  const bool eight_bit = lowerExtension(a.output) == ".png";
  const ToneMap tone = eight_bit ? toneFor(a.tone, a.exposure, view, false, "the view") : a.tone;
  if (Status s = writeImage(a.output, view, tone); !s) return commandFailure("view", s.message());
  std::cout << "wrote " << a.output.string() << ": " << view.width << " x " << view.height
            << " view (yaw " << a.camera.yaw_deg << ", pitch " << a.camera.pitch_deg << ", fov "
            << a.camera.fov_y_deg << ") rendered in " << elapsed << "\n";
  return 0;
}

// ---------------------------------------------------------------------------------------------
// relume info

struct InfoArgs {
  bool help = false;
  bool json = false;
  fs::path input;

  static InfoArgs parse(ArgCursor& args) {
    InfoArgs a;
    std::vector<std::string> positionals;
    while (!args.done()) {
      const std::string arg = args.next();
      if (isHelpFlag(arg)) {
        a.help = true;
      } else if (arg == "--json") {
        args.noValue(arg);
        a.json = true;
      } else {
        collectPositional(arg, &positionals);
      }
    }
    if (a.help) return a;
    checkPositionalCount(positionals, 1, 1, "IN");
    a.input = positionals[0];
    return a;
  }

  std::string check() const { return {}; }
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
  bool help = false;
  fs::path folder, input;  // input empty: the bundled sample
  ProbeArgs probe;
  glm::ivec2 size{960, 540};
  float fov_deg = 90.0f;
  ToneMap tone;
  std::optional<float> exposure;  // unset: automatic, one for all the views
  bool cpu = false;

  static ViewsArgs parse(ArgCursor& args) {
    ViewsArgs a;
    std::vector<std::string> positionals;
    while (!args.done()) {
      const std::string arg = args.next();
      if (isHelpFlag(arg)) {
        a.help = true;
      } else if (a.probe.parse(arg, args)) {
      } else if (arg == "--size") {
        a.size = parseSize(arg, args.value(arg));
      } else if (arg == "--fov") {
        a.fov_deg = parsePositiveFloat(arg, args.value(arg));
      } else if (arg == "--exposure") {
        a.exposure = parseExposure(arg, args.value(arg));
      } else if (arg == "--cpu") {
        args.noValue(arg);
        a.cpu = true;
      } else {
        collectPositional(arg, &positionals);
      }
    }
    if (a.help) return a;
    checkPositionalCount(positionals, 1, 2, "OUTDIR [IN]");
    a.folder = positionals[0];
    if (positionals.size() > 1) a.input = positionals[1];
    return a;
  }

  std::string check() const {
    if (std::string problem = probe.check(); !problem.empty()) return problem;
    if (!(fov_deg >= 1.0f && fov_deg <= 170.0f)) return "--fov: must be in [1, 170] degrees";
    if (size.x > 16384 || size.y > 16384) return "--size: at most 16384 x 16384";
    return {};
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
  const ToneMap tone = toneFor(a.tone, a.exposure, map->radiance, true, "the panorama");
  auto write = [&](const fs::path& path, const Image& image) {
    Status s = writeImage(path, image, tone);
    if (s) written.push_back(path);
    return s;
  };
  ViewRenderer renderer(a.cpu);
  renderer.setEnvironment(map->radiance);
  for (const StandardView& v : kStandardViews) {
    ViewCamera camera;
    camera.yaw_deg = v.yaw_deg;
    camera.pitch_deg = v.pitch_deg;
    camera.fov_y_deg = a.fov_deg;
    const Image view = renderer.render(camera, a.size.x, a.size.y);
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

// Parses, checks and runs one command's arguments with its Args type.
template <class Args, int (*Run)(const Args&)>
int parseAndRun(const Command& command, const std::vector<std::string>& rest) {
  ArgCursor cursor(rest);
  const Args args = Args::parse(cursor);
  if (args.help) {
    printUsage(std::cout, command);
    return 0;
  }
  if (const std::string problem = args.check(); !problem.empty()) throw UsageError(problem);
  return Run(args);
}

int runHelp(const Command&, const std::vector<std::string>& rest);

// The subcommands: dispatch, `relume help`, every usage text and the unknown-command message
// come from this one table.
struct Command {
  const char* name;
  const char* synopsis;  // as `relume help` lists it
  const char* summary;
  const char* usage;   // `relume help NAME`
  bool probe_options;  // the usage ends with the probe options (kMappingUsage)
  int (*run)(const Command& command, const std::vector<std::string>& rest);
};

constexpr Command kCommands[] = {
    {"convert", "convert IN OUT",
     "convert a light probe to a lat-long environment map (or a cube cross)", kConvertUsage, true,
     parseAndRun<ConvertArgs, runConvert>},
    {"view", "view IN OUT", "render a perspective view of a probe to EXR (linear) or PNG",
     kViewUsage, true, parseAndRun<ViewArgs, runView>},
    {"info", "info IN", "describe an image: format, size, dynamic range, repairs, likely mapping",
     kInfoUsage, false, parseAndRun<InfoArgs, runInfo>},
    {"views", "views OUTDIR [IN]",
     "render the standard views of a probe (default: the bundled sample)", kViewsUsage, true,
     parseAndRun<ViewsArgs, runViews>},
    {"solve", "solve PROJECT",
     "re-solve a scene project: room dimensions, mesh (OBJ/PLY), report (JSON)", nullptr, false,
     parseAndRun<SolveArgs, runSolve>},
    {"estimate", "estimate PROJECT",
     "estimate a project's radiometry: reflectances, lights, irradiance volume", nullptr, false,
     parseAndRun<EstimateArgs, runEstimate>},
    {"help", "help [COMMAND]", "this text, or a command's usage ('relume COMMAND --help' too)",
     nullptr, false, runHelp},
};

const char* usageText(const Command& command) {
  // solve's and estimate's texts live beside their commands (cli_solve.cpp, cli_estimate.cpp).
  if (command.usage) return command.usage;
  if (std::string(command.name) == "solve") return kSolveUsage;
  if (std::string(command.name) == "estimate") return kEstimateUsage;
  return "";
}

const Command* findCommand(const std::string& name) {
  for (const Command& c : kCommands) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

void printUsage(std::ostream& out, const Command& command) {
  if (std::string(command.name) == "help") {
    out << mainUsage();
    return;
  }
  out << usageText(command);
  if (command.probe_options) out << kMappingUsage;
}

std::string commandList() {
  std::string out;
  for (const Command& c : kCommands) {
    if (std::string(c.name) == "help") continue;
    out += (out.empty() ? "" : ", ") + std::string(c.name);
  }
  return out;
}

std::string mainUsage() {
  std::ostringstream out;
  out << "usage: relume [COMMAND [ARGS...]]\n\n"
         "With no command, relume opens the window. Commands (all headless, no display needed):\n";
  for (const Command& c : kCommands) {
    out << "  " << std::left << std::setw(18) << c.synopsis << c.summary << "\n";
  }
  return out.str();
}

// The unknown-command message, with the nearest command when one is close.
std::string unknownCommand(const std::string& name) {
  std::string message = "unknown command '" + name + "'";
  if (const std::string near = nearestCommand(name); !near.empty()) {
    message += " (did you mean '" + near + "'?)";
  }
  return message + "; commands: " + commandList();
}

int runHelp(const Command&, const std::vector<std::string>& rest) {
  if (rest.empty()) {
    std::cout << mainUsage();
    return 0;
  }
  if (rest.size() > 1) throw UsageError("unexpected argument '" + rest[1] + "'");
  const Command* command = findCommand(rest[0]);
  if (!command) throw UsageError(unknownCommand(rest[0]));
  printUsage(std::cout, *command);
  return 0;
}

}  // namespace

bool isCommand(const std::string& name) { return findCommand(name) || isHelpFlag(name); }

std::string nearestCommand(const std::string& name) {
  // Levenshtein distance, with a swap of two neighbours counting as one edit ("veiw").
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<int>> d(a.size() + 1, std::vector<int>(b.size() + 1));
    for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = static_cast<int>(i);
    for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = static_cast<int>(j);
    for (std::size_t i = 1; i <= a.size(); ++i) {
      for (std::size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min(
            {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
      }
    }
    return d[a.size()][b.size()];
  };
  std::string best;
  int best_distance = 3;  // at most two edits away
  for (const Command& c : kCommands) {
    const int dist = distance(name, c.name);
    if (dist < best_distance) {
      best = c.name;
      best_distance = dist;
    }
  }
  return best;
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
