#include "reconstruct/radiometry/ray_scene.h"

#include <cmath>
#include <string>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

namespace relume {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> compact_to_triangle;  // Embree primID -> triangle index given to build()
  std::vector<glm::vec3> normals;        // per Embree primID, unnormalised cross product

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayScene::RayScene() = default;
RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

namespace {

std::string deviceError(RTCDevice device, const char* what) {
  const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
  return std::string("ray scene: ") + what + " failed (Embree error " +
         std::to_string(static_cast<int>(code)) + ")";
}

}  // namespace

Expected<RayScene> RayScene::build(const std::vector<glm::vec3>& vertices,
                                   const std::vector<int>& ids) {
  if (vertices.size() != ids.size() * 3) {
    return Error{"ray scene: " + std::to_string(vertices.size()) + " vertices for " +
                 std::to_string(ids.size()) + " triangles (need 3 per triangle)"};
  }
  RayScene out;
  out.triangle_ids_ = ids;
  auto impl = std::make_unique<Impl>();
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device) return Error{deviceError(nullptr, "creating the Embree device")};
  impl->scene = rtcNewScene(impl->device);
  if (!impl->scene) return Error{deviceError(impl->device, "creating the scene")};
  // Robust traversal: rays through a shared edge of two triangles never slip between them
  // (a watertight room must not leak rays into the void).
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);

  for (size_t i = 0; i < ids.size(); ++i) {
    const glm::vec3 n =
        glm::cross(vertices[3 * i + 1] - vertices[3 * i], vertices[3 * i + 2] - vertices[3 * i]);
    const float len = glm::length(n);
    if (!(len > 0.0f) || !std::isfinite(len)) continue;  // degenerate: never hit
    if (ids[i] < 0) return Error{"ray scene: triangle " + std::to_string(i) + " has a negative id"};
    impl->compact_to_triangle.push_back(static_cast<int>(i));
    impl->normals.push_back(n);
  }

  const size_t count = impl->compact_to_triangle.size();
  if (count > 0) {
    RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geometry) return Error{deviceError(impl->device, "creating the triangle geometry")};
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * count));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), count));
    if (!vb || !ib) {
      rtcReleaseGeometry(geometry);
      return Error{deviceError(impl->device, "allocating the geometry buffers")};
    }
    for (size_t c = 0; c < count; ++c) {
      const size_t t = static_cast<size_t>(impl->compact_to_triangle[c]);
      for (int k = 0; k < 3; ++k) {
        const glm::vec3& p = vertices[3 * t + k];
        vb[9 * c + 3 * k + 0] = p.x;
        vb[9 * c + 3 * k + 1] = p.y;
        vb[9 * c + 3 * k + 2] = p.z;
        ib[3 * c + k] = static_cast<unsigned>(3 * c + k);
      }
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(impl->scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl->scene);
  if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE) {
    return Error{deviceError(impl->device, "building the scene")};
  }
  out.impl_ = std::move(impl);
  return out;
}

RayHit RayScene::intersect(const glm::vec3& origin, const glm::vec3& dir, float tnear,
                           float tfar) const {
  RayHit result;
  if (!impl_) return result;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = origin.x;
  rh.ray.org_y = origin.y;
  rh.ray.org_z = origin.z;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return result;
  const unsigned prim = rh.hit.primID;
  result.triangle = impl_->compact_to_triangle[prim];
  result.id = triangle_ids_[static_cast<size_t>(result.triangle)];
  result.t = rh.ray.tfar;
  result.u = rh.hit.u;
  result.v = rh.hit.v;
  result.front = glm::dot(impl_->normals[prim], dir) < 0.0f;
  return result;
}

bool RayScene::occluded(const glm::vec3& origin, const glm::vec3& dir, float tnear,
                        float tfar) const {
  if (!impl_) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = origin.x;
  ray.org_y = origin.y;
  ray.org_z = origin.z;
  ray.dir_x = dir.x;
  ray.dir_y = dir.y;
  ray.dir_z = dir.z;
  ray.tnear = tnear;
  ray.tfar = tfar;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  // Embree marks an occluded ray by setting tfar to -inf.
  return ray.tfar < 0.0f;
}

}  // namespace relume
