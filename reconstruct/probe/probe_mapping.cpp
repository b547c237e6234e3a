// Probe mappings: one direction <-> pixel function pair per format
// (reconstruct/probe/probe_mapping.h). Conversion lives in probe_convert.cpp, circle detection in
// ball_detect.cpp, sharpening in sharpen.cpp; all share PreparedMapping (probe_mapping_internal.h).
#include "reconstruct/probe/probe_mapping.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_mapping_internal.h"

namespace relume {
namespace {

constexpr double kPi = 3.14159265358979323846;

double radians(double deg) { return deg * kPi / 180.0; }

// Horizontal cube cross (probe_mapping.h): cell (column, row) of each face, the face's centre
// direction, and the native directions of image right and image up on it. Adjacent cells share
// their edge directions: +X's left edge is +Y's right edge, +Z's bottom edge is +Y's top edge.
struct CubeFace {
  int column;
  int row;
  glm::dvec3 forward;
  glm::dvec3 right;
  glm::dvec3 up;
};
constexpr int kFaceCount = 6;
const CubeFace kCubeFaces[kFaceCount] = {
    {0, 1, {-1, 0, 0}, {0, 1, 0}, {0, 0, 1}},   // -X
    {1, 1, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}},    // +Y (forward)
    {2, 1, {1, 0, 0}, {0, -1, 0}, {0, 0, 1}},   // +X
    {3, 1, {0, -1, 0}, {-1, 0, 0}, {0, 0, 1}},  // -Y
    {1, 0, {0, 0, 1}, {1, 0, 0}, {0, -1, 0}},   // +Z (up), above +Y
    {1, 2, {0, 0, -1}, {1, 0, 0}, {0, 1, 0}},   // -Z (down), below +Y
};

int faceAtCell(int column, int row) {
  for (int f = 0; f < kFaceCount; ++f) {
    if (kCubeFaces[f].column == column && kCubeFaces[f].row == row) return f;
  }
  return -1;
}

std::string describeSize(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Shortest round-trip-ish rendering of a number for messages ("0", "12.5").
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const char* mappingName(ProbeMapping mapping) {
  switch (mapping) {
    case ProbeMapping::kEquirect:
      return "equirect";
    case ProbeMapping::kMirrorBallOrthographic:
      return "mirrorball";
    case ProbeMapping::kMirrorBallPerspective:
      return "mirrorball-perspective";
    case ProbeMapping::kAngularMap:
      return "angular";
    case ProbeMapping::kCubeCross:
      return "cubecross";
  }
  return "unknown";
}

std::optional<ProbeMapping> parseMapping(const std::string& name) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (ProbeMapping m : {ProbeMapping::kEquirect, ProbeMapping::kMirrorBallOrthographic,
                         ProbeMapping::kMirrorBallPerspective, ProbeMapping::kAngularMap,
                         ProbeMapping::kCubeCross}) {
    if (n == mappingName(m)) return m;
  }
  // Common spellings of the same formats.
  if (n == "latlong" || n == "equirectangular") return ProbeMapping::kEquirect;
  if (n == "mirror-ball" || n == "mirrorball-orthographic")
    return ProbeMapping::kMirrorBallOrthographic;
  if (n == "angularmap" || n == "angular-map") return ProbeMapping::kAngularMap;
  if (n == "cube-cross" || n == "cross") return ProbeMapping::kCubeCross;
  return std::nullopt;
}

BallCircle ProbeGeometry::effectiveCircle() const {
  if (circle) return *circle;
  BallCircle c;
  c.centre = glm::vec2(0.5f * static_cast<float>(width), 0.5f * static_cast<float>(height));
  c.radius = 0.5f * static_cast<float>(std::min(width, height));
  return c;
}

std::string ProbeGeometry::check() const {
  if (width <= 0 || height <= 0)
    return "probe image size " + describeSize(width, height) + " is empty";
  const glm::mat3& m = probe_from_mapping;
  bool finite = true;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) finite = finite && std::isfinite(m[c][r]);
  if (!finite) return "probe_from_mapping has non-finite entries";
  const glm::mat3 gram = glm::transpose(m) * m;
  float off = 0.0f;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) off = std::max(off, std::abs(gram[c][r] - (c == r ? 1.0f : 0.0f)));
  if (off > 1e-3f || glm::determinant(m) <= 0.0f)
    return "probe_from_mapping is not a rotation (orthonormal, determinant +1)";
  if (isDiscMapping(mapping)) {
    const BallCircle c = effectiveCircle();
    // Built only on failure: check() runs on every public mapping call.
    auto what = [&]() -> std::string {
      return mapping == ProbeMapping::kAngularMap ? "angular map disc" : "mirror ball circle";
    };
    if (!std::isfinite(c.centre.x) || !std::isfinite(c.centre.y) || !std::isfinite(c.radius))
      return what() + " is not finite";
    if (c.radius <= 0.0f) return what() + " radius " + num(c.radius) + " px";
    if (c.centre.x < 0.0f || c.centre.y < 0.0f || c.centre.x > static_cast<float>(width) ||
        c.centre.y > static_cast<float>(height)) {
      return what() + " centre (" + num(c.centre.x) + ", " + num(c.centre.y) + ") is outside the " +
             describeSize(width, height) + " image";
    }
  }
  if ((mapping == ProbeMapping::kMirrorBallOrthographic ||
       mapping == ProbeMapping::kMirrorBallPerspective) &&
      !(blind_spot_deg >= 0.0f && blind_spot_deg < 180.0f)) {
    return "blind spot " + num(blind_spot_deg) + " degrees (must be in [0, 180))";
  }
  if (mapping == ProbeMapping::kMirrorBallPerspective &&
      !(camera_fov_y_deg > 0.0f && camera_fov_y_deg < 179.0f)) {
    return "camera field of view " + num(camera_fov_y_deg) + " degrees (must be in (0, 179))";
  }
  if (mapping == ProbeMapping::kCubeCross && (width % 4 != 0 || height * 4 != width * 3)) {
    return "cube cross must be 4s x 3s pixels (4 faces wide, 3 tall), got " +
           describeSize(width, height);
  }
  return {};
}

namespace detail {

PreparedMapping::PreparedMapping(const ProbeGeometry& g)
    : mapping_(g.mapping),
      width_(g.width),
      height_(g.height),
      probe_from_mapping_(g.probe_from_mapping),
      // A rotation (checked): its inverse is its transpose.
      mapping_from_probe_(glm::transpose(glm::dmat3(g.probe_from_mapping))) {
  const BallCircle c = g.effectiveCircle();
  centre_ = glm::dvec2(c.centre);
  radius_ = std::max(1e-9, static_cast<double>(c.radius));
  cos_blind_spot_ =
      std::cos(radians(std::clamp(static_cast<double>(g.blind_spot_deg), 0.0, 180.0)));
  face_size_ = std::max(1, g.width / 4);
  if (mapping_ == ProbeMapping::kMirrorBallPerspective) {
    // Pinhole at the origin looking along native +Y through the image centre, square pixels.
    const double half_fov =
        radians(std::clamp(static_cast<double>(g.camera_fov_y_deg), 1e-3, 179.0)) / 2.0;
    focal_px_ = 0.5 * height_ / std::tan(half_fov);
    const glm::dvec3 to_centre(centre_.x - 0.5 * width_, focal_px_, -(centre_.y - 0.5 * height_));
    const double image_plane_distance = glm::length(to_centre);
    ball_axis_ = to_centre / image_plane_distance;
    // The circle's radius is read as the ball's angular radius alpha seen along the tangential
    // direction at the circle centre: tan(alpha) = radius / |pinhole -> circle centre| (pixel
    // units). Exact for a ball centred in the image. Off centre a sphere projects to an ellipse
    // elongated radially; its minor (tangential) half-axis is what this reads, to first order.
    sin_half_angle_ = radius_ / std::hypot(radius_, image_plane_distance);
    ball_distance_ = 1.0 / sin_half_angle_;  // unit ball: sin(alpha) = 1 / distance
    half_angle_ = std::asin(sin_half_angle_);
    image_plane_distance_ = image_plane_distance;
    behind_ball_ = ball_axis_;
  }
}

std::optional<MappedPixel> PreparedMapping::pixelFromNative(glm::dvec3 dir) const {
  switch (mapping_) {
    case ProbeMapping::kEquirect: {
      const glm::vec2 uv = latlong::uvFromDirection(glm::vec3(dir));
      return MappedPixel{glm::dvec2(uv.x * width_, uv.y * height_), -1};
    }
    case ProbeMapping::kMirrorBallOrthographic: {
      // The normal bisects the reflected direction and the direction back to the camera (-Y):
      // n = normalize(r + v), v = (0,-1,0). Undefined only for r = +Y (the whole rim).
      const glm::dvec3 h = dir + glm::dvec3(0.0, -1.0, 0.0);
      const double len = glm::length(h);
      if (len < 1e-12) return std::nullopt;
      const glm::dvec3 n = h / len;
      return MappedPixel{centre_ + radius_ * glm::dvec2(n.x, -n.z), -1};
    }
    case ProbeMapping::kMirrorBallPerspective:
      return perspectiveBallPixel(dir);
    case ProbeMapping::kAngularMap: {
      // Radius proportional to the angle from -Y; r = 1 (180 degrees) is the single direction +Y.
      const double side = std::hypot(dir.x, dir.z);
      const double angle = std::atan2(side, -dir.y);
      const double r = angle / kPi;
      glm::dvec2 disc(0.0, -r);  // at +Y exactly: any rim point; the bottom one
      if (side > 0.0) disc = r * glm::dvec2(dir.x, dir.z) / side;
      return MappedPixel{centre_ + radius_ * glm::dvec2(disc.x, -disc.y), -1};
    }
    case ProbeMapping::kCubeCross: {
      int best = 0;
      double best_dot = -2.0;
      for (int f = 0; f < kFaceCount; ++f) {
        const double d = glm::dot(dir, kCubeFaces[f].forward);
        if (d > best_dot) {
          best_dot = d;
          best = f;
        }
      }
      if (best_dot <= 0.0) return std::nullopt;
      const CubeFace& face = kCubeFaces[best];
      const double sx = glm::dot(dir, face.right) / best_dot;  // [-1, 1] across the face
      const double sy = glm::dot(dir, face.up) / best_dot;
      const double s = face_size_;
      const glm::dvec2 local(std::clamp(0.5 * (sx + 1.0), 0.0, 1.0) * s,
                             std::clamp(0.5 * (1.0 - sy), 0.0, 1.0) * s);
      return MappedPixel{glm::dvec2(face.column * s, face.row * s) + local, best};
    }
  }
  return std::nullopt;
}

std::optional<glm::dvec3> PreparedMapping::nativeFromPixel(glm::dvec2 p) const {
  switch (mapping_) {
    case ProbeMapping::kEquirect: {
      if (!(p.x >= 0.0 && p.x <= width_ && p.y >= 0.0 && p.y <= height_)) return std::nullopt;
      const double phi = 2.0 * kPi * (p.x / width_ - 0.5);
      const double theta = kPi * (0.5 - p.y / height_);
      return glm::dvec3(std::cos(theta) * std::sin(phi), std::cos(theta) * std::cos(phi),
                        std::sin(theta));
    }
    case ProbeMapping::kMirrorBallOrthographic: {
      const double a = (p.x - centre_.x) / radius_;
      const double b = -(p.y - centre_.y) / radius_;
      const double rr = a * a + b * b;
      if (!(rr <= 1.0)) return std::nullopt;
      // The ball's normal faces the camera (-Y side); the view ray travels along +Y.
      const glm::dvec3 n(a, -std::sqrt(1.0 - rr), b);
      const glm::dvec3 d(0.0, 1.0, 0.0);
      return glm::normalize(d - 2.0 * glm::dot(d, n) * n);
    }
    case ProbeMapping::kMirrorBallPerspective: {
      // Cast the pixel's ray, intersect the unit ball, reflect.
      const glm::dvec3 d =
          glm::normalize(glm::dvec3(p.x - 0.5 * width_, focal_px_, -(p.y - 0.5 * height_)));
      const glm::dvec3 c = ball_distance_ * ball_axis_;
      const double b = glm::dot(d, c);
      double disc = b * b - (ball_distance_ * ball_distance_ - 1.0);
      // A ray within a thousandth of a pixel outside the silhouette grazes the ball: the pixel
      // that pixelFromDirection gives for a direction next to the hidden cone is a float, and its
      // rounding (1e-5 px) can put it just outside. d(disc)/d(angle) = 2 sqrt(D^2 - 1) there.
      const double grazing =
          2.0 * std::sqrt(ball_distance_ * ball_distance_ - 1.0) * 1e-3 / focal_px_;
      if (disc < 0.0 && disc > -grazing) disc = 0.0;
      if (!(disc >= 0.0)) return std::nullopt;
      const glm::dvec3 hit = (b - std::sqrt(disc)) * d;
      const glm::dvec3 n = glm::normalize(hit - c);
      return glm::normalize(d - 2.0 * glm::dot(d, n) * n);
    }
    case ProbeMapping::kAngularMap: {
      const double a = (p.x - centre_.x) / radius_;
      const double b = -(p.y - centre_.y) / radius_;
      const double r = std::sqrt(a * a + b * b);
      if (!(r <= 1.0)) return std::nullopt;
      const double angle = kPi * r;  // from -Y
      if (r < 1e-15) return glm::dvec3(0.0, -1.0, 0.0);
      const double s = std::sin(angle) / r;
      return glm::normalize(glm::dvec3(s * a, -std::cos(angle), s * b));
    }
    case ProbeMapping::kCubeCross: {
      const double s = face_size_;
      if (!(p.x >= 0.0 && p.y >= 0.0 && p.x <= 4.0 * s && p.y <= 3.0 * s)) return std::nullopt;
      // Faces are closed squares: a point on a cell border belongs to whichever neighbour is a
      // face (pixelFromDirection puts edge directions exactly on borders).
      int f = -1, column = 0, row = 0;
      const double fx = p.x / s, fy = p.y / s;
      for (int cx : {static_cast<int>(std::floor(fx)), static_cast<int>(std::ceil(fx)) - 1}) {
        for (int cy : {static_cast<int>(std::floor(fy)), static_cast<int>(std::ceil(fy)) - 1}) {
          if (f < 0 && cx >= 0 && cx < 4 && cy >= 0 && cy < 3 && faceAtCell(cx, cy) >= 0) {
            f = faceAtCell(cx, cy);
            column = cx;
            row = cy;
          }
        }
      }
      if (f < 0) return std::nullopt;
      const CubeFace& face = kCubeFaces[f];
      const double sx = 2.0 * (p.x - column * s) / s - 1.0;
      const double sy = 1.0 - 2.0 * (p.y - row * s) / s;
      return glm::normalize(face.forward + sx * face.right + sy * face.up);
    }
  }
  return std::nullopt;
}

std::optional<MappedPixel> PreparedMapping::perspectiveBallPixel(glm::dvec3 r) const {
  // Alhazen's problem: the reflection point lies in the plane through the pinhole, the ball
  // centre and the direction r. In that plane (e1 = camera -> ball axis, e2 = r's part normal to
  // it) the point on the ball at angle beta from the front point has normal (-cos b, sin b); its
  // reflection makes the angle psi(beta) with -e1, rising monotonically from 0 (front point,
  // reflects back to the camera) to pi - alpha at the silhouette (the ray grazes the ball). A
  // bracketed Newton iteration (bisection whenever a step leaves the bracket) solves
  // psi(beta) = psi(r); directions within alpha of +e1 are hidden behind the ball.
  const glm::dvec3& e1 = ball_axis_;
  const double along = glm::dot(r, e1);
  glm::dvec3 e2 = r - along * e1;
  const double across = glm::length(e2);
  const double dist = ball_distance_;
  const glm::dvec3 c = dist * e1;
  auto project = [&](glm::dvec3 point) -> std::optional<MappedPixel> {
    if (!(point.y > 0.0)) return std::nullopt;
    return MappedPixel{glm::dvec2(0.5 * width_ + focal_px_ * point.x / point.y,
                                  0.5 * height_ - focal_px_ * point.z / point.y),
                       -1};
  };
  if (across < 1e-12) {
    if (along < 0.0) return project(c - e1);  // straight back: the front point
    return std::nullopt;                      // straight behind the ball
  }
  e2 /= across;
  const double target = std::atan2(across, -along);  // psi of r, in [0, pi]
  if (target > kPi - half_angle_) return std::nullopt;
  auto psi = [dist](double beta) {
    const double cb = std::cos(beta), sb = std::sin(beta);
    const double px = dist - cb, py = sb;
    const double len = std::hypot(px, py);
    const double dx = px / len, dy = py / len;
    const double dn = (-dx * cb + dy * sb);
    const double rx = dx + 2.0 * dn * cb;  // d - 2 (d.n) n with n = (-cb, sb)
    const double ry = dy - 2.0 * dn * sb;
    return std::atan2(ry, -rx);
  };
  double lo = 0.0;
  double hi = std::acos(sin_half_angle_);          // silhouette: cos(beta) = 1 / distance
  double beta = std::clamp(0.5 * target, lo, hi);  // the orthographic answer
  for (int iter = 0; iter < 60; ++iter) {
    const double f = psi(beta) - target;
    if (f < 0.0) {
      lo = beta;
    } else {
      hi = beta;
    }
    if (hi - lo < 1e-13) break;
    // psi is smooth on both sides of the bracket, so a central difference is safe at its ends.
    const double h = 1e-7;
    const double slope = (psi(beta + h) - psi(beta - h)) / (2.0 * h);
    double next = slope > 0.0 ? beta - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - beta) < 1e-13) {
      beta = next;
      break;
    }
    beta = next;
  }
  const glm::dvec3 point = c - std::cos(beta) * e1 + std::sin(beta) * e2;
  return project(point);
}

glm::dvec2 PreparedMapping::clampTap(const MappedPixel& m) const {
  if (mapping_ == ProbeMapping::kCubeCross && m.face >= 0) {
    const double s = face_size_;
    const double x0 = kCubeFaces[m.face].column * s, y0 = kCubeFaces[m.face].row * s;
    const double lo = 0.5, hi = std::max(0.5, s - 0.5);
    return glm::dvec2(std::clamp(m.pixel.x - x0, lo, hi) + x0,
                      std::clamp(m.pixel.y - y0, lo, hi) + y0);
  }
  if (mapping_ == ProbeMapping::kMirrorBallOrthographic || mapping_ == ProbeMapping::kAngularMap) {
    const glm::dvec2 off = m.pixel - centre_;
    const double r = glm::length(off);
    const double limit = std::max(0.0, radius_ - 0.5);
    if (r > limit && r > 0.0) return centre_ + off * (limit / r);
  }
  if (mapping_ == ProbeMapping::kMirrorBallPerspective) {
    // The silhouette is where the pixel's ray makes the angle alpha with the ball's axis; keep
    // the tap about half a pixel (0.5 / distance radians) inside it.
    const glm::dvec3 d = glm::normalize(
        glm::dvec3(m.pixel.x - 0.5 * width_, focal_px_, -(m.pixel.y - 0.5 * height_)));
    const double limit = half_angle_ - 0.5 / image_plane_distance_;
    const double along = glm::dot(d, ball_axis_);
    if (limit > 0.0 && along < std::cos(limit)) {
      const glm::dvec3 side = d - along * ball_axis_;
      const double side_len = glm::length(side);
      if (side_len > 0.0) {
        const glm::dvec3 inside =
            std::cos(limit) * ball_axis_ + std::sin(limit) * (side / side_len);
        if (inside.y > 0.0)
          return glm::dvec2(0.5 * width_ + focal_px_ * inside.x / inside.y,
                            0.5 * height_ - focal_px_ * inside.z / inside.y);
      }
    }
  }
  return m.pixel;
}

double PreparedMapping::edgeDistancePx(glm::dvec2 p) const {
  double rim = INFINITY;
  switch (mapping_) {
    case ProbeMapping::kEquirect:
    case ProbeMapping::kCubeCross:
      return INFINITY;
    case ProbeMapping::kMirrorBallOrthographic:
    case ProbeMapping::kAngularMap:
      rim = radius_ - glm::length(p - centre_);
      break;
    case ProbeMapping::kMirrorBallPerspective: {
      // Angle to the silhouette cone times the image's pixels per radian there.
      const glm::dvec3 d =
          glm::normalize(glm::dvec3(p.x - 0.5 * width_, focal_px_, -(p.y - 0.5 * height_)));
      const double gamma = std::acos(std::clamp(glm::dot(d, ball_axis_), -1.0, 1.0));
      rim = (half_angle_ - gamma) * image_plane_distance_;
      break;
    }
  }
  const double border = std::min({p.x, p.y, width_ - p.x, height_ - p.y});
  return std::min(rim, border);
}

glm::dvec3 PreparedMapping::referenceDirection() const {
  switch (mapping_) {
    case ProbeMapping::kMirrorBallPerspective:
      return -ball_axis_;
    case ProbeMapping::kMirrorBallOrthographic:
    case ProbeMapping::kAngularMap:
      return glm::dvec3(0.0, -1.0, 0.0);
    case ProbeMapping::kEquirect:
    case ProbeMapping::kCubeCross:
      return glm::dvec3(0.0, 1.0, 0.0);
  }
  return glm::dvec3(0.0, 1.0, 0.0);
}

}  // namespace detail

std::optional<glm::vec2> pixelFromDirection(const ProbeGeometry& geometry, glm::vec3 dir_in_probe) {
  if (!geometry.check().empty()) return std::nullopt;
  const double len = glm::length(glm::dvec3(dir_in_probe));
  if (!(len > 0.0) || !std::isfinite(len)) return std::nullopt;
  const detail::PreparedMapping map(geometry);
  const auto mapped = map.pixelFromNative(map.nativeFromProbe(glm::dvec3(dir_in_probe) / len));
  if (!mapped) return std::nullopt;
  return glm::vec2(mapped->pixel);
}

std::optional<glm::vec3> directionFromPixel(const ProbeGeometry& geometry, glm::vec2 pixel) {
  if (!geometry.check().empty() || !std::isfinite(pixel.x) || !std::isfinite(pixel.y))
    return std::nullopt;
  const detail::PreparedMapping map(geometry);
  const auto native = map.nativeFromPixel(glm::dvec2(pixel));
  if (!native) return std::nullopt;
  return glm::vec3(glm::normalize(map.probeFromNative(*native)));
}

ProbeMapping guessMapping(int width, int height) {
  if (width <= 0 || height <= 0) return ProbeMapping::kEquirect;
  const double aspect = static_cast<double>(width) / height;
  if (std::abs(aspect - 2.0) < 0.02) return ProbeMapping::kEquirect;
  if (3 * width == 4 * height) return ProbeMapping::kCubeCross;
  return ProbeMapping::kMirrorBallOrthographic;
}

bool isDiscMapping(ProbeMapping mapping) {
  return mapping == ProbeMapping::kMirrorBallOrthographic ||
         mapping == ProbeMapping::kMirrorBallPerspective || mapping == ProbeMapping::kAngularMap;
}

glm::dmat3 rotationFromYawPitchRoll(double yaw_deg, double pitch_deg, double roll_deg) {
  auto rotation = [](double deg, glm::dvec3 axis) {
    return glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(deg), axis));
  };
  // Rotating about +Z by a positive angle turns +Y towards -X, so yaw right is a negative angle.
  return rotation(-yaw_deg, {0, 0, 1}) * rotation(pitch_deg, {1, 0, 0}) *
         rotation(roll_deg, {0, 1, 0});
}

glm::mat3 probeFromMappingAngles(float yaw_deg, float pitch_deg, float roll_deg) {
  return glm::mat3(rotationFromYawPitchRoll(yaw_deg, pitch_deg, roll_deg));
}

}  // namespace relume
