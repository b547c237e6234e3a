// The panorama viewer at 1280x720: frames per second of the GL pass (headless EGL, into an
// RGBA8 target as a window's back buffer would be), beside the CPU reference renderer of the
// same view in the same run, with the error of the GL frame against that reference.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <epoxy/gl.h>

#include "bench_report.h"
#include "benchmarks.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/view_camera.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"

namespace relume::bench {

std::string benchViewer(const BenchContext& context) {
  constexpr int kWidth = 1280, kHeight = 720;
  auto probe = readImage(context.source_dir / "samples/probes/interior.exr");
  if (!probe) throw std::runtime_error(probe.error().message);
  auto gl = createHeadlessContext();
  if (!gl) throw std::runtime_error(gl.error().message);
  const std::string device = (*gl)->description();

  PanoramaRenderer renderer;
  if (Status s = renderer.setEnvironment(probe->image); !s) throw std::runtime_error(s.message());
  Table table({"renderer", "view", "frame (ms)", "fps", "error vs CPU reference (mean rel.)",
               "speed-up over CPU reference"});
  const struct {
    const char* name;
    ViewCamera camera;
  } views[] = {{"front, fov 70", {0, 0, 70}},
               {"seam, fov 90", {180, 10, 90}},
               {"zenith, fov 100", {30, 85, 100}},
               {"wide, fov 120", {-60, -20, 120}}};
  for (const auto& v : views) {
    PanoramaView view;
    view.camera = v.camera;
    view.tone_map = false;
    RenderTarget display(kWidth, kHeight, ColorFormat::kRgba8);
    const int frames = context.quick ? 30 : 240;
    const double gl_seconds =
        medianSeconds(
            [&] {
              display.bind();
              for (int i = 0; i < frames; ++i) {
                view.camera.yaw_deg =
                    v.camera.yaw_deg + 0.01f * i;  // a real drag changes every frame
                renderer.draw(view, kWidth, kHeight);
              }
              glFinish();
            },
            3) /
        frames;
    // Error: a float frame of the same view against the CPU reference (2x2 supersampled).
    view.camera = v.camera;
    RenderTarget linear(kWidth, kHeight, ColorFormat::kRgba32F);
    linear.bind();
    renderer.draw(view, kWidth, kHeight);
    const Image gpu = linear.readback();
    Image cpu;
    const double cpu_seconds = medianSeconds(
        [&] { cpu = renderViewCpu(probe->image, v.camera, kWidth, kHeight, 2); }, 1, false);
    double rel = 0.0;
    for (size_t i = 0; i < cpu.pixels.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        rel += std::abs(gpu.pixels[i][c] - cpu.pixels[i][c]) / std::max(cpu.pixels[i][c], 1e-2f);
      }
    }
    rel /= 3.0 * static_cast<double>(cpu.pixels.size());
    table.addRow({"GL panorama pass", v.name, format(gl_seconds * 1e3, 2),
                  format(1.0 / gl_seconds, 0), format(rel, 4),
                  format(cpu_seconds / gl_seconds, 0) + "x"});
    table.addRow({"CPU reference (2x2 samples)", v.name, format(cpu_seconds * 1e3, 0),
                  format(1.0 / cpu_seconds, 2), "0 (reference)", "1x"});
  }
  std::ostringstream md;
  md << "### Panorama viewer, 1280x720\n\n"
     << "Device: " << device << ". GL: frames drawn back to back into an RGBA8 target and "
     << "finished (glFinish), median of 3 batches. Peer: the CPU reference renderer of the same "
     << "view (reconstruct/probe/view_camera.h, 2x2 supersampled bilinear, one thread). The "
     << "error compares a float frame of the GL pass with the CPU reference.\n\n"
     << table.markdown();
  return md.str();
}

}  // namespace relume::bench
