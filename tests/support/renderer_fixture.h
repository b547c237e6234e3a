#pragma once
// A GoogleTest fixture for the tests of render/: a headless GL context (EGL surfaceless) and a
// PanoramaRenderer on it, released in reverse order. Header-only, since only the render/ tests
// link GL.
#include <memory>

#include <gtest/gtest.h>

#include "render/gl_context.h"
#include "render/panorama_renderer.h"

namespace relume::test {

class PanoramaRendererFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = createHeadlessContext();
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(context).value();
    renderer_ = std::make_unique<PanoramaRenderer>();
  }
  void TearDown() override {
    renderer_.reset();
    context_.reset();
  }
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<PanoramaRenderer> renderer_;
};

}  // namespace relume::test
