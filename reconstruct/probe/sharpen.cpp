// The paper's display improvement (Grosch 2005, section 3): Laplacian sharpening of the lat-long
// map for the viewer, on log radiance so that bright lamps do not ring into negative halos.
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "reconstruct/probe/probe_mapping.h"

namespace relume {
namespace {
const float kMaxLogChange = std::log(2.0f);
}  // namespace

Image laplacianSharpen(const Image& latlong, float amount) {
  RELUME_REQUIRE(std::isfinite(amount), "sharpening amount must be finite");
  if (latlong.empty()) return latlong;
  const int w = latlong.width, h = latlong.height;
  // A floor below which radiance is treated as black: log(0) is -inf. Relative to the image's
  // mean so that the result does not depend on the exposure.
  double sum = 0.0;
  float brightest = 0.0f;
  for (const glm::vec3& p : latlong.pixels) {
    for (int c = 0; c < 3; ++c) {
      if (std::isfinite(p[c]) && p[c] > 0.0f) {
        sum += p[c];
        brightest = std::max(brightest, p[c]);
      }
    }
  }
  const float mean = static_cast<float>(sum / (3.0 * latlong.pixels.size()));
  const float eps = std::max(1e-8f, 1e-4f * mean);
  auto logOf = [&](float v) {
    return std::log((std::isfinite(v) ? std::max(v, 0.0f) : 0.0f) + eps);
  };

  // Padded log image: columns wrap around the seam; the row beyond a pole is the same row half
  // way round (the neighbour across the pole).
  cv::Mat padded(h + 2, w + 2, CV_32FC3);
  for (int py = -1; py <= h; ++py) {
    const int sy = std::clamp(py, 0, h - 1);
    const int shift = (py < 0 || py >= h) ? w / 2 : 0;
    auto* row = padded.ptr<cv::Vec3f>(py + 1);
    for (int px = -1; px <= w; ++px) {
      const int sx = (((px + shift) % w) + w) % w;
      const glm::vec3& v = latlong.at(sx, sy);
      row[px + 1] = cv::Vec3f(logOf(v.r), logOf(v.g), logOf(v.b));
    }
  }
  cv::Mat laplacian;
  cv::Laplacian(padded, laplacian, CV_32F, 1);  // 4-neighbour 3x3 kernel
  // Never brighter than a few times the brightest input, so display values stay finite.
  const float log_max = std::log(brightest + eps) + std::log(4.0f);
  Image out(w, h);
  for (int y = 0; y < h; ++y) {
    const auto* lrow = laplacian.ptr<cv::Vec3f>(y + 1);
    const auto* vrow = padded.ptr<cv::Vec3f>(y + 1);
    for (int x = 0; x < w; ++x) {
      glm::vec3 result;
      for (int c = 0; c < 3; ++c) {
        // At most doubling or halving a pixel: an isolated lamp or a black pixel is a huge
        // log-Laplacian and would otherwise ring into its neighbours.
        const float delta = std::clamp(-amount * lrow[x + 1][c], -kMaxLogChange, kMaxLogChange);
        const float sharpened = std::min(vrow[x + 1][c] + delta, log_max);
        const float v = std::exp(sharpened) - eps;
        result[c] = std::isfinite(v) ? std::max(v, 0.0f) : 0.0f;
      }
      out.at(x, y) = result;
    }
  }
  return out;
}

}  // namespace relume
