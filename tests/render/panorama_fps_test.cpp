// Frames per second of the panorama viewer's pass at 1280x720, for the lead's benchmark notes.
// Prints timings and never asserts them (DESIGN.md section 5: tests do not time); it asserts
// only that the frames were drawn without GL errors. With DISPLAY set (e.g. under Xvfb) it also
// times a real GLFW window, swap included.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <thread>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"
#include "support/test_support.h"

namespace relume {
namespace {

constexpr int kWidth = 1280, kHeight = 720;
constexpr int kFrames = 20;

unsigned cores() { return std::max(1u, std::thread::hardware_concurrency()); }

Image viewerMap() {
  auto loaded = readImage(test::samplePath("probes/interior.exr"));
  if (loaded.ok()) return loaded->image;
  std::printf("(interior.exr not readable: %s; timing an analytic 1024x512 map)\n",
              loaded.error().message.c_str());
  Image map(1024, 512);
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      map.at(x, y) = 0.5f + 0.5f * latlong::directionFromPixel(x, y, map.width, map.height);
    }
  }
  return map;
}

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Fps {
  double wall = 0.0;    // frames per second of wall-clock time
  double cpu_ms = 0.0;  // CPU time of the whole process per frame (llvmpipe's threads too)
};

/// Draws kFrames frames turning the view, calling `finish` after each. On a shared, loaded
/// machine the wall-clock rate says little; CPU time per frame (all of llvmpipe's threads)
/// divided among the machine's cores estimates the rate on an idle machine.
template <class Finish>
Fps timeFrames(const PanoramaRenderer& renderer, Finish finish) {
  PanoramaView view;
  view.tone.exposure_stops = 0.5f;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = processCpuSeconds();
  for (int i = 0; i < kFrames; ++i) {
    view.camera = ViewCamera{3.0f * i, 10.0f - 0.5f * i, 75.0f};
    renderer.draw(view, kWidth, kHeight);
    finish();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return Fps{kFrames / seconds, 1e3 * (processCpuSeconds() - cpu_start) / kFrames};
}

TEST(PanoramaFps, Headless1280x720) {
  auto context = createHeadlessContext();
  ASSERT_TRUE(context.ok()) << context.error().message;
  PanoramaRenderer renderer;
  const Image map = viewerMap();
  ASSERT_TRUE(renderer.setEnvironment(map).ok());
  for (ColorFormat format : {ColorFormat::kRgba8, ColorFormat::kRgba16F}) {
    RenderTarget target(kWidth, kHeight, format);
    target.bind();
    renderer.draw(PanoramaView{}, kWidth, kHeight);  // first draw: driver-side setup
    glFinish();
    const Fps fps = timeFrames(renderer, [] { glFinish(); });
    std::printf(
        "%s: headless FBO, %dx%d map -> %dx%d %s: %.1f fps wall; %.2f ms CPU per frame "
        "(~%.0f fps on %u idle cores)\n",
        (*context)->description().c_str(), map.width, map.height, kWidth, kHeight,
        format == ColorFormat::kRgba8 ? "RGBA8" : "RGBA16F", fps.wall, fps.cpu_ms,
        cores() * 1e3 / fps.cpu_ms, cores());
    EXPECT_EQ(takeGlErrors("frames"), "");
    const Image last = target.readback();
    EXPECT_NE(last.at(0, 0), last.at(kWidth / 2, kHeight / 2));  // drew a view, not a fill
  }
}

TEST(PanoramaFps, Window1280x720) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') GTEST_SKIP() << "no DISPLAY (run under Xvfb)";
  auto window = Window::create(WindowOptions{.title = "fps", .width = kWidth, .height = kHeight});
  ASSERT_TRUE(window.ok()) << window.error().message;
  PanoramaRenderer renderer;
  ASSERT_TRUE(renderer.setEnvironment(viewerMap()).ok());
  const glm::ivec2 size = (*window)->framebufferSize();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, size.x, size.y);
  const Fps fps = timeFrames(renderer, [&] { (*window)->swapBuffers(); });
  std::printf(
      "%s: GLFW window %dx%d, swap included: %.1f fps wall; %.2f ms CPU per frame "
      "(~%.0f fps on %u idle cores)\n",
      (*window)->description().c_str(), size.x, size.y, fps.wall, fps.cpu_ms,
      cores() * 1e3 / fps.cpu_ms, cores());
  EXPECT_EQ(takeGlErrors("window frames"), "");
}

}  // namespace
}  // namespace relume
