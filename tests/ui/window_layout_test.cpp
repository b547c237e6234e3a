// The docked layout in the real window (Xvfb, the sample project): at 1024x700 and 1920x1080 the
// panels stay inside the window, between the menu bar and the status bar, stack without
// overlapping, and leave the panorama the larger middle part. Screenshots go to the test output
// (and docs/images/window-WxH.png with RELUME_UPDATE_DOCS=1).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "support/ui_harness.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Child;
using test::Layout;
using test::PanelRect;
using test::readFile;

class WindowLayout : public test::WindowTest {
 protected:
  WindowLayout() { screen_ = "1920x1200x24"; }

  // F12 where the pointer is; the screenshot is copied to `name` in the test output (and to
  // docs/images with RELUME_UPDATE_DOCS=1).
  void shoot(const std::string& name) {
    const int shots = count("saved screenshot ");
    x_->xdotool({"key", "F12"});
    ASSERT_TRUE(waitCount("saved screenshot ", shots + 1));
    const std::string out = log();
    std::string path;
    const std::regex saved("saved screenshot ([^\n]*\\.png)\n");
    for (auto it = std::sregex_iterator(out.begin(), out.end(), saved);
         it != std::sregex_iterator(); ++it) {
      path = (*it)[1];
    }
    ASSERT_FALSE(path.empty()) << out;
    fs::copy_file(path, dir_ / name, fs::copy_options::overwrite_existing);
    const char* update = std::getenv("RELUME_UPDATE_DOCS");
    if (update && std::string(update) == "1") {
      const fs::path docs = fs::path(RELUME_SAMPLES).parent_path() / "docs" / "images";
      fs::copy_file(path, docs / name, fs::copy_options::overwrite_existing);
    }
  }
};

TEST_F(WindowLayout, PanelsDockedAt1024x700And1920x1080) {
  const fs::path project = test::samplePath("projects/hotel-room.relume.json");
  for (const glm::ivec2 size : {glm::ivec2(1024, 700), glm::ivec2(1920, 1080)}) {
    SCOPED_TRACE(std::to_string(size.x) + "x" + std::to_string(size.y));
    const std::string name = "window-" + std::to_string(size.x) + "x" + std::to_string(size.y);
    std::unique_ptr<Child> relume;
    const std::string window = start(relume, {"--project", project.string(), "--frames", "100000"},
                                     name, size, {size.x / 2, size.y / 2});
    ASSERT_FALSE(window.empty()) << readFile(err_);
    ASSERT_TRUE(waitLog("relume: loaded "));
    std::this_thread::sleep_for(1s);  // the status bar's message has settled
    x_->xdotool({"mousemove", "--window", window, std::to_string(size.x / 2),
                 std::to_string(size.y / 2), "sleep", "0.3"});
    std::this_thread::sleep_for(500ms);
    const std::optional<Layout> layout = test::lastLayout(log());
    ASSERT_TRUE(layout.has_value()) << log();
    EXPECT_EQ(layout->width, size.x);
    EXPECT_EQ(layout->height, size.y);
    EXPECT_LT(layout->status_top, size.y);
    EXPECT_GT(layout->status_top, size.y - 120);  // two or three lines of status bar
    for (const char* panel : {"View", "Modelling", "Open probe"}) {
      EXPECT_NE(layout->find(panel), nullptr) << panel << " not placed: " << log();
    }
    // Inside the window, under the menu bar, above the status bar.
    int left_edge = 0, right_edge = size.x;
    for (const PanelRect& p : layout->panels) {
      SCOPED_TRACE(p.name);
      EXPECT_GE(p.x, 0);
      EXPECT_LE(p.x + p.w, size.x);
      EXPECT_GE(p.y, 15);
      EXPECT_LE(p.y + p.h, layout->status_top);
      EXPECT_GT(p.h, 20);
      if (p.x < size.x / 2) {
        left_edge = std::max(left_edge, p.x + p.w);
      } else {
        right_edge = std::min(right_edge, p.x);
      }
    }
    // No two panels overlap.
    for (size_t i = 0; i < layout->panels.size(); ++i) {
      for (size_t j = i + 1; j < layout->panels.size(); ++j) {
        const PanelRect& a = layout->panels[i];
        const PanelRect& b = layout->panels[j];
        const bool apart =
            a.x + a.w <= b.x || b.x + b.w <= a.x || a.y + a.h <= b.y || b.y + b.h <= a.y;
        EXPECT_TRUE(apart) << a.name << " overlaps " << b.name;
      }
    }
    // The panorama between the columns is the larger part of the window.
    EXPECT_GE(right_edge - left_edge, size.x / 2) << log();

    ASSERT_NO_FATAL_FAILURE(shoot(name + ".png"));
    ASSERT_NO_FATAL_FAILURE(quit(relume));
  }
}

// A first run: F1 opens the help on its first steps (a screenshot for the docs: help.png).
TEST_F(WindowLayout, F1OpensTheHelp) {
  std::unique_ptr<Child> relume;
  const std::string window =
      start(relume, {test::samplePath("probes/interior.exr").string(), "--frames", "100000"},
            "help", {1280, 720}, {640, 360});
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded "));
  keys({"F1"});
  ASSERT_TRUE(waitLog("relume: help: Getting started"));
  std::this_thread::sleep_for(500ms);
  ASSERT_NO_FATAL_FAILURE(shoot("help.png"));
  ASSERT_NO_FATAL_FAILURE(quit(relume));
}

}  // namespace
}  // namespace relume
