// The Estimate step end to end, in the real window under Xvfb with real X input (xdotool): a
// project whose room is an imported OBJ (a shell with a window and a box, written here) and
// whose probe is an equirect picture of that room (ray cast here, lit by the window), opened
// with --project; the toolbar's Estimate button clicked (the panel opens, the job runs with
// progress); the overlay's modes stepped with O; a settings edit (a click on the iterations
// slider) makes the result stale, Ctrl+Z makes it current again, Ctrl+Shift+Z stale again; the
// panel's Re-estimate button clicked; Ctrl+S saves the settings into the project. Screenshots go
// to the test output (and docs/images/estimate-*.png with RELUME_UPDATE_DOCS=1), and the
// hotel-room sample is estimated for the docs' reflectance picture.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include <glm/geometric.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/scene/project.h"
#include "support/test_support.h"
#include "support/ui_harness.h"
#include "support/window_room.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Child;
using test::readFile;
using test::waitUntil;
using namespace test;  // the room (support/window_room.h)

constexpr int kW = 1280, kH = 720;

class EstimateE2E : public test::WindowTest {
 protected:
  // Saves `project` as `file` and opens it in the window (with `extra` arguments); the window's
  // id, "" when it did not come up.
  std::string open(std::unique_ptr<Child>& child, const Project& project, const fs::path& file,
                   const std::string& name, const std::vector<std::string>& extra = {}) {
    const Status saved = saveProject(project, file);
    EXPECT_TRUE(saved.ok()) << saved.message();
    if (!saved.ok()) return "";
    std::vector<std::string> args = {"--project", file.string(), "--frames", "100000"};
    args.insert(args.end(), extra.begin(), extra.end());
    return start(child, args, name, {kW, kH}, {900, 400});
  }
  // The toolbar's Estimate button, once drawn; true when the estimate is done without failing.
  bool estimateFromToolbar(const std::string& window, std::chrono::milliseconds timeout) {
    if (!waitLog("menu: Estimate button at")) return false;
    click(window, *anchor("menu: Estimate button"));
    if (!waitLog("estimate: done: ", timeout)) return false;
    EXPECT_EQ(log().find("estimate failed"), std::string::npos) << log();
    return true;
  }
};

TEST_F(EstimateE2E, EstimateAnImportedRoomSwitchOverlaysUndoASettingReestimateAndSave) {
  writeRoom(dir_ / "room.obj");
  ASSERT_TRUE(writeExr(dir_ / "probe.exr", renderProbe(1024, 512)).ok());
  Project project = importedRoomProject(dir_ / "probe.exr", dir_ / "room.obj", kCentre);
  // Small settings: the test is about the window, not the accuracy.
  project.radiometry.patch_area_m2 = 0.2;
  project.radiometry.min_patch_area_m2 = 0.05;
  project.radiometry.rays_per_patch = 64;
  project.radiometry.max_iterations = 10;
  project.radiometry.volume_resolution = 4;
  project.radiometry.volume_rays = 64;
  const fs::path saved = dir_ / "room.relume.json";
  std::unique_ptr<Child> relume;
  const std::string window = open(relume, project, saved, "estimate");
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded " + (dir_ / "probe.exr").string()));
  ASSERT_TRUE(waitLog("menu: Estimate button at"));
  const std::optional<glm::ivec2> toolbar = anchor("menu: Estimate button");
  ASSERT_TRUE(toolbar.has_value());

  // The toolbar's Estimate button: the panel opens and the estimate runs.
  click(window, *toolbar);
  ASSERT_TRUE(waitLog("estimate: started"));
  ASSERT_TRUE(waitLog("estimate: done: "));
  EXPECT_EQ(log().find("estimate failed"), std::string::npos) << log();
  std::smatch done;
  const std::string out = log();
  ASSERT_TRUE(std::regex_search(out, done,
                                std::regex("estimate: done: ([0-9]+) patches .* ([0-9]+) of "
                                           "([0-9]+) materials estimated, ([0-9]+) emitter")))
      << out;
  EXPECT_GT(std::stoi(done[1]), 50);
  EXPECT_EQ(std::stoi(done[3]), 5);  // the OBJ's five materials
  EXPECT_GE(std::stoi(done[2]), 4);  // all but perhaps the window's
  EXPECT_GE(std::stoi(done[4]), 1);  // the window
  // Close the Modelling panel (its title bar's close button; nothing to model in an imported
  // room), widen the view and turn it towards the box and the window.
  ASSERT_NO_FATAL_FAILURE(closePanel(window, "Modelling"));
  x_->xdotool({"mousemove", "--window", window, "1000", "400", "sleep", "0.3"});
  keys({"minus", "minus", "minus", "Left", "Left"});
  std::this_thread::sleep_for(500ms);
  screenshot(window, "estimate-reflectance.png");
  // Selecting the first important light highlights it in the view.
  const std::optional<glm::ivec2> light_row = anchor("first light row");
  ASSERT_TRUE(light_row.has_value()) << log();
  click(window, *light_row);
  screenshot(window, "estimate-lights.png");
  click(window, *light_row);  // and again: deselected

  // O steps the overlay: radiance, visibility, hidden patches, off, reflectance.
  keys({"o"});
  ASSERT_TRUE(waitLog("estimate overlay: radiance"));
  screenshot(window, "estimate-radiance.png");
  keys({"o"});
  ASSERT_TRUE(waitLog("estimate overlay: visibility"));
  screenshot(window, "estimate-visibility.png");
  keys({"o"});
  ASSERT_TRUE(waitLog("estimate overlay: hidden patches"));
  keys({"o", "o"});
  ASSERT_TRUE(waitLog("estimate overlay: reflectance"));

  // A settings edit (the iterations slider's left end: 1 iteration) makes the result stale;
  // undo makes it current again (the settings are exactly those estimated), redo stale again.
  // The settings were folded away when the estimate finished: open them.
  const int settings_shown = count("iterations slider at");
  const std::optional<glm::ivec2> header = anchor("Settings header");
  ASSERT_TRUE(header.has_value()) << log();
  click(window, *header);
  ASSERT_TRUE(waitCount("iterations slider at", settings_shown + 1));
  const std::optional<glm::ivec2> slider = anchor("iterations slider");
  ASSERT_TRUE(slider.has_value()) << log();
  click(window, *slider);
  ASSERT_TRUE(waitLog("estimate: stale"));
  x_->xdotool({"mousemove", "--window", window, "1000", "500", "sleep", "0.3"});
  keys({"ctrl+z"});
  ASSERT_TRUE(waitLog("relume: undo ("));
  ASSERT_TRUE(waitLog("estimate: current"));
  keys({"ctrl+shift+z"});
  ASSERT_TRUE(waitLog("relume: redo ("));
  ASSERT_TRUE(waitCount("estimate: stale", 2));

  // The panel's (Re-)estimate button, with one hole-filling iteration.
  const std::optional<glm::ivec2> button = anchor("Estimate button");
  ASSERT_TRUE(button.has_value()) << log();
  click(window, *button);
  ASSERT_TRUE(waitCount("estimate: started", 2));
  ASSERT_TRUE(waitCount("estimate: done: ", 2));
  EXPECT_NE(log().find("1 hole-filling iterations"), std::string::npos) << log();

  keys({"ctrl+s"});
  ASSERT_TRUE(waitLog("saved project " + saved.string()));
  // Undo back to the first settings: that estimate is read from the project's cache.
  x_->xdotool({"mousemove", "--window", window, "1000", "500", "sleep", "0.3"});
  keys({"ctrl+z"});
  ASSERT_TRUE(waitCount("estimate: stale", 3));
  click(window, *anchor("Estimate button"));
  ASSERT_TRUE(waitCount("estimate: done: ", 3));
  EXPECT_NE(log().find("3 hole-filling iterations (converged"), std::string::npos) << log();
  EXPECT_NE(log().find("(from the cache)"), std::string::npos) << log();
  x_->xdotool({"mousemove", "--window", window, "1000", "500", "sleep", "0.5"});
  ASSERT_NO_FATAL_FAILURE(quit(relume));
  EXPECT_EQ(readFile(err_).find("GL error"), std::string::npos) << readFile(err_);
  const std::string final_log = log();
  std::smatch frame;
  if (std::regex_search(final_log, frame,
                        std::regex("frame time: .*mean ([0-9.]+) ms, median ([0-9.]+)"))) {
    test::reportMeasured("estimate_window_frame_mean_ms", std::stod(frame[1]));
    test::reportMeasured("estimate_window_frame_median_ms", std::stod(frame[2]));
  }
  if (std::regex_search(final_log, frame,
                        std::regex("estimate overlay time: .*mean ([0-9.]+) ms, median "
                                   "([0-9.]+) ms, p95 ([0-9.]+) ms, ([0-9]+) polygons"))) {
    test::reportMeasured("estimate_overlay_mean_ms", std::stod(frame[1]));
    test::reportMeasured("estimate_overlay_p95_ms", std::stod(frame[3]));
    test::reportMeasured("estimate_overlay_polygons", std::stod(frame[4]));
  }

  // The saved project keeps the imported mesh and the edited setting.
  Expected<Project> reopened = loadProject(saved);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  ASSERT_TRUE(reopened->room_mesh.has_value());
  EXPECT_EQ(reopened->room_mesh->path, dir_ / "room.obj");
  EXPECT_NEAR(reopened->room_mesh->probe_centre_m.x, kCentre.x, 1e-9);
  EXPECT_EQ(reopened->radiometry.max_iterations, 1);
  EXPECT_EQ(reopened->radiometry.rays_per_patch, 64);
}

// File > Import room mesh from the Estimate panel, with real input: the file is read by a
// background job (the window keeps drawing), becomes the document's room mesh as one undo step
// and is estimated; undo takes it away again.
TEST_F(EstimateE2E, ImportARoomMeshInTheWindowThenUndoIt) {
  writeRoom(dir_ / "room.obj");
  ASSERT_TRUE(writeExr(dir_ / "probe.exr", renderProbe(512, 256)).ok());
  std::unique_ptr<Child> relume;
  const std::string window = start(relume, {(dir_ / "probe.exr").string(), "--frames", "100000"},
                                   "import", {kW, kH}, {900, 400});
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded " + (dir_ / "probe.exr").string()));
  // Nothing modelled yet: Estimate opens the panel and says why it cannot run.
  ASSERT_TRUE(waitLog("menu: Estimate button at"));
  click(window, *anchor("menu: Estimate button"));
  ASSERT_TRUE(waitLog("estimate failed: "));
  ASSERT_TRUE(waitLog("Import mesh button at"));
  std::this_thread::sleep_for(1s);  // the docked panel has its width and height
  click(window, *anchor("Import mesh button"));
  // The dialog's path field has the focus: type the file, Enter imports it.
  std::this_thread::sleep_for(300ms);
  x_->xdotool({"type", "--delay", "20", (dir_ / "room.obj").string()});
  keys({"Return"});
  ASSERT_TRUE(waitLog("relume: importing room mesh " + (dir_ / "room.obj").string()));
  ASSERT_TRUE(waitLog("relume: imported room mesh " + (dir_ / "room.obj").string()));
  EXPECT_NE(log().find("5 material groups"), std::string::npos) << log();
  // The mesh's edges are drawn: the frame shows them (a screenshot for the docs).
  screenshot(window, "estimate-imported-mesh.png");
  // Undo: the document has no room mesh again (the panel offers the import once more).
  const int import_buttons = count("Import mesh button at");
  x_->xdotool({"mousemove", "--window", window, "1000", "500", "sleep", "0.3"});
  keys({"ctrl+z"});
  ASSERT_TRUE(waitLog("relume: undo ("));
  ASSERT_TRUE(waitCount("Import mesh button at", import_buttons + 1));
  ASSERT_NO_FATAL_FAILURE(quit(relume));
}

// The Blender test room (tests/fixtures/blender/radiometry_room: the mesh Cycles rendered and
// its probe), imported and estimated in the window: the reflectance overlay and the table next
// to the albedos Cycles used, for the docs.
TEST_F(EstimateE2E, BlenderRoomImportedAndEstimated) {
  const fs::path fixture = test::fixturePath("blender/radiometry_room");
  if (!fs::exists(fixture / "probe.exr") || !fs::exists(fixture / "truth.json")) {
    GTEST_SKIP() << "no Blender radiometry room in " << fixture;
  }
  // The probe's position from truth.json ("probes"[0]."position").
  const std::string truth = readFile(fixture / "truth.json");
  std::smatch position;
  ASSERT_TRUE(
      std::regex_search(truth, position,
                        std::regex("\"position\": \\[\\s*(-?[0-9.eE+-]+),\\s*(-?[0-9.eE+-]+),"
                                   "\\s*(-?[0-9.eE+-]+)")))
      << truth.substr(0, 400);
  Project project = importedRoomProject(
      fixture / "probe.exr", fixture / "room.obj",
      glm::dvec3(std::stod(position[1]), std::stod(position[2]), std::stod(position[3])));
  project.radiometry.volume_resolution = 4;  // the volume is not shown in the window
  project.radiometry.volume_rays = 64;
  std::unique_ptr<Child> relume;
  const std::string window = open(relume, project, dir_ / "blender-room.relume.json", "blender");
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded "));
  ASSERT_TRUE(estimateFromToolbar(window, 120s));
  ASSERT_NO_FATAL_FAILURE(closePanel(window, "Modelling"));  // close the Modelling panel
  x_->xdotool({"mousemove", "--window", window, "1000", "400", "sleep", "0.3"});
  keys({"minus", "minus", "Up", "Up"});
  std::this_thread::sleep_for(500ms);
  screenshot(window, "estimate-blender-room.png");
  ASSERT_NO_FATAL_FAILURE(quit(relume));
}

// The sample project (modelled from real picks), estimated in the window: the reflectance
// overlay over the real photograph, for the docs.
TEST_F(EstimateE2E, HotelRoomSampleReflectanceOverlay) {
  Expected<Project> sample = loadProject(test::samplePath("projects/hotel-room.relume.json"));
  ASSERT_TRUE(sample.ok()) << sample.error().message;
  // Coarser than the defaults, so the test stays short; the view turned towards the bed.
  Project project = *sample;
  project.radiometry.patch_area_m2 = 0.1;
  project.radiometry.rays_per_patch = 128;
  project.radiometry.volume_resolution = 4;
  project.radiometry.volume_rays = 64;
  std::unique_ptr<Child> relume;
  // Redrawing continuously, so the frame times with and without the overlay can be compared.
  const std::string window =
      open(relume, project, dir_ / "hotel-room.relume.json", "hotel", {"--continuous"});
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded "));
  ASSERT_TRUE(estimateFromToolbar(window, 120s));
  std::smatch done;
  const std::string out = log();
  ASSERT_TRUE(std::regex_search(out, done, std::regex("estimate: done: ([0-9]+) patches")));
  EXPECT_GT(std::stoi(done[1]), 1000);
  ASSERT_NO_FATAL_FAILURE(
      closePanel(window, "Modelling"));  // close the Modelling panel: more of the photograph
  std::this_thread::sleep_for(2s);       // frames with the reflectance overlay
  screenshot(window, "estimate-hotel-room.png");
  keys({"o", "o", "o", "o"});
  ASSERT_TRUE(waitLog("estimate overlay: off"));
  std::this_thread::sleep_for(2s);  // frames without it
  ASSERT_NO_FATAL_FAILURE(quit(relume));
  const std::string final_log = log();
  std::smatch t;
  const std::regex with(
      "with the estimate overlay: ([0-9]+) frames, mean ([0-9.]+) ms, median ([0-9.]+) ms, p95 "
      "([0-9.]+) ms; without: ([0-9]+) frames, mean ([0-9.]+) ms, median ([0-9.]+) ms");
  if (std::regex_search(final_log, t, with)) {
    test::reportMeasured("hotel_frame_with_overlay_median_ms", std::stod(t[3]));
    test::reportMeasured("hotel_frame_with_overlay_p95_ms", std::stod(t[4]));
    test::reportMeasured("hotel_frame_without_overlay_median_ms", std::stod(t[7]));
  }
  if (std::regex_search(final_log, t,
                        std::regex("estimate overlay time: .*median ([0-9.]+) ms, p95 "
                                   "([0-9.]+) ms, ([0-9]+) polygons"))) {
    test::reportMeasured("hotel_overlay_cpu_median_ms", std::stod(t[1]));
    test::reportMeasured("hotel_overlay_cpu_p95_ms", std::stod(t[2]));
  }
}

}  // namespace
}  // namespace relume
