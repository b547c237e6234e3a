// Mirror-ball circle detection (reconstruct/probe/probe_mapping.h): Hough circles on a tone-mapped
// 8-bit copy propose candidates; each is refined by a least-squares circle fit to the rim steps
// found on radial log-luminance profiles, and scored by how much of its circumference has one.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "reconstruct/probe/probe_mapping.h"

namespace relume {
namespace {

constexpr double kPi = 3.14159265358979323846;

// HDR -> 8-bit: luminance scaled so the 99th percentile is white, then gamma 1/2.2, so that the
// ball's edge keeps its contrast whether it reflects lamps or shadow.
cv::Mat toneMapped8Bit(const Image& image) {
  std::vector<float> lum(image.pixels.size());
  for (size_t i = 0; i < lum.size(); ++i) {
    const float y = luminance(image.pixels[i]);
    lum[i] = std::isfinite(y) ? std::max(y, 0.0f) : 0.0f;
  }
  std::vector<float> sorted = lum;
  const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(0.99 * sorted.size()));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  const float white = sorted[k] > 0.0f ? sorted[k] : 1.0f;
  cv::Mat out(image.height, image.width, CV_8UC1);
  for (int y = 0; y < image.height; ++y) {
    auto* row = out.ptr<uint8_t>(y);
    for (int x = 0; x < image.width; ++x) {
      const float t = std::clamp(lum[static_cast<size_t>(y) * image.width + x] / white, 0.0f, 1.0f);
      row[x] = static_cast<uint8_t>(std::lround(255.0f * std::pow(t, 1.0f / 2.2f)));
    }
  }
  return out;
}

// Algebraic (Kasa) least-squares circle x^2 + y^2 + D x + E y + F = 0, then Gauss-Newton on the
// geometric distance, which removes the algebraic fit's bias on partial arcs.
bool fitCircle(const std::vector<cv::Point2d>& pts, cv::Point2d* centre, double* radius) {
  if (pts.size() < 8) return false;
  // Normal equations of the 3-parameter linear problem (3x3, cheap for many points).
  cv::Matx33d ata = cv::Matx33d::zeros();
  cv::Vec3d atb(0, 0, 0);
  for (const cv::Point2d& p : pts) {
    const cv::Vec3d row(p.x, p.y, 1.0);
    ata += row * row.t();
    atb += row * -(p.x * p.x + p.y * p.y);
  }
  cv::Vec3d s;
  if (!cv::solve(ata, atb, s, cv::DECOMP_SVD)) return false;
  double cx = -0.5 * s[0], cy = -0.5 * s[1];
  double r2 = cx * cx + cy * cy - s[2];
  if (!(r2 > 0.0)) return false;
  double r = std::sqrt(r2);
  for (int iter = 0; iter < 10; ++iter) {
    cv::Matx33d jtj = cv::Matx33d::zeros();
    cv::Vec3d jtr(0, 0, 0);
    for (const cv::Point2d& p : pts) {
      const double dx = p.x - cx, dy = p.y - cy, d = std::hypot(dx, dy);
      if (d <= 0.0) continue;
      const cv::Vec3d j(-dx / d, -dy / d, -1.0);
      const double res = d - r;
      // Huber weights: edges of the reflection just inside the rim must not pull the circle.
      const double w = std::abs(res) < 0.75 ? 1.0 : 0.75 / std::abs(res);
      jtj += w * (j * j.t());
      jtr += w * (j * res);
    }
    cv::Vec3d step;
    if (!cv::solve(jtj, -jtr, step, cv::DECOMP_SVD)) break;
    cx += step[0];
    cy += step[1];
    r += step[2];
    if (cv::norm(step) < 1e-6) break;
  }
  *centre = {cx, cy};
  *radius = r;
  return std::isfinite(cx) && std::isfinite(cy) && std::isfinite(r) && r > 0.0;
}

struct Candidate {
  BallCircle circle;
  double support = 0.0;  // fraction of the visible circumference with a rim step
  double control = 0.0;  // the smaller of the same on concentric circles 4 px in and out
  double score() const { return support - control; }
};

// Log luminance, lightly blurred: a mirror ball's rim is a multiplicative step (the ball's
// reflectance times what lies just behind it), which is the same size in log units whether the
// rim reflects a lamp or a shadow.
// Black is floored at 1e-4 of the mean so that a black surround is a finite step.
cv::Mat logLuminance(const Image& image) {
  double mean = 0.0;
  for (const glm::vec3& p : image.pixels) {
    const float l = luminance(p);
    if (std::isfinite(l) && l > 0.0f) mean += l;
  }
  mean /= std::max<size_t>(1, image.pixels.size());
  const float floor = static_cast<float>(std::max(1e-4 * mean, 1e-12));
  cv::Mat out(image.height, image.width, CV_32F);
  for (int y = 0; y < image.height; ++y) {
    auto* row = out.ptr<float>(y);
    for (int x = 0; x < image.width; ++x) {
      const float l = luminance(image.at(x, y));
      row[x] = std::log(std::isfinite(l) ? std::max(l, floor) : floor);
    }
  }
  cv::GaussianBlur(out, out, cv::Size(0, 0), 1.0);
  return out;
}

// Bilinear sample with pixel centres at +0.5, clamped at the border.
double sampleAt(const cv::Mat& m, double x, double y) {
  const double fx = std::clamp(x - 0.5, 0.0, m.cols - 1.001),
               fy = std::clamp(y - 0.5, 0.0, m.rows - 1.001);
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const double tx = fx - x0, ty = fy - y0;
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return (r0[x0] * (1 - tx) + r0[x0 + 1] * tx) * (1 - ty) +
         (r1[x0] * (1 - tx) + r1[x0 + 1] * tx) * ty;
}

// A rim step needs at least this log-luminance gradient per pixel (after the blur, a 10 % step
// gives about 0.04).
constexpr double kMinRimGradient = 0.035;
constexpr int kAngles = 360;

struct RimPoint {
  cv::Point2d point;
  double gradient = 0.0;
};

// Along the ray from `centre` at angle index k, the position of the strongest radial gradient
// within `band` px of `radius` (sub-pixel, by a parabola through the three samples around it).
std::optional<RimPoint> radialStep(const cv::Mat& log_lum, cv::Point2d centre, double radius,
                                   double band, int k) {
  const double a = (k + 0.5) * 2.0 * kPi / kAngles;
  const double dx = std::cos(a), dy = std::sin(a);
  constexpr double kStep = 0.5;
  const int n = static_cast<int>(std::ceil(band / kStep));
  std::vector<double> grad(2 * n + 1);
  for (int i = -n; i <= n; ++i) {
    const double r = radius + i * kStep;
    const double f1 = sampleAt(log_lum, centre.x + (r + 0.5) * dx, centre.y + (r + 0.5) * dy);
    const double f0 = sampleAt(log_lum, centre.x + (r - 0.5) * dx, centre.y + (r - 0.5) * dy);
    grad[i + n] = std::abs(f1 - f0);
  }
  const int best = static_cast<int>(std::max_element(grad.begin(), grad.end()) - grad.begin());
  // A step must peak inside the band: a maximum at its end is the tail of a stronger edge
  // further out (e.g. a ball on a black background seen from 4 px away).
  if (grad[best] < kMinRimGradient || best == 0 || best == 2 * n) return std::nullopt;
  double t = 0.0;
  const double gm = grad[best - 1], g0 = grad[best], gp = grad[best + 1];
  const double denom = gm - 2.0 * g0 + gp;
  if (denom < 0.0) t = std::clamp(0.5 * (gm - gp) / denom, -0.5, 0.5);
  const double r = radius + (best - n + t) * kStep;
  return RimPoint{{centre.x + r * dx, centre.y + r * dy}, grad[best]};
}

bool insideImage(cv::Point2d p, int width, int height) {
  return p.x >= 2.0 && p.y >= 2.0 && p.x <= width - 2.0 && p.y <= height - 2.0;
}

// Refines a Hough circle by least squares on the rim steps found along 360 radial profiles,
// tightening the search band, and scores it by the fraction of profiles with a rim step.
std::optional<Candidate> refine(const cv::Mat& log_lum, cv::Point2d centre, double radius,
                                double hough_px, int width, int height) {
  for (double band : {std::max(3.0, 2.0 * hough_px + 1.0), 2.0, 1.5}) {
    std::vector<cv::Point2d> rim;
    for (int k = 0; k < kAngles; ++k) {
      const auto p = radialStep(log_lum, centre, radius, band, k);
      if (p && insideImage(p->point, width, height)) rim.push_back(p->point);
    }
    if (!fitCircle(rim, &centre, &radius)) return std::nullopt;
  }
  // Support at the circle and, as a control, on circles 4 px inside and outside: texture or
  // noise supports all three alike; a ball's rim supports the first, and the background or the
  // reflection (not both) may support one of the others.
  auto supportAt = [&](double r) {
    int visible = 0, supported = 0;
    for (int k = 0; k < kAngles; ++k) {
      const double a = (k + 0.5) * 2.0 * kPi / kAngles;
      if (!insideImage({centre.x + r * std::cos(a), centre.y + r * std::sin(a)}, width, height))
        continue;
      ++visible;
      const auto p = radialStep(log_lum, centre, r, 1.0, k);
      if (p && std::abs(std::hypot(p->point.x - centre.x, p->point.y - centre.y) - r) <= 1.0)
        ++supported;
    }
    return visible >= kAngles / 2 ? static_cast<double>(supported) / visible : 0.0;
  };
  Candidate c;
  c.circle.centre = glm::vec2(static_cast<float>(centre.x), static_cast<float>(centre.y));
  c.circle.radius = static_cast<float>(radius);
  c.support = supportAt(radius);
  if (c.support == 0.0) return std::nullopt;  // less than half the circle inside the image
  c.control = std::min(supportAt(radius - 4.0), supportAt(radius + 4.0));
  return c;
}

}  // namespace

std::optional<BallCircle> detectBallCircle(const Image& probe) {
  if (probe.empty() || probe.width < 16 || probe.height < 16 ||
      probe.pixels.size() != static_cast<size_t>(probe.width) * probe.height)
    return std::nullopt;
  const cv::Mat gray = toneMapped8Bit(probe);
  // Hough on a copy of at most 512 pixels: its cost grows with edge pixels times radii.
  const double scale = std::min(1.0, 512.0 / std::max(probe.width, probe.height));
  cv::Mat small = gray;
  if (scale < 1.0) cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::GaussianBlur(small, small, cv::Size(0, 0), 2.0);
  const int min_dim = std::min(small.cols, small.rows);
  const int min_radius = std::max(4, min_dim / 10);
  const int max_radius = min_dim / 2 + 2;
  // Raise the edge threshold until edges are sparse (at most 10% of pixels), which bounds the
  // Hough transform's time on busy textures.
  double canny_high = 40.0;
  for (; canny_high < 400.0; canny_high *= 1.5) {
    cv::Mat edges;
    cv::Canny(small, edges, canny_high / 2.0, canny_high);
    if (cv::countNonZero(edges) <= 0.1 * small.total()) break;
  }
  std::vector<cv::Vec3f> circles;
  cv::HoughCircles(small, circles, cv::HOUGH_GRADIENT, 1.0, min_dim / 8.0, canny_high, 25.0,
                   min_radius, max_radius);
  if (circles.empty()) return std::nullopt;
  // Refinement at full resolution on radial log-luminance profiles, so that faint parts of the
  // rim (where the ball reflects what lies just behind it) still count.
  const cv::Mat log_lum = logLuminance(probe);
  const double full_min_radius = min_radius / scale, full_max_radius = max_radius / scale;
  std::optional<Candidate> best;
  const size_t tries = std::min<size_t>(circles.size(), 12);
  for (size_t i = 0; i < tries; ++i) {
    // OpenCV puts pixel centres at integers; Relume at +0.5.
    const auto c =
        refine(log_lum, cv::Point2d((circles[i][0] + 0.5) / scale, (circles[i][1] + 0.5) / scale),
               circles[i][2] / scale, 1.0 / scale, probe.width, probe.height);
    if (!c || c->circle.radius < 0.9 * full_min_radius || c->circle.radius > 1.1 * full_max_radius)
      continue;
    if (c->circle.centre.x < 0 || c->circle.centre.y < 0 || c->circle.centre.x > probe.width ||
        c->circle.centre.y > probe.height)
      continue;
    if (!best || c->score() > best->score()) best = c;
  }
  // A plausible ball has an edge along most of its visible rim.
  if (!best || best->support < 0.4 || best->support < 2.0 * best->control) return std::nullopt;
  return best->circle;
}

}  // namespace relume
