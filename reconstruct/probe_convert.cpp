// Probe image <-> lat-long resampling (reconstruct/probe_mapping.h): footprint-adaptive
// supersampling with bilinear taps, and the confidence channel.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "reconstruct/latlong.h"
#include "reconstruct/probe_mapping.h"
#include "reconstruct/probe_mapping_internal.h"

namespace relume {
namespace {

constexpr double kPi = 3.14159265358979323846;

using detail::MappedPixel;
using detail::PreparedMapping;

// A point of the lat-long sphere with its local east and north unit tangents (probe frame).
struct SpherePoint {
  glm::dvec3 dir, east, north;
  double cos_lat;
};

SpherePoint spherePoint(double u, double v) {
  const double phi = 2.0 * kPi * (u - 0.5);
  const double theta = kPi * (0.5 - v);
  const double sp = std::sin(phi), cp = std::cos(phi), st = std::sin(theta), ct = std::cos(theta);
  return {glm::dvec3(ct * sp, ct * cp, st), glm::dvec3(cp, -sp, 0.0),
          glm::dvec3(-st * sp, -st * cp, ct), ct};
}

glm::dvec3 directionFromUv(double u, double v) { return spherePoint(u, v).dir; }

// Source-pixel derivative along one tangent direction (pixels per radian), from one-sided
// differences; the smaller side wins so that a jump (cube face change, equirect seam handled by
// wrapping, a neighbour beyond the rim) never inflates the footprint. Nothing if both sides fail.
std::optional<glm::dvec2> sourceDerivative(const PreparedMapping& map, const glm::dvec2& p0,
                                           glm::dvec3 dir, glm::dvec3 tangent, double h) {
  std::optional<glm::dvec2> best;
  for (double sign : {1.0, -1.0}) {
    const glm::dvec3 moved = glm::normalize(dir + (sign * h) * tangent);
    const auto p = map.pixelFromNative(moved);
    if (!p) continue;
    glm::dvec2 delta = (p->pixel - p0) * sign;
    if (map.mapping() == ProbeMapping::kEquirect) {
      const double w = map.width();
      delta.x -= w * std::round(delta.x / w);  // the seam wraps
    }
    const glm::dvec2 derivative = delta / h;
    if (!best || glm::dot(derivative, derivative) < glm::dot(*best, *best)) best = derivative;
  }
  return best;
}

// Smallest singular value of the 2x2 matrix [a b] (columns): the sampling density in the
// most stretched direction.
double smallestSingularValue(glm::dvec2 a, glm::dvec2 b) {
  const double sum = glm::dot(a, a) + glm::dot(b, b);
  const double det = a.x * b.y - a.y * b.x;
  const double disc = std::sqrt(std::max(0.0, sum * sum - 4.0 * det * det));
  return std::sqrt(std::max(0.0, 0.5 * (sum - disc)));
}

// Source samples per radian in the worst direction at a native direction (0 where unseen).
double sourceDensity(const PreparedMapping& map, glm::dvec3 dir, double h) {
  const auto p0 = map.pixelFromNative(dir);
  if (!p0) return 0.0;
  glm::dvec3 any = std::abs(dir.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 t1 = glm::normalize(glm::cross(dir, any));
  const glm::dvec3 t2 = glm::cross(dir, t1);
  const auto d1 = sourceDerivative(map, p0->pixel, dir, t1, h);
  const auto d2 = sourceDerivative(map, p0->pixel, dir, t2, h);
  if (!d1 || !d2) return 0.0;
  return smallestSingularValue(*d1, *d2);
}

bool insideImage(const PreparedMapping& map, glm::dvec2 p) {
  if (map.mapping() == ProbeMapping::kEquirect) return true;
  return p.x >= 0.0 && p.y >= 0.0 && p.x <= map.width() && p.y <= map.height();
}

int samplesFor(double footprint_px, int cap) {
  // The small slack keeps an exact 1:1 footprint (rounding noise above 1.0) at one sample.
  return std::clamp(static_cast<int>(std::ceil(footprint_px - 1e-3)), 1, cap);
}

// Serialises progress reports and keeps them monotonic across worker threads.
class ProgressReporter {
 public:
  ProgressReporter(const std::function<void(float)>& callback, int total)
      : callback_(callback), total_(std::max(1, total)), step_(std::max(1, total / 100)) {}
  void rowDone() {
    const int done = ++done_;
    if (!callback_ || (done % step_ != 0 && done != total_)) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const float fraction = static_cast<float>(done) / static_cast<float>(total_);
    if (fraction > last_) {
      last_ = fraction;
      callback_(fraction);
    }
  }

 private:
  const std::function<void(float)>& callback_;
  int total_;
  int step_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
  float last_ = 0.0f;
};

}  // namespace

// Confidence (documented here, used by radiometry as a weight):
//   confidence = coverage * clamp(sigma_src / sigma_ref, 0, 1)
// coverage: the fraction of the pixel's sub-samples the probe saw (0 in the blind spot, beyond
// the rim, outside the image; fractional on their borders). sigma_src: the source's sampling
// density at the pixel's direction in its most stretched direction, the smallest singular value
// of d(source pixel)/d(direction) in pixels per radian (a mirror ball's rim stretches radially:
// sigma_src -> 0, although its area density is constant). sigma_ref = min(sigma_out, sigma_best):
// the output's own density at the equator, min(W / 2pi, H / pi), unless the source is coarser
// everywhere, then the source's best density (its ball/disc centre, face centre or equator).
// So a direction sampled as well as the output needs, or as well as the probe can, has 1, and it
// falls continuously to 0 towards the rim. Balls and discs also ramp it from 0 half a source
// pixel inside the rim (or the image border) to 1 at 2.5 pixels, where the background bleeds in.
Expected<EnvironmentMap> convertToLatLong(const Image& probe, const ProbeGeometry& geometry,
                                          const ConvertOptions& options) {
  if (probe.empty() || probe.pixels.size() != static_cast<size_t>(probe.width) * probe.height)
    return Error{"cannot convert an empty probe image"};
  if (const std::string why = geometry.check(); !why.empty())
    return Error{"cannot convert probe (" + std::string(mappingName(geometry.mapping)) +
                 "): " + why};
  if (probe.width != geometry.width || probe.height != geometry.height) {
    return Error{"probe image is " + std::to_string(probe.width) + "x" +
                 std::to_string(probe.height) + " but its geometry says " +
                 std::to_string(geometry.width) + "x" + std::to_string(geometry.height)};
  }
  if (!options.check()) {
    return Error{"invalid conversion options: output " + std::to_string(options.width) + "x" +
                 std::to_string(options.height) + ", " +
                 std::to_string(options.max_samples_per_axis) + " samples per axis"};
  }
  const int out_w = options.width;
  const int out_h = options.outputHeight();
  if (static_cast<double>(out_w) * out_h > static_cast<double>(size_t(1) << 28))
    return Error{"output lat-long map " + std::to_string(out_w) + "x" + std::to_string(out_h) +
                 " is too large"};

  const PreparedMapping map(geometry);
  const bool wrap_x = geometry.mapping == ProbeMapping::kEquirect;
  // A silly cap (thousands per axis) would look like a hang: 64^2 taps bound any footprint.
  const int cap = std::min(options.max_samples_per_axis, 64);
  // Finite-difference step: a quarter of an output row, small against any footprint.
  const double h = 0.25 * kPi / out_h;
  const double sigma_out = std::min(out_w / (2.0 * kPi), out_h / kPi);
  const double sigma_best = sourceDensity(map, map.referenceDirection(), 1e-4);
  const double sigma_ref = std::max(1e-12, std::min(sigma_out, sigma_best));

  EnvironmentMap env;
  env.radiance = Image(out_w, out_h);
  env.confidence = ScalarImage(out_w, out_h);
  ProgressReporter progress(options.on_progress, out_h);
  auto cancelled = [&] {
    return options.cancel && options.cancel->load(std::memory_order_relaxed);
  };

  tbb::parallel_for(tbb::blocked_range<int>(0, out_h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (cancelled()) return;
      for (int x = 0; x < out_w; ++x) {
        // Footprint of the output pixel in the source, from the derivatives along the local
        // east (u) and north (v) tangents.
        const SpherePoint centre = spherePoint((x + 0.5) / out_w, (y + 0.5) / out_h);
        const glm::dvec3 dir = map.nativeFromProbe(centre.dir);
        const glm::dvec3 east = map.nativeFromProbe(centre.east);
        const glm::dvec3 north = map.nativeFromProbe(centre.north);
        int nx = 2, ny = 2;  // unseen centre: a few samples still find a partly seen pixel
        double density_term = 0.0;
        if (const auto p0 = map.pixelFromNative(dir)) {
          const auto de = sourceDerivative(map, p0->pixel, dir, east, h);
          const auto dn = sourceDerivative(map, p0->pixel, dir, north, h);
          if (de && dn) {
            const double pixel_east = 2.0 * kPi * centre.cos_lat / out_w;  // radians
            const double pixel_north = kPi / out_h;
            nx = samplesFor(glm::length(*de) * pixel_east, cap);
            ny = samplesFor(glm::length(*dn) * pixel_north, cap);
            density_term = std::clamp(smallestSingularValue(*de, *dn) / sigma_ref, 0.0, 1.0);
            // The last pixels inside a ball's rim mix with the background (lens blur,
            // anti-aliasing): no confidence within half a pixel, full from 2.5 pixels in.
            density_term *= std::clamp((map.edgeDistancePx(p0->pixel) - 0.5) / 2.0, 0.0, 1.0);
          }
        }
        // Stratified sub-samples on a regular nx x ny grid inside the output pixel, placed in
        // lat-long space so that seam and poles are ordinary directions.
        glm::dvec3 sum(0.0);
        int seen = 0;
        for (int j = 0; j < ny; ++j) {
          const double v = (y + (j + 0.5) / ny) / out_h;
          for (int i = 0; i < nx; ++i) {
            const double u = (x + (i + 0.5) / nx) / out_w;
            const glm::dvec3 d = map.nativeFromProbe(directionFromUv(u, v));
            if (map.inBlindSpot(d)) continue;
            const auto p = map.pixelFromNative(d);
            if (!p || !insideImage(map, p->pixel)) continue;
            const glm::dvec2 tap = map.clampTap(*p);
            sum += glm::dvec3(sampleBilinear(probe, static_cast<float>(tap.x),
                                             static_cast<float>(tap.y), wrap_x));
            ++seen;
          }
        }
        if (seen > 0) env.radiance.at(x, y) = glm::vec3(sum / static_cast<double>(seen));
        const double coverage = static_cast<double>(seen) / (nx * ny);
        env.confidence.at(x, y) = static_cast<float>(coverage * density_term);
      }
      progress.rowDone();
    }
  });
  if (cancelled()) return Error{"conversion cancelled"};
  return env;
}

Image latLongToProbe(const Image& latlong, const ProbeGeometry& geometry) {
  RELUME_REQUIRE(!latlong.empty(), "empty lat-long map");
  const std::string why = geometry.check();
  RELUME_REQUIRE(why.empty(), why);
  const PreparedMapping map(geometry);
  Image out(geometry.width, geometry.height);
  const int lw = latlong.width, lh = latlong.height;
  const double latlong_density = std::max(lw / (2.0 * kPi), lh / kPi);  // pixels per radian
  auto angle = [](glm::dvec3 a, glm::dvec3 b) {
    return 2.0 * std::asin(std::min(1.0, 0.5 * glm::length(a - b)));
  };
  auto sample = [&](glm::dvec3 native) {
    const glm::vec2 p = latlong::pixelFromDirection(glm::vec3(map.probeFromNative(native)), lw, lh);
    return glm::dvec3(sampleBilinear(latlong, p.x, p.y, true));
  };

  tbb::parallel_for(
      tbb::blocked_range<int>(0, geometry.height), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
          for (int x = 0; x < geometry.width; ++x) {
            const glm::dvec2 c(x + 0.5, y + 0.5);
            // Footprint in the lat-long map from the directions of the pixel's edge midpoints; a
            // pixel whose centre is outside the mapping but a corner inside is on the rim: a 4x4
            // grid gives it its partial coverage (an anti-aliased ball edge, as a camera would).
            int nx = 1, ny = 1;
            const auto d0 = map.nativeFromPixel(c);
            if (d0) {
              const auto dl = map.nativeFromPixel(c - glm::dvec2(0.5, 0.0));
              const auto dr = map.nativeFromPixel(c + glm::dvec2(0.5, 0.0));
              const auto du = map.nativeFromPixel(c - glm::dvec2(0.0, 0.5));
              const auto dd = map.nativeFromPixel(c + glm::dvec2(0.0, 0.5));
              const double fx = (dl && dr) ? angle(*dl, *dr)
                                           : 2.0 * angle(*d0, dl   ? *dl
                                                              : dr ? *dr
                                                                   : *d0);
              const double fy = (du && dd) ? angle(*du, *dd)
                                           : 2.0 * angle(*d0, du   ? *du
                                                              : dd ? *dd
                                                                   : *d0);
              nx = samplesFor(fx * latlong_density, 8);
              ny = samplesFor(fy * latlong_density, 8);
              if (!(dl && dr && du && dd)) nx = ny = std::max({nx, ny, 4});
            } else {
              bool corner = false;
              for (double cx : {0.0, 1.0})
                for (double cy : {0.0, 1.0})
                  corner = corner || map.nativeFromPixel({x + cx, y + cy}).has_value();
              if (!corner) continue;
              nx = ny = 4;
            }
            glm::dvec3 sum(0.0);
            for (int j = 0; j < ny; ++j) {
              for (int i = 0; i < nx; ++i) {
                const auto d = map.nativeFromPixel({x + (i + 0.5) / nx, y + (j + 0.5) / ny});
                if (d) sum += sample(*d);
              }
            }
            out.at(x, y) = glm::vec3(sum / static_cast<double>(nx * ny));
          }
        }
      });
  return out;
}

}  // namespace relume
