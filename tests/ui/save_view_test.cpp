// "Save as" (ui/save_view_panel.h): each kind of output written, read back and checked, on a
// headless GL context; and the error when no probe is loaded.
#include "ui/view/save_view_panel.h"

#include <gtest/gtest.h>

#include "reconstruct/io/hdr_io.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "support/test_support.h"

namespace relume {
namespace {

class SaveView : public ::testing::Test {
 protected:
  void SetUp() override {
    auto gl = createHeadlessContext();
    ASSERT_TRUE(gl.ok()) << gl.error().message;
    context_ = std::move(gl).value();
    renderer_ = std::make_unique<PanoramaRenderer>();
    env_.radiance = Image(64, 32, glm::vec3(0.5f, 1.0f, 2.0f));
    env_.confidence = ScalarImage(64, 32, 0.25f);
    ASSERT_TRUE(renderer_->setEnvironment(env_.radiance).ok());
  }
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<PanoramaRenderer> renderer_;
  EnvironmentMap env_;
};

TEST_F(SaveView, WritesViewLatLongCubeCrossAndConfidence) {
  const auto dir = test::outputDir();
  SaveViewState request;
  const ViewCamera camera;

  request.what = SaveWhat::kView;
  request.path = (dir / "view.exr").string();
  ASSERT_TRUE(saveRequested(request, &env_, *renderer_, camera, {}, 40, 30).ok());
  auto view = readImage(request.path);
  ASSERT_TRUE(view.ok()) << view.error().message;
  EXPECT_EQ(view->image.width, 40);
  EXPECT_NEAR(view->image.at(20, 15).b, 2.0f, 1e-4f);  // linear, not tone-mapped

  request.what = SaveWhat::kLatLong;
  request.path = (dir / "latlong.exr").string();
  ASSERT_TRUE(saveRequested(request, &env_, *renderer_, camera, {}, 40, 30).ok());
  auto map = readImage(request.path);
  ASSERT_TRUE(map.ok()) << map.error().message;
  EXPECT_EQ(map->image.width, 64);
  EXPECT_NEAR(map->image.at(3, 3).g, 1.0f, 1e-6f);
  EXPECT_NE(map->details.find("RGBA"), std::string::npos) << map->details;  // confidence as alpha

  request.what = SaveWhat::kCubeCross;
  request.cube_face = 16;
  request.path = (dir / "cross.exr").string();
  ASSERT_TRUE(saveRequested(request, &env_, *renderer_, camera, {}, 40, 30).ok());
  auto cross = readImage(request.path);
  ASSERT_TRUE(cross.ok()) << cross.error().message;
  EXPECT_EQ(cross->image.width, 64);
  EXPECT_EQ(cross->image.height, 48);
  EXPECT_NEAR(cross->image.at(24, 24).r, 0.5f, 1e-4f);  // the +Y face
  EXPECT_EQ(cross->image.at(2, 2).r, 0.0f);             // an unused cell

  request.what = SaveWhat::kConfidence;
  request.path = (dir / "confidence.exr").string();
  ASSERT_TRUE(saveRequested(request, &env_, *renderer_, camera, {}, 40, 30).ok());
  auto confidence = readImage(request.path);
  ASSERT_TRUE(confidence.ok()) << confidence.error().message;
  EXPECT_NEAR(confidence->image.at(10, 10).r, 0.25f, 1e-6f);
}

TEST_F(SaveView, ErrorsNameTheProblem) {
  SaveViewState request;
  request.what = SaveWhat::kLatLong;
  request.path = "/no/such/folder/map.exr";
  const Status missing_probe = saveRequested(request, nullptr, *renderer_, {}, {}, 8, 8);
  EXPECT_FALSE(missing_probe.ok());
  EXPECT_NE(missing_probe.message().find("no probe"), std::string::npos);
  const Status bad_folder = saveRequested(request, &env_, *renderer_, {}, {}, 8, 8);
  EXPECT_FALSE(bad_folder.ok());
  EXPECT_NE(bad_folder.message().find("/no/such/folder"), std::string::npos)
      << bad_folder.message();
}

}  // namespace
}  // namespace relume
