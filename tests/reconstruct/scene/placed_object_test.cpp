// A placed object and its source (reconstruct/scene/augmentation.h): worldFromObject is
// translate(position) * rotateZ(yaw) * scale, with yaw turning +X towards +Y; loadObjectMesh
// builds the built-in shapes, imports files with their options, and turns every bad source (as a
// project file may hold) into an error that names it.
#include "reconstruct/scene/augmentation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace relume {
namespace {

glm::dvec3 apply(const glm::dmat4& m, const glm::dvec3& p) {
  const glm::dvec4 q = m * glm::dvec4(p, 1.0);
  return glm::dvec3(q) / q.w;
}

void expectNear(const glm::dvec3& a, const glm::dvec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
}

TEST(PlacedObject, WorldFromObjectTranslatesTurnsAboutZAndScales) {
  PlacedObject object;
  EXPECT_EQ(object.worldFromObject(), glm::dmat4(1.0));
  object.position_m = {1.0, 2.0, 0.5};
  object.yaw_deg = 90.0;
  object.scale = 2.0;
  const glm::dmat4 world_from_object = object.worldFromObject();
  // The origin (the bottom centre) goes to the position; +X turns to +Y; up stays up.
  expectNear(apply(world_from_object, {0, 0, 0}), {1.0, 2.0, 0.5});
  expectNear(apply(world_from_object, {1, 0, 0}), {1.0, 4.0, 0.5});
  expectNear(apply(world_from_object, {0, 1, 0}), {-1.0, 2.0, 0.5});
  expectNear(apply(world_from_object, {0, 0, 1}), {1.0, 2.0, 2.5});
  object.yaw_deg = 30.0;
  object.scale = 1.0;
  const glm::dvec3 x = apply(object.worldFromObject(), {1, 0, 0}) - object.position_m;
  expectNear(x, {std::cos(M_PI / 6), std::sin(M_PI / 6), 0.0});
}

TEST(PlacedObject, LoadObjectMeshBuildsShapesAndImportsFiles) {
  ObjectSource sphere;
  sphere.kind = ObjectSource::Kind::kSphere;
  sphere.radius_m = 0.4;
  sphere.albedo = glm::vec3(0.3f);
  ObjectImportReport report;
  report.warnings.push_back("left over from before");
  const Expected<ObjectMesh> ball = loadObjectMesh(sphere, &report);
  ASSERT_TRUE(ball) << ball.error().message;
  EXPECT_EQ(ball->triangleCount(), makeSphereObject(0.4, glm::vec3(0.3f)).triangleCount());
  EXPECT_EQ(report.triangles, ball->triangleCount());
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_FLOAT_EQ(ball->bounds_max.z, 0.8f);

  ObjectSource box;
  box.kind = ObjectSource::Kind::kBox;
  box.size_m = {1.0, 0.5, 0.25};
  const Expected<ObjectMesh> block = loadObjectMesh(box);
  ASSERT_TRUE(block) << block.error().message;
  EXPECT_EQ(block->triangleCount(), 12);
  EXPECT_EQ(block->bounds_max, glm::vec3(0.5f, 0.25f, 0.25f));

  ObjectSource chair;
  chair.kind = ObjectSource::Kind::kFile;
  chair.path = test::samplePath("furniture/armchair2/armchair2.obj");
  chair.import.metres_per_unit = 0.01;
  chair.import.up = UpAxis::kY;
  const Expected<ObjectMesh> armchair = loadObjectMesh(chair, &report);
  ASSERT_TRUE(armchair) << armchair.error().message;
  EXPECT_EQ(report.triangles, armchair->triangleCount());
  EXPECT_GT(armchair->bounds_max.z, 0.7f);
}

TEST(PlacedObject, BadSourcesAreErrorsNotExceptions) {
  ObjectSource sphere;
  sphere.radius_m = -1.0;
  const Expected<ObjectMesh> no_ball = loadObjectMesh(sphere);
  ASSERT_FALSE(no_ball);
  EXPECT_NE(no_ball.error().message.find("a sphere: "), std::string::npos);
  EXPECT_NE(no_ball.error().message.find("radius"), std::string::npos);
  ObjectSource box;
  box.kind = ObjectSource::Kind::kBox;
  box.size_m = {1.0, std::nan(""), 1.0};
  EXPECT_FALSE(loadObjectMesh(box));
  box.size_m = {1.0, 1.0, 1.0};
  box.albedo = glm::vec3(2.0f);
  EXPECT_FALSE(loadObjectMesh(box));
  ObjectSource file;
  file.kind = ObjectSource::Kind::kFile;
  file.path = test::outputDir() / "gone.obj";
  const Expected<ObjectMesh> gone = loadObjectMesh(file);
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.error().message.find(file.path.string() + ": no such file"), std::string::npos);
  file.import.metres_per_unit = 0.0;
  const Expected<ObjectMesh> unitless = loadObjectMesh(file);
  ASSERT_FALSE(unitless);
  EXPECT_NE(unitless.error().message.find("metres per unit"), std::string::npos);
}

}  // namespace
}  // namespace relume
