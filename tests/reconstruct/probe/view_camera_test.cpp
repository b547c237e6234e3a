// The viewer's camera (reconstruct/probe/view_camera.h): an orthonormal frame, the centre ray along
// yaw/pitch, and projection as the inverse of rayDirection.
#include "reconstruct/probe/view_camera.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace relume {
namespace {

TEST(ViewCamera, FrameIsOrthonormalAndRightHanded) {
  for (float yaw : {-180.0f, -37.0f, 0.0f, 90.0f, 359.0f}) {
    for (float pitch : {-95.0f, -89.9f, -10.0f, 0.0f, 45.0f, 89.9f, 120.0f}) {
      const glm::mat3 m = ViewCamera{yaw, pitch, 60.0f}.probeFromView();
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(glm::length(m[i]), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(m[i], m[(i + 1) % 3]), 0.0f, 1e-5f);
      }
      EXPECT_NEAR(glm::dot(glm::cross(m[0], m[1]), m[2]), 1.0f, 1e-5f);
    }
  }
}

TEST(ViewCamera, CentreRayFollowsYawAndPitch) {
  const glm::vec3 ahead = ViewCamera{0, 0, 60}.rayDirection({50, 50}, 100, 100);
  EXPECT_NEAR(ahead.y, 1.0f, 1e-6f);
  const glm::vec3 right = ViewCamera{90, 0, 60}.rayDirection({50, 50}, 100, 100);
  EXPECT_NEAR(right.x, 1.0f, 1e-6f);
  const glm::vec3 up = ViewCamera{0, 89.9f, 60}.rayDirection({50, 50}, 100, 100);
  EXPECT_GT(up.z, 0.9999f);
  // The top edge of the image is fov/2 above the centre.
  const glm::vec3 top = ViewCamera{0, 0, 60}.rayDirection({50, 0}, 100, 100);
  EXPECT_NEAR(std::asin(top.z), M_PI / 6.0, 1e-5);
  // Image x grows to the right: a ray right of centre turns towards +X.
  const glm::vec3 right_of_centre = ViewCamera{0, 0, 60}.rayDirection({90, 50}, 100, 100);
  EXPECT_GT(right_of_centre.x, 0.0f);
}

TEST(ViewCamera, ProjectInvertsRayDirection) {
  const ViewCamera cam{33.0f, -20.0f, 75.0f};
  for (float x : {0.5f, 100.0f, 639.5f}) {
    for (float y : {0.5f, 240.0f, 479.5f}) {
      glm::vec2 p;
      ASSERT_TRUE(cam.project(cam.rayDirection({x, y}, 640, 480), 640, 480, &p));
      EXPECT_NEAR(p.x, x, 1e-3f);
      EXPECT_NEAR(p.y, y, 1e-3f);
    }
  }
  glm::vec2 p;
  EXPECT_FALSE(cam.project(-cam.rayDirection({320, 240}, 640, 480), 640, 480, &p));
}

TEST(ViewCamera, CpuViewOfConstantMapIsConstant) {
  const Image map(64, 32, glm::vec3(0.25f, 0.5f, 2.0f));
  const Image view = renderViewCpu(map, ViewCamera{10, 80, 100}, 40, 30, 2);
  for (const glm::vec3& p : view.pixels) {
    EXPECT_NEAR(p.r, 0.25f, 1e-6f);
    EXPECT_NEAR(p.b, 2.0f, 1e-6f);
  }
}

}  // namespace
}  // namespace relume
