// Headless EGL contexts (render/gl_context.h): an OpenGL 4.5 core context with no display, two
// in sequence and two at once, and the window path's error when there is no X display.
#include "render/gl_context.h"

#include <cstdlib>
#include <cstring>
#include <string>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

namespace relume {
namespace {

std::string glString(GLenum name) {
  const GLubyte* value = glGetString(name);
  return value != nullptr ? reinterpret_cast<const char*>(value) : "";
}

TEST(HeadlessContext, IsOpenGl45CoreWithNoErrors) {
  auto context = createHeadlessContext();
  ASSERT_TRUE(context.ok()) << context.error().message;
  const std::string version = glString(GL_VERSION);
  const std::string renderer = glString(GL_RENDERER);
  std::printf("GL_RENDERER: %s\nGL_VERSION: %s\ndescription: %s\n", renderer.c_str(),
              version.c_str(), (*context)->description().c_str());
  EXPECT_EQ(version.rfind("4.5", 0), 0u) << version;
  EXPECT_FALSE(renderer.empty());
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_EQ(major, 4);
  EXPECT_GE(minor, 5);
  EXPECT_NE(profile & GL_CONTEXT_CORE_PROFILE_BIT, 0);
  EXPECT_NE((*context)->description().find(renderer), std::string::npos);
  EXPECT_EQ(takeGlErrors("after queries"), "");
}

TEST(HeadlessContext, TwoContextsInSequenceBothWork) {
  for (int i = 0; i < 2; ++i) {
    auto context = createHeadlessContext();
    ASSERT_TRUE(context.ok()) << "context " << i << ": " << context.error().message;
    // Do real work: a clear into a texture and a read-back.
    GLuint texture = 0, framebuffer = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &texture);
    glTextureStorage2D(texture, 1, GL_RGBA32F, 4, 4);
    glCreateFramebuffers(1, &framebuffer);
    glNamedFramebufferTexture(framebuffer, GL_COLOR_ATTACHMENT0, texture, 0);
    ASSERT_EQ(glCheckNamedFramebufferStatus(framebuffer, GL_FRAMEBUFFER),
              static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
    const float clear[4] = {0.25f * (i + 1), 0.5f, 0.75f, 1.0f};
    glClearNamedFramebufferfv(framebuffer, GL_COLOR, 0, clear);
    float pixel[4] = {0, 0, 0, 0};
    glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
    glReadPixels(1, 1, 1, 1, GL_RGBA, GL_FLOAT, pixel);
    EXPECT_FLOAT_EQ(pixel[0], clear[0]);
    EXPECT_FLOAT_EQ(pixel[2], clear[2]);
    glDeleteFramebuffers(1, &framebuffer);
    glDeleteTextures(1, &texture);
    EXPECT_EQ(takeGlErrors("context work"), "");
  }
}

TEST(HeadlessContext, TwoContextsAtOnceStayValid) {
  auto first = createHeadlessContext();
  ASSERT_TRUE(first.ok()) << first.error().message;
  {
    auto second = createHeadlessContext();
    ASSERT_TRUE(second.ok()) << second.error().message;
    EXPECT_EQ(glString(GL_VERSION).rfind("4.5", 0), 0u);
  }
  // Destroying the second must not terminate the display the first still uses.
  (*first)->makeCurrent();
  EXPECT_EQ(glString(GL_VERSION).rfind("4.5", 0), 0u);
  GLuint buffer = 0;
  glCreateBuffers(1, &buffer);
  EXPECT_NE(buffer, 0u);
  glDeleteBuffers(1, &buffer);
  EXPECT_EQ(takeGlErrors("first context"), "");
}

TEST(GlErrors, TakeGlErrorsNamesAndDrainsTheQueue) {
  auto context = createHeadlessContext();
  ASSERT_TRUE(context.ok()) << context.error().message;
  glEnable(0x1234);  // GL_INVALID_ENUM
  const std::string errors = takeGlErrors("probe");
  EXPECT_EQ(errors, "probe: GL_INVALID_ENUM");
  EXPECT_EQ(takeGlErrors("again"), "");
}

TEST(Window, ReportsAnErrorWithoutADisplay) {
  if (std::getenv("DISPLAY") != nullptr && std::strlen(std::getenv("DISPLAY")) > 0) {
    // With a display (e.g. under Xvfb) the window must open instead.
    auto window =
        Window::create(WindowOptions{.title = "test", .width = 64, .height = 48, .visible = false});
    ASSERT_TRUE(window.ok()) << window.error().message;
    EXPECT_EQ(glString(GL_VERSION).rfind("4.5", 0), 0u);
    EXPECT_EQ((*window)->framebufferSize(), glm::ivec2(64, 48));
    EXPECT_FALSE((*window)->shouldClose());
    (*window)->requestClose();
    EXPECT_TRUE((*window)->shouldClose());
    (*window)->swapBuffers();
    EXPECT_EQ(takeGlErrors("window"), "");
    return;
  }
  auto window = Window::create(WindowOptions{});
  ASSERT_FALSE(window.ok());
  std::printf("no display: %s\n", window.error().message.c_str());
  EXPECT_NE(window.error().message.find("glfwInit"), std::string::npos);
  // Creating again must fail the same way, not crash.
  EXPECT_FALSE(Window::create(WindowOptions{}).ok());
}

TEST(Window, RejectsABadSize) {
  auto window = Window::create(WindowOptions{.width = 0, .height = 10});
  ASSERT_FALSE(window.ok());
  EXPECT_NE(window.error().message.find("bad size"), std::string::npos);
}

}  // namespace
}  // namespace relume
