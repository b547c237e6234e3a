// Render mode end to end, in the real window under Xvfb with real X input (xdotool): the small
// room of support/window_room.h (an imported OBJ and its ray-cast probe) opened as a project and
// estimated; the toolbar's Render button opens the Render panel and builds the render scene; the
// library's Sphere armed and dropped on the floor with a click; the sphere dragged along the
// floor, turned with Q and by its ring's knob, scaled with ] and by its square handle; undo and
// redo; the bundled armchair
// read in the background and dropped; B shows the photograph alone and back; Ctrl+S saves; the
// project reopened restores both objects. Screenshots go to the test
// output (and docs/images/render-mode.png with RELUME_UPDATE_DOCS=1).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <thread>

#include "reconstruct/io/hdr_io.h"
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

constexpr int kW = 1280, kH = 720;
const glm::ivec2 kViewPointer(700, 200);  // over the photograph, clear of the objects and panels

class RenderE2E : public test::WindowTest {
 protected:
  // The toolbar's Estimate button, then the Render button; true when the scene is ready.
  bool estimateAndRender(const std::string& window, int times) {
    if (!waitLog("menu: Estimate button at")) return false;
    click(window, *anchor("menu: Estimate button"));
    if (!waitCount("estimate: done: ", times, 300s)) return false;
    if (!waitLog("menu: Render button at")) return false;
    click(window, *anchor("menu: Render button"));
    return waitCount("render: scene ready (", times, 120s);
  }
  // A drag that starts on an object or a handle: the pointer rests there until a frame has seen
  // it, so that the frame before the press knows the left button is render mode's, not the
  // view's.
  void dragObject(const std::string& window, glm::ivec2 from, glm::ivec2 to) {
    x_->xdotool({"mousemove", "--window", window, std::to_string(from.x), std::to_string(from.y),
                 "sleep", "0.4"});
    // A frame (up to seconds under the sanitizers) has seen the pointer on the object.
    EXPECT_TRUE(test::waitUntil(
        [&] {
          const std::string out = log();
          const size_t last = out.rfind("render: pointer ");
          return last != std::string::npos && out.compare(last, 19, "render: pointer on ") == 0;
        },
        60s))
        << "the pointer at " << from.x << "," << from.y << " is not on an object or handle:\n"
        << log();
    drag(window, from, to);
  }
};

TEST_F(RenderE2E, DropMoveTurnUndoRedoSaveAndReopen) {
  test::writeRoom(dir_ / "room.obj");
  ASSERT_TRUE(writeExr(dir_ / "probe.exr", test::renderProbe(1024, 512)).ok());
  Project project = test::importedRoomProject(dir_ / "probe.exr", dir_ / "room.obj", test::kCentre);
  project.radiometry.patch_area_m2 = 0.2;
  project.radiometry.min_patch_area_m2 = 0.05;
  project.radiometry.rays_per_patch = 64;
  project.radiometry.max_iterations = 10;
  project.radiometry.volume_resolution = 4;
  project.radiometry.volume_rays = 64;
  // Looking towards the window (+Y) and down at the floor in front of the probe.
  project.view.camera.pitch_deg = -35.0f;
  const fs::path saved = dir_ / "room.relume.json";
  ASSERT_TRUE(saveProject(project, saved).ok());
  std::unique_ptr<Child> relume;
  const std::vector<std::string> args = {"--project", saved.string(), "--frames", "100000"};
  std::string window = start(relume, args, "render", {kW, kH}, {640, 400});
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded " + (dir_ / "probe.exr").string()));
  // Render before the estimate: the panel says what to do first.
  ASSERT_TRUE(waitLog("menu: Render button at"));
  click(window, *anchor("menu: Render button"));
  ASSERT_TRUE(waitLog("render: estimate the room first"));
  ASSERT_TRUE(estimateAndRender(window, 1));
  ASSERT_NO_FATAL_FAILURE(closePanel(window, "Estimate"));

  // The library's Sphere, then a click on the floor below the view's centre.
  ASSERT_TRUE(waitLog("Sphere button at"));
  click(window, *anchor("Sphere button"));
  ASSERT_TRUE(waitLog("render: armed sphere"));
  x_->xdotool({"mousemove", "--window", window, "560", "470", "sleep", "0.4"});
  click(window, {560, 470});
  ASSERT_TRUE(waitLog("render: dropped 'sphere 1' at "));
  std::smatch at;
  std::string out = log();
  ASSERT_TRUE(std::regex_search(out, at,
                                std::regex("dropped 'sphere 1' at (-?[0-9.]+),(-?[0-9.]+),"
                                           "(-?[0-9.]+)")));
  const glm::dvec3 dropped(std::stod(at[1]), std::stod(at[2]), std::stod(at[3]));
  EXPECT_NEAR(dropped.z, 0.0, 1e-6) << "on the floor";
  EXPECT_GT(dropped.y, test::kCentre.y) << "in front of the probe";
  screenshot(window, "render-dropped.png", false, kViewPointer);

  // Drag it 120 pixels to the left along the floor (its ring stays clear of the panels).
  ASSERT_TRUE(waitLog("render: selected object at"));
  const glm::ivec2 centre = *anchor("render: selected object");
  dragObject(window, centre + glm::ivec2(0, -10), centre + glm::ivec2(-120, -10));
  ASSERT_TRUE(waitLog("render: moved 'sphere 1' to "));
  out = log();
  ASSERT_TRUE(std::regex_search(out, at,
                                std::regex("moved 'sphere 1' to (-?[0-9.]+),(-?[0-9.]+),"
                                           "(-?[0-9.]+)")));
  const glm::dvec3 moved(std::stod(at[1]), std::stod(at[2]), std::stod(at[3]));
  EXPECT_LT(moved.x, dropped.x - 0.1) << "to the left (-X, looking along +Y)";
  EXPECT_NEAR(moved.z, 0.0, 1e-6) << "still on the floor";

  // Turn: Q (15 degrees), then the ring's knob a quarter round.
  x_->xdotool({"mousemove", "--window", window, "700", "200", "sleep", "0.3"});
  keys({"q"});
  ASSERT_TRUE(waitLog("render: turned 'sphere 1' to 15.0 deg"));
  // The knob turned with it: its position printed after the turn (a count of the lines would
  // take a late line of the move's, under the sanitizers).
  ASSERT_TRUE(waitUntil(
      [&] {
        const std::string now = log();
        const size_t turned = now.rfind("render: turned 'sphere 1' to 15.0 deg");
        const size_t knob_line = now.rfind("render: turn handle at");
        return knob_line != std::string::npos && knob_line > turned;
      },
      60s))
      << log();
  const glm::ivec2 knob = *anchor("render: turn handle");
  const glm::ivec2 object = *anchor("render: selected object");
  dragObject(window, knob, object + glm::ivec2(0, 40));
  ASSERT_TRUE(waitCount("render: turned 'sphere 1' to ", 2));

  // Undo the knob's turn, redo it.
  x_->xdotool({"mousemove", "--window", window, "700", "200", "sleep", "0.3"});
  keys({"ctrl+z"});
  ASSERT_TRUE(waitLog("relume: undo ("));
  keys({"ctrl+shift+z"});
  ASSERT_TRUE(waitLog("relume: redo ("));
  keys({"ctrl+z"});  // back to 15 degrees
  ASSERT_TRUE(waitCount("relume: undo (", 2));

  // ] scales the selected sphere by 10 %.
  keys({"bracketright"});
  ASSERT_TRUE(waitLog("render: scaled 'sphere 1' to 1.100"));
  // Its square handle dragged outwards scales it further; undo goes back to 1.1.
  ASSERT_TRUE(waitLog("render: scale handle at"));
  const glm::ivec2 square = *anchor("render: scale handle");
  const glm::ivec2 middle = *anchor("render: selected object");
  const glm::ivec2 outwards = square + (square - middle) / 2;
  dragObject(window, square, outwards);
  ASSERT_TRUE(waitCount("render: scaled 'sphere 1' to ", 2));
  out = log();
  out = out.substr(out.rfind("render: scaled 'sphere 1' to "));
  ASSERT_TRUE(std::regex_search(out, at, std::regex("scaled 'sphere 1' to ([0-9.]+)")));
  EXPECT_GT(std::stod(at[1]), 1.2) << "dragged half its distance again outwards";
  x_->xdotool({"mousemove", "--window", window, "700", "200", "sleep", "0.3"});
  keys({"ctrl+z"});
  ASSERT_TRUE(waitCount("relume: undo (", 3));

  // A piece of the bundled furniture: read in the background (centimetres, Y up), then dropped
  // on the floor further away, to the right.
  ASSERT_TRUE(waitLog("armchair2 button at"));
  click(window, *anchor("armchair2 button"));
  ASSERT_TRUE(waitLog("render: armed armchair2"));
  ASSERT_TRUE(waitLog("render: loaded armchair2.obj (", 120s));
  x_->xdotool({"mousemove", "--window", window, "760", "400", "sleep", "0.4"});
  click(window, {760, 400});
  ASSERT_TRUE(waitLog("render: dropped 'armchair2 1' at "));
  x_->xdotool({"mousemove", "--window", window, "700", "200", "sleep", "0.3"});

  // Before and after.
  keys({"b"});
  ASSERT_TRUE(waitLog("render: before (the photograph alone)"));
  screenshot(window, "render-before.png", false, kViewPointer);
  keys({"b"});
  ASSERT_TRUE(waitLog("render: after (with the objects)"));
  screenshot(window, "render-mode.png", /*docs=*/true, kViewPointer);

  // The shadows at full resolution (the default is automatic): render mode logs the shading it
  // draws with, and the project keeps it.
  ASSERT_TRUE(waitLog("render: accurate, every important light, shadows at automatic"));
  const glm::ivec2 full = *anchor("full shadows button");
  ASSERT_LT(full.y, kH) << "the control is below the window";
  click(window, full);
  ASSERT_TRUE(waitLog("render: accurate, every important light, shadows at full resolution"));
  x_->xdotool({"mousemove", "--window", window, "700", "200", "sleep", "0.3"});

  keys({"ctrl+s"});
  ASSERT_TRUE(waitLog("saved project " + saved.string() + " (0 lines, 0 primitives, 2 objects)"));
  ASSERT_NO_FATAL_FAILURE(quit(relume));
  EXPECT_EQ(readFile(err_).find("GL error"), std::string::npos) << readFile(err_);

  Expected<Project> reopened = loadProject(saved);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  ASSERT_EQ(reopened->augmentation.objects.size(), 2u);
  const PlacedObject& o = reopened->augmentation.objects[0];
  EXPECT_EQ(o.name, "sphere 1");
  EXPECT_EQ(o.source.kind, ObjectSource::Kind::kSphere);
  EXPECT_NEAR(o.position_m.x, moved.x, 2e-3);
  EXPECT_NEAR(o.position_m.y, moved.y, 2e-3);
  EXPECT_NEAR(o.yaw_deg, 15.0, 1e-9);
  EXPECT_NEAR(o.scale, 1.1, 1e-9);
  const PlacedObject& chair = reopened->augmentation.objects[1];
  EXPECT_EQ(chair.name, "armchair2 1");
  EXPECT_EQ(chair.source.kind, ObjectSource::Kind::kFile);
  EXPECT_EQ(chair.source.path.filename(), "armchair2.obj");
  EXPECT_EQ(chair.source.import.metres_per_unit, 0.01);
  EXPECT_NEAR(chair.position_m.z, 0.0, 1e-6);
  EXPECT_EQ(reopened->augmentation.settings.shadow_scale, 1);

  // Reopened in the window: the object is back (drawn once the estimate, from the cache, is).
  window = start(relume, args, "reopened", {kW, kH}, {640, 400});
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("opened project " + saved.string() + " (0 lines, 0 primitives, 2 objects)"));
  ASSERT_TRUE(waitLog("relume: loaded " + (dir_ / "probe.exr").string()));
  ASSERT_TRUE(estimateAndRender(window, 1));
  EXPECT_NE(log().find("(from the cache)"), std::string::npos) << log();
  ASSERT_TRUE(waitLog("first object row at"));
  // The armchair is read in the background (with its shadow proxy: seconds under the
  // sanitizers); its arrival lays the panel out again, so the rows are clicked after it.
  ASSERT_TRUE(waitLog("render: loaded armchair2.obj", 120s));
  screenshot(window, "render-reopened.png", false, kViewPointer);
  // Delete the sphere (selected in the list) with the Delete key; undo brings it back.
  std::this_thread::sleep_for(1s);  // the docked panel has its place
  const int selected = count("Delete object button at");
  click(window, *anchor("first object row"));
  ASSERT_TRUE(waitCount("Delete object button at", selected + 1));
  x_->xdotool({"mousemove", "--window", window, "640", "150", "sleep", "0.3"});
  keys({"Delete"});
  ASSERT_TRUE(waitLog("render: deleted 'sphere 1'"));
  keys({"ctrl+z"});
  ASSERT_TRUE(waitLog("relume: undo ("));
  ASSERT_NO_FATAL_FAILURE(quit(relume));
  EXPECT_EQ(readFile(err_).find("GL error"), std::string::npos) << readFile(err_);
}

}  // namespace
}  // namespace relume
