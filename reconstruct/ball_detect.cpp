// Mirror-ball circle detection (reconstruct/probe_mapping.h): Hough circles on a tone-mapped
// 8-bit copy propose candidates; each is refined by a least-squares circle fit to sub-pixel edge
// points near it and scored by how much of its circumference has edge support.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "reconstruct/probe_mapping.h"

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

struct EdgePoint {
  double x, y;    // continuous pixel coordinates (centre of pixel i at i + 0.5)
  double gx, gy;  // unit gradient
};

// Canny edge pixels, each moved to the sub-pixel maximum of the gradient magnitude along its
// gradient (parabola through the three samples).
std::vector<EdgePoint> subPixelEdges(const cv::Mat& gray, double canny_low, double canny_high) {
  cv::Mat edges, gx, gy;
  cv::Canny(gray, edges, canny_low, canny_high, 3, true);
  cv::Sobel(gray, gx, CV_32F, 1, 0, 3);
  cv::Sobel(gray, gy, CV_32F, 0, 1, 3);
  cv::Mat mag;
  cv::magnitude(gx, gy, mag);
  std::vector<EdgePoint> points;
  for (int y = 1; y + 1 < gray.rows; ++y) {
    const auto* e = edges.ptr<uint8_t>(y);
    for (int x = 1; x + 1 < gray.cols; ++x) {
      if (!e[x]) continue;
      const double ux = gx.at<float>(y, x), uy = gy.at<float>(y, x);
      const double m = std::hypot(ux, uy);
      if (m <= 0.0) continue;
      const double nx = ux / m, ny = uy / m;
      const int sx = static_cast<int>(std::lround(nx)), sy = static_cast<int>(std::lround(ny));
      const double m0 = mag.at<float>(y, x);
      const double mp = mag.at<float>(y + sy, x + sx), mm = mag.at<float>(y - sy, x - sx);
      const double denom = mm - 2.0 * m0 + mp;
      double t = denom < 0.0 ? 0.5 * (mm - mp) / denom : 0.0;
      t = std::clamp(t, -0.5, 0.5);
      points.push_back({x + 0.5 + t * sx, y + 0.5 + t * sy, nx, ny});
    }
  }
  return points;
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
  double support = 0.0;  // fraction of the visible circumference with edge points
  double control = 0.0;  // the smaller of the same on concentric circles 4 px in and out
  double score() const { return support - control; }
};

// Refines a circle from the edge points within `band` of it whose gradient is radial, and scores
// it by the fraction of 4-degree arcs that hold an edge point.
std::optional<Candidate> refine(const std::vector<EdgePoint>& edges, cv::Point2d centre,
                                double radius, double hough_px, int width, int height) {
  constexpr int kArcs = 90;
  // The first band covers the Hough estimate's error (about a pixel of its image), the next
  // ones tighten around the fit.
  for (double band : {2.0 * hough_px + 1.0, 2.0, 1.5}) {
    std::vector<cv::Point2d> near;
    for (const EdgePoint& e : edges) {
      const double dx = e.x - centre.x, dy = e.y - centre.y, d = std::hypot(dx, dy);
      if (d <= 0.0 || std::abs(d - radius) > band) continue;
      if (std::abs((dx * e.gx + dy * e.gy) / d) < 0.8) continue;  // not a circle edge
      near.emplace_back(e.x, e.y);
    }
    if (!fitCircle(near, &centre, &radius)) return std::nullopt;
  }
  int visible_arcs = 0;
  for (int k = 0; k < kArcs; ++k) {
    // Arcs that leave the image cannot have support; they are not counted against the circle.
    const double a = (k + 0.5) * 2.0 * kPi / kArcs;
    const double px = centre.x + radius * std::cos(a), py = centre.y + radius * std::sin(a);
    if (px >= 2.0 && py >= 2.0 && px <= width - 2.0 && py <= height - 2.0) ++visible_arcs;
  }
  if (visible_arcs < kArcs / 2) return std::nullopt;
  // Support at the circle and, as a control, on circles 4 px inside and outside: texture or
  // noise supports all three alike; a ball's rim supports the first, and the background or the
  // reflection (not both) may support one of the others.
  auto supportAt = [&](double r) {
    std::vector<bool> arc(kArcs, false);
    for (const EdgePoint& e : edges) {
      const double dx = e.x - centre.x, dy = e.y - centre.y, d = std::hypot(dx, dy);
      if (d <= 0.0 || std::abs(d - r) > 1.5) continue;
      if (std::abs((dx * e.gx + dy * e.gy) / d) < 0.9) continue;  // texture crossing the circle
      double a = std::atan2(dy, dx);
      if (a < 0.0) a += 2.0 * kPi;
      arc[std::min(kArcs - 1, static_cast<int>(a / (2.0 * kPi) * kArcs))] = true;
    }
    return static_cast<double>(std::count(arc.begin(), arc.end(), true)) / visible_arcs;
  };
  Candidate c;
  c.circle.centre = glm::vec2(static_cast<float>(centre.x), static_cast<float>(centre.y));
  c.circle.radius = static_cast<float>(radius);
  c.support = supportAt(radius);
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
  // Refinement at full resolution, with a lower threshold so that faint parts of the rim count.
  cv::Mat smooth;
  cv::GaussianBlur(gray, smooth, cv::Size(0, 0), 1.5);
  const std::vector<EdgePoint> edges = subPixelEdges(smooth, 20.0, 40.0);
  const double full_min_radius = min_radius / scale, full_max_radius = max_radius / scale;
  std::optional<Candidate> best;
  const size_t tries = std::min<size_t>(circles.size(), 12);
  for (size_t i = 0; i < tries; ++i) {
    // OpenCV puts pixel centres at integers; Relume at +0.5.
    const auto c =
        refine(edges, cv::Point2d((circles[i][0] + 0.5) / scale, (circles[i][1] + 0.5) / scale),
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
