#pragma once
// Private to reconstruct/probe_*.cpp: a ProbeGeometry with everything derived once (the inverse
// rotation, the circle, the perspective ball's position), so the per-pixel mapping functions of
// reconstruct/probe/probe_mapping.h and the conversion loops share one implementation.
#include <optional>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/probe/probe_mapping.h"

namespace relume::detail {

/// A source pixel position and, for the cube cross, the face (0..5) it lies on (-1 otherwise).
struct MappedPixel {
  glm::dvec2 pixel{0.0};
  int face = -1;
};

class PreparedMapping {
 public:
  /// `geometry` must be valid (check() empty); the mapping functions then never divide by zero.
  explicit PreparedMapping(const ProbeGeometry& geometry);

  ProbeMapping mapping() const { return mapping_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool isMirrorBall() const {
    return mapping_ == ProbeMapping::kMirrorBallOrthographic ||
           mapping_ == ProbeMapping::kMirrorBallPerspective;
  }

  glm::dvec3 nativeFromProbe(glm::dvec3 dir_in_probe) const {
    return mapping_from_probe_ * dir_in_probe;
  }
  glm::dvec3 probeFromNative(glm::dvec3 dir_in_mapping) const {
    return probe_from_mapping_ * dir_in_mapping;
  }

  /// The mapping's own direction -> pixel function (native frame, `dir` unit).
  std::optional<MappedPixel> pixelFromNative(glm::dvec3 dir) const;
  /// The mapping's own pixel -> unit direction function (native frame).
  std::optional<glm::dvec3> nativeFromPixel(glm::dvec2 pixel) const;

  /// Mirror balls: true when a native direction lies in the blind spot (within blind_spot_deg
  /// of the direction behind the ball).
  bool inBlindSpot(glm::dvec3 dir) const {
    return isMirrorBall() && glm::dot(dir, behind_ball_) > cos_blind_spot_;
  }
  /// The direction behind the ball (native): +Y for the orthographic ball, the camera -> ball
  /// axis for the perspective one (equal to +Y when the ball is centred in the image).
  glm::dvec3 behindBall() const { return behind_ball_; }

  /// Moves a bilinear tap so that its 2x2 footprint stays inside the face (cube cross) or the
  /// disc (orthographic ball, angular map): no black from unused cells or the background.
  glm::dvec2 clampTap(const MappedPixel& mapped) const;

  /// Balls and discs: distance in source pixels from `pixel` to the rim (silhouette) or the
  /// image border, whichever is nearer; there the background bleeds in. Infinite otherwise.
  double edgeDistancePx(glm::dvec2 pixel) const;

  /// A native direction where the mapping samples best in its worst direction (the ball or
  /// disc centre, a cube face centre, the equator): the reference for confidence.
  glm::dvec3 referenceDirection() const;

 private:
  std::optional<MappedPixel> perspectiveBallPixel(glm::dvec3 dir) const;

  ProbeMapping mapping_;
  int width_;
  int height_;
  glm::dmat3 probe_from_mapping_;
  glm::dmat3 mapping_from_probe_;
  glm::dvec2 centre_{0.0};  // circle centre, pixels
  double radius_ = 1.0;     // circle radius, pixels
  double cos_blind_spot_ = 1.0;
  glm::dvec3 behind_ball_{0.0, 1.0, 0.0};
  // Perspective ball (pinhole at the origin, native frame, pixel units on the image plane).
  double focal_px_ = 1.0;
  glm::dvec3 ball_axis_{0.0, 1.0, 0.0};  // unit camera -> ball centre
  double ball_distance_ = 2.0;           // |ball centre| for a unit ball
  double sin_half_angle_ = 0.5;          // 1 / ball_distance_: sine of the ball's angular radius
  double half_angle_ = 0.5;              // alpha, the ball's angular radius
  double image_plane_distance_ = 1.0;    // |pinhole -> circle centre| in pixels
  int face_size_ = 1;                    // cube cross face size s
};

}  // namespace relume::detail
