// Mirror ball (1024 x 1024) to lat-long (2048 x 1024): Relume's convertToLatLong against
// pfspanoramic (Debian pfstools), the converter a user would otherwise reach for, in one run.
//
// Ground truth: a 2048 x 1024 equirectangular map (the bundled hotel-room probe, resampled), from
// which a 1024^2 orthographic mirror ball is rendered with heavy supersampling. Both converters
// turn the ball back into a lat-long map; the error is measured against the ground truth over
// every direction more than 30 degrees from the blind spot (the same mask for both), as the
// solid-angle-weighted mean relative error of RGB.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "bench_report.h"
#include "benchmarks.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_mapping.h"

namespace relume::bench {
namespace {

constexpr int kBallSize = 1024;
constexpr int kMapWidth = 2048;
constexpr int kMapHeight = 1024;
constexpr float kMaskDegrees = 30.0f;

Image resampleLatLong(const Image& source, int width, int height) {
  Image out(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const glm::vec2 p = latlong::pixelFromDirection(
          latlong::directionFromPixel(x, y, width, height), source.width, source.height);
      out.at(x, y) = sampleBilinear(source, p.x, p.y, true);
    }
  }
  return out;
}

/// Solid-angle-weighted mean relative RGB error over directions away from the blind spot.
double maskedError(const Image& actual, const Image& truth, glm::vec3 blind_spot_in_probe) {
  const float cos_mask = std::cos(glm::radians(kMaskDegrees));
  double sum = 0.0, weight = 0.0;
  for (int y = 0; y < truth.height; ++y) {
    const double w = latlong::pixelSolidAngle(y, truth.width, truth.height);
    for (int x = 0; x < truth.width; ++x) {
      const glm::vec3 d = latlong::directionFromPixel(x, y, truth.width, truth.height);
      if (glm::dot(d, blind_spot_in_probe) > cos_mask) continue;
      const glm::vec3 a = actual.at(x, y), t = truth.at(x, y);
      const float floor = 0.01f * std::max(luminance(t), 1e-4f) + 1e-4f;
      double e = 0.0;
      for (int c = 0; c < 3; ++c) e += std::abs(a[c] - t[c]) / std::max(t[c], floor);
      sum += w * e / 3.0;
      weight += w;
    }
  }
  return sum / std::max(weight, 1e-12);
}

Image transformed(const Image& src, int shift, bool flip_x, bool flip_y) {
  Image out(src.width, src.height);
  for (int y = 0; y < src.height; ++y) {
    for (int x = 0; x < src.width; ++x) {
      int sx = flip_x ? src.width - 1 - x : x;
      sx = (sx + shift) % src.width;
      const int sy = flip_y ? src.height - 1 - y : y;
      out.at(x, y) = src.at(sx, sy);
    }
  }
  return out;
}

double runCommandSeconds(const std::string& command) {
  const auto start = std::chrono::steady_clock::now();
  const int rc = std::system(command.c_str());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (rc != 0) throw std::runtime_error("command failed (" + std::to_string(rc) + "): " + command);
  return s;
}

}  // namespace

std::string benchConvert(const BenchContext& context) {
  // Step 1: ground truth and the mirror ball rendered from it.
  auto probe = readImage(context.source_dir / "samples/probes/interior.exr");
  if (!probe) throw std::runtime_error(probe.error().message);
  const Image truth = resampleLatLong(probe->image, kMapWidth, kMapHeight);
  ProbeGeometry ball;
  ball.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball.width = ball.height = kBallSize;
  const Image ball_image = latLongToProbe(truth, ball);
  const glm::vec3 blind_spot = ball.probe_from_mapping * glm::vec3(0, 1, 0);
  const std::filesystem::path ball_exr = context.work_dir / "ball.exr";
  if (Status s = writeExr(ball_exr, ball_image); !s) throw std::runtime_error(s.message());

  const int repeats = context.quick ? 1 : 5;
  Table table({"converter", "settings", "threads", "time (s)", "error (mean rel.)",
               "speed-up over pfspanoramic -o 2 -i"});
  Series relume_series{"Relume", {}, {}};
  Series pfs_series{"pfspanoramic -i", {}, {}};

  // Step 2: pfspanoramic, timed on its own (the pfs stream is raw floats: I/O is negligible).
  const std::filesystem::path pfs_in = context.work_dir / "ball.pfs";
  runCommandSeconds("pfsin " + ball_exr.string() + " > " + pfs_in.string());
  struct PfsRun {
    int oversample;
    double seconds;
    double error;
  };
  std::vector<PfsRun> pfs_runs;
  std::string alignment;
  int best_shift = 0;
  bool best_fx = false, best_fy = false, aligned = false;
  for (int oversample : {1, 2, 3}) {
    if (context.quick && oversample == 3) continue;
    const std::filesystem::path pfs_out = context.work_dir / "pfs_out.pfs";
    const std::filesystem::path exr_out = context.work_dir / "pfs_out.exr";
    const std::string command = "pfspanoramic mirrorball+polar -w " + std::to_string(kMapWidth) +
                                " -h " + std::to_string(kMapHeight) + " --oversample " +
                                std::to_string(oversample) + " --interpolate < " + pfs_in.string() +
                                " > " + pfs_out.string();
    std::vector<double> times;
    for (int r = 0; r < (context.quick ? 1 : 3); ++r) times.push_back(runCommandSeconds(command));
    std::sort(times.begin(), times.end());
    runCommandSeconds("pfsout " + exr_out.string() + " < " + pfs_out.string());
    auto result = readImage(exr_out);
    if (!result) throw std::runtime_error(result.error().message);
    if (result->image.width != kMapWidth || result->image.height != kMapHeight) {
      throw std::runtime_error("pfspanoramic wrote an unexpected size");
    }
    // pfspanoramic's own axes differ from Relume's: find, once, the flip/shift that aligns it
    // best with the ground truth, so its error is not inflated by a convention.
    if (!aligned) {
      double best = INFINITY;
      for (int shift = 0; shift < kMapWidth; shift += kMapWidth / 4) {
        for (bool fx : {false, true}) {
          for (bool fy : {false, true}) {
            const double e =
                maskedError(transformed(result->image, shift, fx, fy), truth, blind_spot);
            if (e < best) best = e, best_shift = shift, best_fx = fx, best_fy = fy;
          }
        }
      }
      aligned = true;
      std::ostringstream a;
      a << "columns shifted by " << best_shift << (best_fx ? ", mirrored left-right" : "")
        << (best_fy ? ", flipped top-bottom" : "");
      alignment = a.str();
    }
    const double error =
        maskedError(transformed(result->image, best_shift, best_fx, best_fy), truth, blind_spot);
    pfs_runs.push_back({oversample, times[times.size() / 2], error});
    pfs_series.seconds.push_back(times[times.size() / 2]);
    pfs_series.errors.push_back(error);
  }
  double reference_seconds = pfs_runs.front().seconds;
  for (const PfsRun& r : pfs_runs)
    if (r.oversample == 2) reference_seconds = r.seconds;

  // Step 3: Relume, all cores and one core, at several supersampling caps.
  struct RelumeRun {
    int samples;
    int threads;
    double seconds;
    double error;
  };
  std::vector<RelumeRun> relume_runs;
  for (int threads : {0, 1}) {
    for (int samples : {1, 2, 4, 8}) {
      if (threads == 1 && samples != 2) continue;
      std::optional<tbb::global_control> limit;
      if (threads == 1) limit.emplace(tbb::global_control::max_allowed_parallelism, 1);
      ConvertOptions options;
      options.width = kMapWidth;
      options.height = kMapHeight;
      options.max_samples_per_axis = samples;
      std::optional<EnvironmentMap> map;
      const double seconds = medianSeconds(
          [&] {
            auto converted = convertToLatLong(ball_image, ball, options);
            if (!converted) throw std::runtime_error(converted.error().message);
            map = std::move(*converted);
          },
          repeats);
      const double error = maskedError(map->radiance, truth, blind_spot);
      relume_runs.push_back({samples, threads, seconds, error});
      if (threads == 0) {
        relume_series.seconds.push_back(seconds);
        relume_series.errors.push_back(error);
      }
    }
  }

  for (const PfsRun& r : pfs_runs) {
    table.addRow({"pfspanoramic", "--oversample " + std::to_string(r.oversample) + " --interpolate",
                  "1", format(r.seconds, 3), format(r.error, 4),
                  format(reference_seconds / r.seconds, 2) + "x"});
  }
  for (const RelumeRun& r : relume_runs) {
    table.addRow({"Relume convertToLatLong",
                  "max " + std::to_string(r.samples) + "x" + std::to_string(r.samples) +
                      " samples (adaptive)",
                  r.threads == 1 ? "1" : std::to_string(tbb::info::default_concurrency()),
                  format(r.seconds, 3), format(r.error, 4),
                  format(reference_seconds / r.seconds, 1) + "x"});
  }
  const std::filesystem::path plot = context.source_dir / "docs/images/bench_convert.png";
  writeTimeErrorPlot(plot, "Mirror ball 1024^2 -> lat-long 2048x1024", "mean relative error",
                     {relume_series, pfs_series});

  std::ostringstream md;
  md << "### Mirror ball to lat-long (1024x1024 -> 2048x1024)\n\n"
     << "Ground truth: the bundled hotel-room panorama resampled to 2048x1024; an orthographic "
        "mirror ball of 1024x1024 pixels rendered from it with supersampling; both converters "
        "map the ball back. Error: solid-angle-weighted mean relative RGB error against the "
        "ground truth over all directions more than "
     << kMaskDegrees << " degrees from the blind spot. pfspanoramic output aligned with "
     << "Relume's axes by the best of 16 flips/shifts (" << alignment
     << "). Time: median of runs; pfspanoramic timed as one process on a pfs stream.\n\n"
     << table.markdown() << "\n![time against error](images/bench_convert.png)\n";
  return md.str();
}

}  // namespace relume::bench
