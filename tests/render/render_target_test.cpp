// Off-screen render targets (render/render_target.h): clear and read back in every colour
// format, row 0 at the top, and the precondition errors.
#include "render/render_target.h"

#include <epoxy/gl.h>
#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "render/gl_context.h"
#include "render/gl_util.h"

namespace relume {
namespace {

class RenderTargetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = createHeadlessContext();
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(context).value();
  }
  std::unique_ptr<GlContext> context_;
};

TEST_F(RenderTargetTest, ClearReadsBackWithRowZeroAtTheTop) {
  for (ColorFormat format : {ColorFormat::kRgba8, ColorFormat::kRgba16F, ColorFormat::kRgba32F}) {
    SCOPED_TRACE(static_cast<int>(format));
    const int width = 40, height = 30;
    RenderTarget target(width, height, format);
    EXPECT_EQ(target.width(), width);
    EXPECT_EQ(target.height(), height);
    EXPECT_NE(target.colorTexture(), 0u);
    target.bind();
    // 0.25/0.5/0.75 are exact in the float formats; RGBA8 rounds them to a code (<= 1/255).
    glClearColor(0.25f, 0.5f, 0.75f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    // GL's scissor origin is the bottom left: (0, height/2) with height/2 rows is the TOP left
    // quadrant, which must come back in Image rows 0 .. height/2 - 1.
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, height / 2, width / 4, height / 2);
    glClearColor(1.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    const Image image = target.readback();
    ASSERT_EQ(image.width, width);
    ASSERT_EQ(image.height, height);
    const float tolerance = format == ColorFormat::kRgba8 ? 1.0f / 255.0f : 1e-3f;
    auto near = [&](glm::vec3 a, glm::vec3 b) {
      return glm::all(glm::lessThanEqual(glm::abs(a - b), glm::vec3(tolerance)));
    };
    const glm::vec3 background(0.25f, 0.5f, 0.75f), marked(1.0f, 0.0f, 0.0f);
    int wrong = 0;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const bool in_mark = y < height / 2 && x < width / 4;
        if (!near(image.at(x, y), in_mark ? marked : background)) ++wrong;
      }
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_TRUE(near(image.at(0, 0), marked));
    EXPECT_TRUE(near(image.at(0, height - 1), background));
    EXPECT_TRUE(near(image.at(width - 1, 0), background));
    EXPECT_EQ(takeGlErrors("render target"), "");
  }
}

TEST_F(RenderTargetTest, FloatTargetKeepsHighDynamicRange) {
  RenderTarget target(8, 8, ColorFormat::kRgba32F);
  const float value[4] = {1234.5f, -0.125f, 1e-6f, 1.0f};
  target.bind();
  glClearBufferfv(GL_COLOR, 0, value);
  const Image image = target.readback();
  EXPECT_FLOAT_EQ(image.at(3, 5).r, 1234.5f);
  EXPECT_FLOAT_EQ(image.at(3, 5).g, -0.125f);
  EXPECT_FLOAT_EQ(image.at(3, 5).b, 1e-6f);
}

TEST_F(RenderTargetTest, ReadbackRestoresTheReadFramebuffer) {
  RenderTarget a(4, 4), b(4, 4);
  GLint before = 0, after = 0;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &before);
  (void)a.readback();
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &after);
  EXPECT_EQ(before, after);
  EXPECT_EQ(takeGlErrors("readback"), "");
}

TEST_F(RenderTargetTest, BadSizesThrow) {
  EXPECT_THROW(RenderTarget(0, 10), PreconditionError);
  EXPECT_THROW(RenderTarget(10, -1), PreconditionError);
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  try {
    RenderTarget too_big(max_size + 1, 4);
    ADD_FAILURE() << "a target wider than GL_MAX_TEXTURE_SIZE must not be complete";
  } catch (const PreconditionError& e) {
    std::printf("too big: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("incomplete"), std::string::npos);
  }
  EXPECT_EQ(takeGlErrors("after"), "");  // the constructor drained its own errors
}

TEST_F(RenderTargetTest, ShaderErrorsThrowWithTheLog) {
  const char* vertex = "#version 450 core\nvoid main() { gl_Position = vec4(0.0); }\n";
  const char* broken = "#version 450 core\nout vec4 c;\nvoid main() { c = vec4(undeclared); }\n";
  try {
    (void)gl::linkProgram("broken", vertex, broken);
    ADD_FAILURE() << "a fragment shader with an undeclared name must not compile";
  } catch (const PreconditionError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("fragment"), std::string::npos) << message;
    EXPECT_NE(message.find("undeclared"), std::string::npos) << message;
  }
  const char* fine = "#version 450 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
  const uint32_t program = gl::linkProgram("fine", vertex, fine);
  EXPECT_NE(program, 0u);
  glDeleteProgram(program);
  EXPECT_EQ(takeGlErrors("programs"), "");
}

}  // namespace
}  // namespace relume
