// Probe image <-> lat-long resampling (reconstruct/probe/probe_mapping.h): footprint-adaptive
// supersampling with bilinear taps, and the confidence channel.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <tbb/blocked_range.h>
#include <vector>

#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_mapping.h"
#include "reconstruct/probe/probe_mapping_internal.h"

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

SpherePoint spherePoint(double sp, double cp, double st, double ct) {
  return {glm::dvec3(ct * sp, ct * cp, st), glm::dvec3(cp, -sp, 0.0),
          glm::dvec3(-st * sp, -st * cp, ct), ct};
}

// Sines and cosines of the pixel-centre longitudes (per column) or latitudes (per row): the
// conversion loop then needs no trigonometry for the common one-sample pixel.
struct AngleTable {
  std::vector<double> sin, cos;
};
// (sin, cos) of the angle offsets of sub-sample i of n within a pixel, (i + 0.5) / n - 0.5
// pixels of `radians_per_pixel`, for every n up to the cap.
class OffsetTable {
 public:
  OffsetTable(int cap, double radians_per_pixel) : cap_(cap), table_(cap * cap) {
    for (int n = 1; n <= cap; ++n) {
      for (int i = 0; i < n; ++i) {
        const double a = radians_per_pixel * ((i + 0.5) / n - 0.5);
        table_[(n - 1) * cap + i] = glm::dvec2(std::sin(a), std::cos(a));
      }
    }
  }
  glm::dvec2 at(int n, int i) const { return table_[(n - 1) * cap_ + i]; }

 private:
  int cap_;
  std::vector<glm::dvec2> table_;
};

AngleTable angleTable(int n, double scale, double offset) {
  AngleTable t;
  t.sin.resize(n);
  t.cos.resize(n);
  for (int i = 0; i < n; ++i) {
    const double a = scale * ((i + 0.5) / n - offset);
    t.sin[i] = std::sin(a);
    t.cos[i] = std::cos(a);
  }
  return t;
}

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

  const AngleTable longitudes = angleTable(out_w, 2.0 * kPi, 0.5);  // phi = 2pi (u - 0.5)
  const AngleTable latitudes = angleTable(out_h, -kPi, 0.5);        // theta = pi (0.5 - v)
  const OffsetTable lon_offsets(cap, 2.0 * kPi / out_w);
  const OffsetTable lat_offsets(cap, -kPi / out_h);

  // Each output pixel centre is mapped once; the footprint comes from the differences to its
  // four neighbours' mapped centres (rows above and below kept in a rolling buffer), the
  // smaller of the two one-sided differences per axis so that a jump (cube face change, the
  // rim) never inflates it.
  using MappedRow = std::vector<std::optional<MappedPixel>>;
  auto mapRow = [&](int y, MappedRow& row) {
    row.assign(out_w, std::nullopt);
    if (y < 0 || y >= out_h) return;
    for (int x = 0; x < out_w; ++x) {
      const SpherePoint c =
          spherePoint(longitudes.sin[x], longitudes.cos[x], latitudes.sin[y], latitudes.cos[y]);
      row[x] = map.pixelFromNative(map.nativeFromProbe(c.dir));
    }
  };
  auto difference = [&](const std::optional<MappedPixel>& a,
                        const std::optional<MappedPixel>& b) -> std::optional<glm::dvec2> {
    if (!a || !b) return std::nullopt;
    glm::dvec2 d = b->pixel - a->pixel;
    if (wrap_x) d.x -= map.width() * std::round(d.x / map.width());  // the seam wraps
    return d;
  };
  // Central difference where both sides agree to within a factor of 2 (second-order accurate),
  // else the smaller one-sided difference (a jump on the other side).
  auto step = [](std::optional<glm::dvec2> forward, std::optional<glm::dvec2> backward) {
    if (!forward) return backward;
    if (!backward) return forward;
    const double f = glm::dot(*forward, *forward), b = glm::dot(*backward, *backward);
    if (f <= 4.0 * b && b <= 4.0 * f)
      return std::optional<glm::dvec2>(0.5 * (*forward + *backward));
    return f <= b ? forward : backward;
  };

  tbb::parallel_for(tbb::blocked_range<int>(0, out_h), [&](const tbb::blocked_range<int>& rows) {
    MappedRow above, current, below;
    mapRow(rows.begin() - 1, above);
    mapRow(rows.begin(), current);
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (cancelled()) return;
      mapRow(y + 1, below);
      const double pixel_east_base = 2.0 * kPi / out_w;  // radians, times cos(latitude)
      const double pixel_north = kPi / out_h;
      for (int x = 0; x < out_w; ++x) {
        const SpherePoint centre =
            spherePoint(longitudes.sin[x], longitudes.cos[x], latitudes.sin[y], latitudes.cos[y]);
        const glm::dvec3 dir = map.nativeFromProbe(centre.dir);
        const std::optional<MappedPixel>& p0 = current[x];
        int nx = 2, ny = 2;  // unseen centre: a few samples still find a partly seen pixel
        double density_term = 0.0;
        if (p0) {
          const int left = x == 0 ? out_w - 1 : x - 1, right = x + 1 == out_w ? 0 : x + 1;
          const auto step_east =
              step(difference(p0, current[right]), difference(current[left], p0));
          const auto step_north = step(difference(p0, above[x]), difference(below[x], p0));
          if (step_east && step_north) {
            const double pixel_east = pixel_east_base * centre.cos_lat;
            nx = samplesFor(glm::length(*step_east), cap);
            ny = samplesFor(glm::length(*step_north), cap);
            // Derivatives in source pixels per radian, for the density in the worst direction.
            density_term = std::clamp(
                smallestSingularValue(*step_east / pixel_east, *step_north / pixel_north) /
                    sigma_ref,
                0.0, 1.0);
            // The last pixels inside a ball's rim mix with the background (lens blur,
            // anti-aliasing): no confidence within half a pixel, full from 2.5 pixels in.
            density_term *= std::clamp((map.edgeDistancePx(p0->pixel) - 0.5) / 2.0, 0.0, 1.0);
          }
        }
        // Stratified sub-samples on a regular nx x ny grid inside the output pixel, placed in
        // lat-long space so that seam and poles are ordinary directions.
        glm::dvec3 sum(0.0);
        int seen = 0;
        if (nx == 1 && ny == 1) {
          // One sample: the pixel centre, already mapped for the footprint.
          if (!map.inBlindSpot(dir) && insideImage(map, p0->pixel)) {
            const glm::dvec2 tap = map.clampTap(*p0);
            sum = glm::dvec3(sampleBilinear(probe, static_cast<float>(tap.x),
                                            static_cast<float>(tap.y), wrap_x));
            seen = 1;
          }
          nx = ny = 1;
        }
        for (int j = 0; j < ny && nx * ny > 1; ++j) {
          // Sub-sample angles by the angle-addition formulas from the pixel centre's.
          const glm::dvec2 dlat = lat_offsets.at(ny, j);
          const double st = latitudes.sin[y] * dlat.y + latitudes.cos[y] * dlat.x;
          const double ct = latitudes.cos[y] * dlat.y - latitudes.sin[y] * dlat.x;
          for (int i = 0; i < nx; ++i) {
            const glm::dvec2 dlon = lon_offsets.at(nx, i);
            const double sp = longitudes.sin[x] * dlon.y + longitudes.cos[x] * dlon.x;
            const double cp = longitudes.cos[x] * dlon.y - longitudes.sin[x] * dlon.x;
            const glm::dvec3 d = map.nativeFromProbe(spherePoint(sp, cp, st, ct).dir);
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
      std::swap(above, current);
      std::swap(current, below);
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
