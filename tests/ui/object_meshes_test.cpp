// Render mode's object meshes (ui/render/object_meshes.h) on a headless GL context: a built-in
// shape is ready at once; a 1-million-triangle OBJ is read off the UI thread (request() and
// every poll() return at once while it reads; the one poll that uploads it is timed and
// reported), then drawable; a file that does not import keeps its error and is not read again.
#include "ui/render/object_meshes.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "render/gl_context.h"
#include "support/object_meshes.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

class ObjectMeshesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = createHeadlessContext();
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(context).value();
  }
  void TearDown() override {
    meshes_.reset();
    context_.reset();
  }
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<ObjectMeshes> meshes_ = std::make_unique<ObjectMeshes>();
};

TEST_F(ObjectMeshesTest, ABuiltInShapeIsReadyAtOnce) {
  ObjectSource box;
  box.kind = ObjectSource::Kind::kBox;
  box.size_m = {0.4, 0.6, 0.8};
  meshes_->request(box);
  const ObjectMeshes::Entry* entry = meshes_->find(box);
  ASSERT_NE(entry, nullptr);
  ASSERT_TRUE(entry->ready) << entry->error;
  EXPECT_EQ(entry->triangles, 12);
  EXPECT_NEAR(entry->bounds.max.z, 0.8, 1e-6);
  EXPECT_FALSE(meshes_->busy());
}

// A million triangles in the optimised build; a fifth of that under the sanitizers, where reading
// a million takes over two minutes of CI's time and what is tested (the read runs in the
// background, a poll never waits for it) does not depend on the size.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kBigSegments = 450;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr int kBigSegments = 450;
#else
constexpr int kBigSegments = 1000;
#endif
#else
constexpr int kBigSegments = 1000;
#endif

TEST_F(ObjectMeshesTest, AMillionTriangleFileIsReadInTheBackground) {
  const fs::path file = test::outputDir() / "million.obj";
  const ObjectMesh big = makeSphereObject(0.5, glm::vec3(0.7f), kBigSegments);
  ASSERT_GE(big.triangleCount(), kBigSegments * kBigSegments * 99 / 100);
  test::writePlainObj(big, file);
  ObjectSource source;
  source.kind = ObjectSource::Kind::kFile;
  source.path = file;
  Clock::time_point t = Clock::now();
  meshes_->request(source);
  EXPECT_LT(msSince(t), 100.0) << "request() only starts the job";
  EXPECT_TRUE(meshes_->busy());
  EXPECT_EQ(meshes_->loadingName(), "million.obj");
  double longest_idle_poll_ms = 0.0, upload_ms = 0.0;
  std::optional<ObjectMeshes::Loaded> loaded;
  const Clock::time_point start = Clock::now();
  while (!loaded && msSince(start) < 300000.0) {
    t = Clock::now();
    loaded = meshes_->poll();
    (loaded ? upload_ms : longest_idle_poll_ms) =
        std::max(loaded ? upload_ms : longest_idle_poll_ms, msSince(t));
    if (!loaded) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(loaded.has_value()) << "not read in 300 s";
  EXPECT_TRUE(loaded->ok) << loaded->message;
  EXPECT_LT(longest_idle_poll_ms, 50.0) << "a poll while it reads must not wait for it";
  const ObjectMeshes::Entry* entry = meshes_->find(source);
  ASSERT_NE(entry, nullptr);
  ASSERT_TRUE(entry->ready);
  EXPECT_EQ(entry->triangles, big.triangleCount());
  EXPECT_FALSE(meshes_->busy());
  test::reportMeasured("object_million_read_s", msSince(start) / 1000.0);
  test::reportMeasured("object_million_upload_ms", upload_ms);
}

TEST_F(ObjectMeshesTest, AFileThatDoesNotImportKeepsItsError) {
  const fs::path file = test::outputDir() / "broken.obj";
  std::ofstream(file) << "v 0 0 0\nf 1 2 3\n";
  ObjectSource source;
  source.kind = ObjectSource::Kind::kFile;
  source.path = file;
  meshes_->request(source);
  std::optional<ObjectMeshes::Loaded> loaded;
  const Clock::time_point start = Clock::now();
  while (!loaded && msSince(start) < 30000.0) {
    loaded = meshes_->poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(loaded.has_value());
  EXPECT_FALSE(loaded->ok);
  EXPECT_NE(loaded->message.find("broken.obj"), std::string::npos) << loaded->message;
  meshes_->request(source);  // known: not read again
  EXPECT_FALSE(meshes_->busy());
  ASSERT_NE(meshes_->find(source), nullptr);
  EXPECT_FALSE(meshes_->find(source)->ready);
}

}  // namespace
}  // namespace relume
