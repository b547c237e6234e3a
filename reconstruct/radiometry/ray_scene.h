#pragma once
// Ray casting against the room (DESIGN.md section 2, Radiometry): an Embree 3 scene of
// triangles, each carrying the id of the patch (or face) it belongs to. Everything in
// radiometry that needs visibility goes through here: what the probe sees, form factors, the
// irradiance volume. Queries are const and thread-safe (call them from TBB workers).
//
// Numbers: rays start a little off their surface (`tnear`) so a patch does not hit itself, and a
// hit reports which side was struck, so a ray that leaves the room through a gap or hits a face
// from behind (inside a box) is told apart from a proper hit.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/base/result.h"

namespace relume {

struct RayHit {
  int id = -1;  // the triangle's id; -1: the ray escaped (open mesh)
  float t = std::numeric_limits<float>::infinity();
  /// True when the ray struck the side the triangle's normal faces (its counter-clockwise side).
  bool front = false;
  /// The struck point's barycentric coordinates in its triangle (Embree's u, v).
  float u = 0.0f, v = 0.0f;
  int triangle = -1;  // index of the triangle in the order given to build()
  bool hit() const { return id >= 0; }
};

class RayScene {
 public:
  RayScene();
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Builds the scene from triangles: vertices 3*i..3*i+2 are triangle i (counter-clockwise seen
  /// from its front), ids[i] its id (>= 0). Degenerate triangles are kept out of the scene (they
  /// can never be hit). Errors when the sizes disagree or Embree fails (its message included).
  static Expected<RayScene> build(const std::vector<glm::vec3>& vertices,
                                  const std::vector<int>& ids);

  /// The nearest hit along origin + t * dir (dir need not be unit; t is in units of |dir|) for t
  /// in [tnear, tfar].
  RayHit intersect(const glm::vec3& origin, const glm::vec3& dir, float tnear = 0.0f,
                   float tfar = std::numeric_limits<float>::infinity()) const;
  /// Whether anything lies along origin + t * dir for t in [tnear, tfar] (a shadow ray).
  bool occluded(const glm::vec3& origin, const glm::vec3& dir, float tnear = 0.0f,
                float tfar = std::numeric_limits<float>::infinity()) const;

  int triangleCount() const { return static_cast<int>(triangle_ids_.size()); }
  /// The id of triangle i as given to build().
  int triangleId(int i) const { return triangle_ids_[static_cast<size_t>(i)]; }
  bool empty() const { return impl_ == nullptr; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<int> triangle_ids_;
};

/// A relative offset for ray origins on a surface of the given scene size (metres): rays start
/// this far along their direction so they do not hit the surface they leave.
inline float rayEpsilon(float scene_extent) { return 1e-4f * std::max(scene_extent, 1.0f); }

}  // namespace relume
