// The real window under Xvfb with real X input (xdotool, through the XTEST extension): a mouse
// drag turns the view by exactly the dragged distance (grab the picture), undo brings it back,
// the scroll wheel zooms about the centre, redo re-applies it, the run has no GL errors and
// exits 0. Screenshots are the program's own (F12 and --screenshot), read back from its
// framebuffer. With RELUME_UPDATE_DOCS=1 the final one is copied to docs/images/viewer.png.
// The X server, child processes and xdotool come from support/ui_harness.h.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "reconstruct/base/tonemap.h"
#include "reconstruct/io/hdr_io.h"
#include "support/test_support.h"
#include "support/ui_harness.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr int kW = 1280, kH = 720;

using test::Child;
using test::onPath;
using test::readFile;
using test::waitUntil;

// Display-space values (0..255, as on screen) of a PNG screenshot.
struct Screen {
  int width = 0, height = 0;
  std::vector<float> gray;  // luminance of the display codes
  std::vector<float> rgb;
  float at(int x, int y) const { return gray[static_cast<size_t>(y) * width + x]; }
  float bilinear(float x, float y) const {  // continuous coordinates, pixel centres at +0.5
    const float fx = x - 0.5f, fy = y - 0.5f;
    const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
    const float tx = fx - x0, ty = fy - y0;
    auto g = [&](int xx, int yy) {
      xx = std::clamp(xx, 0, width - 1);
      yy = std::clamp(yy, 0, height - 1);
      return at(xx, yy);
    };
    return (1 - ty) * ((1 - tx) * g(x0, y0) + tx * g(x0 + 1, y0)) +
           ty * ((1 - tx) * g(x0, y0 + 1) + tx * g(x0 + 1, y0 + 1));
  }
};

std::optional<Screen> readScreen(const fs::path& path) {
  Expected<LoadedImage> loaded = readImage(path);
  if (!loaded) {
    ADD_FAILURE() << loaded.error().message;
    return std::nullopt;
  }
  const Image& image = loaded->image;
  Screen s;
  s.width = image.width;
  s.height = image.height;
  for (const glm::vec3& p : image.pixels) {
    glm::vec3 code;
    for (int c = 0; c < 3; ++c) code[c] = 255.0f * toneMapChannel(p[c], ToneMap{});
    s.rgb.insert(s.rgb.end(), {code.r, code.g, code.b});
    s.gray.push_back(0.299f * code.r + 0.587f * code.g + 0.114f * code.b);
  }
  return s;
}

// Fraction of pixels in rows [top, bottom) whose colour differs by more than `levels` codes in
// any channel, and the mean absolute difference.
struct Difference {
  double changed_fraction = 0.0;
  double mean_abs = 0.0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // bounding box of the changed pixels
};
std::ostream& operator<<(std::ostream& out, const Difference& d) {
  return out << 100.0 * d.changed_fraction << "% pixels changed (in x " << d.x0 << ".." << d.x1
             << ", y " << d.y0 << ".." << d.y1 << "), mean |diff| " << d.mean_abs << " levels";
}
Difference compareRows(const Screen& a, const Screen& b, int top, int bottom, float levels) {
  size_t changed = 0, count = 0;
  double sum = 0.0;
  Difference out;
  for (int y = top; y < bottom; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const size_t i = 3 * (static_cast<size_t>(y) * a.width + x);
      float worst = 0.0f;
      for (int c = 0; c < 3; ++c) {
        const float d = std::abs(a.rgb[i + c] - b.rgb[i + c]);
        worst = std::max(worst, d);
        sum += d;
      }
      if (worst > levels) {
        ++changed;
        out.x0 = std::min(out.x0, x), out.x1 = std::max(out.x1, x);
        out.y0 = std::min(out.y0, y), out.y1 = std::max(out.y1, y);
      }
      ++count;
    }
  }
  out.changed_fraction = static_cast<double>(changed) / count;
  out.mean_abs = sum / (3.0 * count);
  return out;
}

// Mean |after(p + shift) - before(p)| over a square patch of `before` centred at `centre`.
double patchDifference(const Screen& before, const Screen& after, int cx, int cy, int half, int dx,
                       int dy) {
  double sum = 0.0;
  for (int y = cy - half; y < cy + half; ++y) {
    for (int x = cx - half; x < cx + half; ++x)
      sum += std::abs(after.at(x + dx, y + dy) - before.at(x, y));
  }
  return sum / (4.0 * half * half);
}

// Mean |zoomed(p) - before(centre + (p - centre) / scale)| over a square about the centre.
double zoomDifference(const Screen& before, const Screen& zoomed, float scale, int half) {
  const float cx = 0.5f * kW, cy = 0.5f * kH;
  double sum = 0.0;
  int n = 0;
  for (int y = kH / 2 - half; y < kH / 2 + half; y += 2) {
    for (int x = kW / 2 - half; x < kW / 2 + half; x += 2) {
      const float sx = cx + (x + 0.5f - cx) / scale, sy = cy + (y + 0.5f - cy) / scale;
      sum += std::abs(zoomed.at(x, y) - before.bilinear(sx, sy));
      ++n;
    }
  }
  return sum / n;
}

class WindowSmoke : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!onPath("Xvfb") || !onPath("xdotool")) {
      GTEST_SKIP() << "needs Xvfb and xdotool (Debian packages xvfb, xdotool) on PATH";
    }
    dir_ = test::outputDir();
    // Xvfb picks a free display itself and reports its number once it is ready.
    x_ = std::make_unique<test::XSession>(dir_, "1280x800x24");
    ASSERT_TRUE(x_->ok()) << "Xvfb did not start: " << x_->log();
  }

  // Runs xdotool with `args` on our display; returns its stdout ("" on failure).
  std::string xdotool(const std::vector<std::string>& args,
                      std::chrono::milliseconds timeout = 20s) {
    return x_->xdotool(args, timeout);
  }

  // Presses F12 and waits for screenshot number `index` (the program numbers them from 000).
  std::optional<Screen> screenshot(int index) {
    char name[64];
    std::snprintf(name, sizeof name, "relume-screenshot-%03d.png", index);
    const fs::path path = dir_ / name;
    // After a pause: the program draws a few frames after input, and ImGui's auto-resized
    // panels settle one frame after their content changes.
    xdotool({"sleep", "0.4", "key", "F12"});
    if (!waitUntil([&] { return fs::exists(path); }, 30s)) {
      ADD_FAILURE() << "no " << name << " after F12; stderr: " << readFile(dir_ / "relume.err");
      return std::nullopt;
    }
    return readScreen(path);
  }

  // Starts the program on the sample probe and waits until it shows it; returns the window id.
  std::string startRelume(std::unique_ptr<Child>& relume) {
    Child::Spec spec;
    spec.argv = {RELUME_BINARY,  test::samplePath("probes/interior.exr").string(),
                 "--size",       std::to_string(kW) + "x" + std::to_string(kH),
                 "--frames",     "100000",
                 "--screenshot", (dir_ / "final.png").string()};
    spec.display = x_->display();
    spec.cwd = dir_;  // F12 screenshots land here
    spec.out = dir_ / "relume.out";
    spec.err = dir_ / "relume.err";
    relume = std::make_unique<Child>(spec);
    if (!relume->started()) return "";
    const std::string found =
        xdotool({"search", "--sync", "--onlyvisible", "--name", "Relume"}, 60s);
    if (found.empty()) return "";
    const std::string window = found.substr(0, found.find('\n'));
    if (!waitUntil([&] { return log().find("relume: loaded") != std::string::npos; }, 60s)) {
      ADD_FAILURE() << "the sample probe did not load: " << readFile(dir_ / "relume.err");
      return "";
    }
    // No window manager: keyboard focus follows the pointer, so keep it over the view.
    xdotool({"mousemove", "--window", window, "540", "360"});
    xdotool({"windowfocus", window});
    // The docked panels settle on their content's heights in the frames after the load (the
    // window keeps drawing until they do): the first screenshot is of the settled layout.
    std::this_thread::sleep_for(1500ms);
    return window;
  }
  std::string log() const { return readFile(dir_ / "relume.out"); }

  fs::path dir_;
  std::unique_ptr<test::XSession> x_;  // the X server, killed last (declared first)
};

TEST_F(WindowSmoke, DragUndoZoomRedoWithRealInput) {
  std::unique_ptr<Child> relume_process;
  const std::string window = startRelume(relume_process);
  ASSERT_FALSE(window.empty()) << readFile(dir_ / "relume.err");
  Child& relume = *relume_process;

  const std::optional<Screen> before = screenshot(0);
  ASSERT_TRUE(before.has_value());
  ASSERT_EQ(before->width, kW);
  ASSERT_EQ(before->height, kH);

  // A real drag, 200 px to the right in 10 steps, outside the panels.
  std::vector<std::string> drag = {"mousemove", "--window",  window, "540",   "360", "sleep",
                                   "0.2",       "mousedown", "1",    "sleep", "0.1"};
  for (int x = 560; x <= 740; x += 20) {
    drag.insert(drag.end(),
                {"mousemove", "--window", window, std::to_string(x), "360", "sleep", "0.03"});
  }
  drag.insert(drag.end(), {"sleep", "0.1", "mouseup", "1", "sleep", "0.2"});
  xdotool(drag);
  const std::optional<Screen> dragged = screenshot(1);
  ASSERT_TRUE(dragged.has_value());

  // Grab the picture: the patch that was under the cursor at x = 540 is now under x = 740.
  constexpr int kHalf = 24;
  double best = 1e30;
  int best_dx = 0, best_dy = 0;
  for (int dy = -10; dy <= 10; ++dy) {
    for (int dx = 140; dx <= 260; ++dx) {
      const double d = patchDifference(*before, *dragged, 540, 360, kHalf, dx, dy);
      if (d < best) best = d, best_dx = dx, best_dy = dy;
    }
  }
  const double unmoved = patchDifference(*before, *dragged, 540, 360, kHalf, 0, 0);
  std::cout << "drag: best patch shift (" << best_dx << ", " << best_dy << ") px, mean |diff| "
            << best << " levels there, " << unmoved << " unshifted\n";
  EXPECT_NEAR(best_dx, 200, 3) << "the view did not turn with the drag";
  EXPECT_NEAR(best_dy, 0, 3);
  EXPECT_LT(best, 8.0);
  EXPECT_GT(unmoved, 2.0 * best + 4.0) << "the patch was not textured enough to see the turn";

  // Undo: the view is back. Menu bar (Undo/Redo enabled) and status bar (messages, frame time)
  // differ by design, so compare the rows between them.
  const int top = 24, bottom = kH - 30;
  xdotool({"key", "ctrl+z"});
  const std::optional<Screen> undone = screenshot(2);
  ASSERT_TRUE(undone.has_value());
  const Difference undo_diff = compareRows(*before, *undone, top, bottom, 2.0f);
  std::cout << "undo: " << undo_diff << "\n";
  EXPECT_LT(undo_diff.changed_fraction, 0.001);
  EXPECT_LT(undo_diff.mean_abs, 0.2);
  EXPECT_GT(compareRows(*before, *dragged, top, bottom, 2.0f).changed_fraction, 0.3);

  // Three wheel steps up zoom in about the centre: fov 70 -> 70 * 0.9^3 degrees.
  xdotool({"mousemove", "--window", window, "640", "360", "sleep", "0.1", "click", "--repeat", "3",
           "--delay", "60", "4", "sleep", "0.2"});
  const std::optional<Screen> zoomed = screenshot(3);
  ASSERT_TRUE(zoomed.has_value());
  const double fov0 = 70.0 * M_PI / 180.0, fov1 = fov0 * 0.729;
  const float scale = static_cast<float>(std::tan(fov0 / 2) / std::tan(fov1 / 2));
  const double at_scale = zoomDifference(*before, *zoomed, scale, 120);
  const double at_one = zoomDifference(*before, *zoomed, 1.0f, 120);
  const double too_little = zoomDifference(*before, *zoomed, 1.25f, 120);
  const double too_much = zoomDifference(*before, *zoomed, 1.7f, 120);
  std::cout << "zoom: mean |diff| " << at_scale << " at the expected scale " << scale << ", "
            << at_one << " at 1, " << too_little << " at 1.25, " << too_much << " at 1.7\n";
  EXPECT_LT(at_scale, 4.0);
  EXPECT_LT(at_scale, 0.5 * at_one);
  EXPECT_LT(at_scale, too_little);
  EXPECT_LT(at_scale, too_much);

  // Undo the zoom (the three steps were one gesture), then redo it.
  xdotool({"key", "ctrl+z"});
  const std::optional<Screen> unzoomed = screenshot(4);
  ASSERT_TRUE(unzoomed.has_value());
  EXPECT_LT(compareRows(*before, *unzoomed, top, bottom, 2.0f).changed_fraction, 0.001);
  xdotool({"key", "ctrl+shift+z"});
  const std::optional<Screen> redone = screenshot(5);
  ASSERT_TRUE(redone.has_value());
  EXPECT_LT(compareRows(*zoomed, *redone, top, bottom, 2.0f).changed_fraction, 0.001);

  // Back to the default view, then nine Left presses (45 degrees) towards the room, and quit
  // with Ctrl+Q; the exit screenshot is the last frame.
  xdotool({"key", "ctrl+z", "sleep", "0.2"});
  const std::optional<Screen> reset = screenshot(6);
  ASSERT_TRUE(reset.has_value());
  EXPECT_LT(compareRows(*before, *reset, top, bottom, 2.0f).changed_fraction, 0.001);
  xdotool({"key", "--repeat", "9", "--delay", "40", "Left", "sleep", "0.3", "key", "ctrl+q"});
  const std::optional<int> rc = relume.wait(30s);
  ASSERT_TRUE(rc.has_value()) << "relume did not quit on Ctrl+Q";
  const std::string out = readFile(dir_ / "relume.out"), err = readFile(dir_ / "relume.err");
  EXPECT_EQ(*rc, 0) << err;
  EXPECT_EQ(err.find("GL error"), std::string::npos) << err;
  if (const size_t t = out.find("relume: frame time"); t != std::string::npos) {
    std::cout << out.substr(t, out.find('\n', t) - t) << "\n";
  }
  const std::optional<Screen> final_shot = readScreen(dir_ / "final.png");
  ASSERT_TRUE(final_shot.has_value());
  EXPECT_GT(compareRows(*before, *final_shot, top, bottom, 2.0f).changed_fraction, 0.3)
      << "the arrow keys did not turn the view";

  // The documentation's picture is refreshed on request only, so a test run never dirties the
  // source tree: RELUME_UPDATE_DOCS=1 ctest -R WindowSmoke.
  if (const char* update = std::getenv("RELUME_UPDATE_DOCS");
      update && std::string(update) == "1") {
    const fs::path images = test::samplePath("").parent_path().parent_path() / "docs" / "images";
    std::error_code ec;
    fs::create_directories(images, ec);
    fs::copy_file(dir_ / "final.png", images / "viewer.png", fs::copy_options::overwrite_existing,
                  ec);
    EXPECT_FALSE(ec) << "copying the screenshot to " << images << ": " << ec.message();
  }
}

// The panels through real clicks and typing: the sharpened display copy (and its undo), a
// file that does not exist (a message, no crash), and "Save view as" writing linear HDR.
TEST_F(WindowSmoke, PanelsWithRealInput) {
  std::unique_ptr<Child> relume_process;
  const std::string window = startRelume(relume_process);
  ASSERT_FALSE(window.empty()) << readFile(dir_ / "relume.err");
  Child& relume = *relume_process;
  const int top = 24, bottom = kH - 30;
  const std::optional<Screen> before = screenshot(0);
  ASSERT_TRUE(before.has_value());

  // The "sharpened display copy" checkbox of the View panel (top right, fixed layout: below
  // the exposure, its automatic value, the curve, the field of view and the yaw/pitch line).
  // Then a click in the view (no movement: no camera change) takes the focus off the panel.
  xdotool({"mousemove", "--window", window,  "988", "176",       "sleep",    "0.2",
           "click",     "1",        "sleep", "0.3", "mousemove", "--window", window,
           "640",       "400",      "sleep", "0.2", "click",     "1"});
  // The copy is computed in the background: look again until it is on screen.
  std::optional<Screen> sharpened;
  int index = 1;
  for (; index < 12; ++index) {
    sharpened = screenshot(index);
    ASSERT_TRUE(sharpened.has_value());
    // Rows of the view below the panels, where only the picture can change.
    if (compareRows(*before, *sharpened, 600, bottom, 2.0f).changed_fraction > 0.02) break;
    std::this_thread::sleep_for(300ms);
  }
  const Difference sharp_diff = compareRows(*before, *sharpened, 600, bottom, 2.0f);
  std::cout << "sharpen: " << sharp_diff << "\n";
  EXPECT_GT(sharp_diff.changed_fraction, 0.02) << "the sharpened copy never appeared";
  xdotool({"key", "ctrl+z"});
  const std::optional<Screen> unsharpened = screenshot(++index);
  ASSERT_TRUE(unsharpened.has_value());
  EXPECT_LT(compareRows(*before, *unsharpened, top, bottom, 2.0f).changed_fraction, 0.001);

  // Ctrl+O focuses the path field; a missing file gives a message naming it, and the viewer
  // keeps showing the probe it had.
  xdotool({"key", "ctrl+o", "sleep", "0.3", "key", "ctrl+a", "type", "--delay", "20",
           "/no/such/probe.exr"});
  xdotool({"key", "Return", "sleep", "0.3", "mousemove", "--window", window, "640", "400"});
  EXPECT_TRUE(waitUntil(
      [&] { return readFile(dir_ / "relume.err").find("/no/such/probe.exr") != std::string::npos; },
      20s))
      << readFile(dir_ / "relume.err");

  // Ctrl+S opens "Save as" (the current view by default) with its path field focused; Enter saves.
  const fs::path saved = dir_ / "view.exr";
  xdotool(
      {"key", "ctrl+s", "sleep", "0.3", "key", "ctrl+a", "type", "--delay", "20", saved.string()});
  xdotool({"key", "Return"});
  ASSERT_TRUE(waitUntil([&] { return fs::exists(saved); }, 20s)) << readFile(dir_ / "relume.err");
  Expected<LoadedImage> view = readImage(saved);
  ASSERT_TRUE(view.ok()) << view.error().message;
  EXPECT_EQ(view->image.width, kW);
  EXPECT_EQ(view->image.height, kH);
  const ImageStats stats = computeStats(view->image);
  std::cout << "saved view: max luminance " << stats.max_luminance << ", "
            << stats.dynamic_range_stops << " stops\n";
  EXPECT_GT(stats.max_luminance, 1.5f) << "the EXR should hold linear HDR, not display values";

  xdotool({"mousemove", "--window", window, "640", "400", "key", "ctrl+q"});
  const std::optional<int> rc = relume.wait(30s);
  ASSERT_TRUE(rc.has_value()) << "relume did not quit on Ctrl+Q";
  const std::string err = readFile(dir_ / "relume.err");
  EXPECT_EQ(*rc, 0) << err;
  EXPECT_EQ(err.find("GL error"), std::string::npos) << err;
}

}  // namespace
}  // namespace relume
