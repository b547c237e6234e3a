// The modelling mode end to end, in the real window under Xvfb with real X input (xdotool):
// on a synthetic room probe whose geometry is known, draw calibration lines on three axes with
// mouse drags (turning the camera with the arrow keys in between), place a box with three
// clicks, save the project through the File menu (and again with Ctrl+S), quit; check the saved
// JSON with loadProject (the lines, the box and its picks against the true directions, and that
// it solves to the true box); reopen it with --project; and a malformed project gives an error
// naming the field, not a crash. The screenshot of the wireframe over the photograph goes to
// the test output (and to docs/images/modelling.png with RELUME_UPDATE_DOCS=1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <thread>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/scene/project.h"
#include "support/test_support.h"
#include "support/ui_harness.h"
#include "ui/view/view_controls.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Child;
using test::readFile;
using test::waitUntil;

constexpr int kW = 1280, kH = 720;
// "Save project as..." in the open File menu (the fourth item; layout of ImGui 1.86 defaults).
constexpr int kSaveAsMenuY = 85;
// The room: x in [-2, 2], y in [-3, 6], z in [0, 2.5]; the probe upright at (0, 0, 1.5); a box
// (a cabinet) on the floor.
constexpr double kProbeHeight = 1.5;
const glm::dvec3 kCentre(0.0, 0.0, kProbeHeight);
const glm::dvec3 kRoomMin(-2.0, -3.0, 0.0), kRoomMax(2.0, 6.0, 2.5);
const glm::dvec3 kBoxMin(-0.6, 3.0, 0.0), kBoxMax(0.4, 4.0, 0.9);

glm::dvec3 dirTo(const glm::dvec3& p) { return glm::normalize(p - kCentre); }

// An equirect HDR picture of the room: a colour per face, dark bands along the edges, the box.
Image syntheticRoom(int width, int height) {
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const glm::dvec3 d = glm::dvec3(latlong::directionFromPixel(x, y, width, height));
      // Room: the nearest exit through the six planes.
      double t = 1e30;
      int axis = 0;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-12) continue;
        const double bound = d[i] > 0 ? kRoomMax[i] : kRoomMin[i];
        const double ti = (bound - kCentre[i]) / d[i];
        if (ti > 0 && ti < t) t = ti, axis = i;
      }
      glm::vec3 colour =
          axis == 2 ? (d.z < 0 ? glm::vec3(0.35f, 0.22f, 0.12f) : glm::vec3(0.9f, 0.9f, 0.88f))
                    : (axis == 0 ? glm::vec3(0.7f, 0.66f, 0.55f) : glm::vec3(0.55f, 0.62f, 0.7f));
      glm::dvec3 p = kCentre + t * d;
      int near_bounds = 0;
      for (int i = 0; i < 3; ++i) {
        near_bounds += std::abs(p[i] - kRoomMin[i]) < 0.02 || std::abs(p[i] - kRoomMax[i]) < 0.02;
      }
      if (near_bounds >= 2) colour *= 0.15f;
      // Box: slab test.
      double t0 = 0.0, t1 = 1e30;
      int entered = -1;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-12) {
          if (kCentre[i] < kBoxMin[i] || kCentre[i] > kBoxMax[i]) t1 = -1;
          continue;
        }
        double a = (kBoxMin[i] - kCentre[i]) / d[i], b = (kBoxMax[i] - kCentre[i]) / d[i];
        if (a > b) std::swap(a, b);
        if (a > t0) t0 = a, entered = i;
        t1 = std::min(t1, b);
      }
      if (t0 <= t1 && entered >= 0 && t0 < t) {
        colour = entered == 2 ? glm::vec3(0.8f, 0.3f, 0.3f) : glm::vec3(0.5f, 0.15f, 0.15f);
        p = kCentre + t0 * d;
        int near_box = 0;
        for (int i = 0; i < 3; ++i) {
          near_box += std::abs(p[i] - kBoxMin[i]) < 0.015 || std::abs(p[i] - kBoxMax[i]) < 0.015;
        }
        if (near_box >= 2) colour *= 0.2f;
      }
      // A window on the far wall as a bright light, so the picture is HDR.
      if (axis == 1 && d.y > 0 && p.x > 0.6 && p.x < 1.6 && p.z > 1.0 && p.z < 2.1 && t0 > t1) {
        colour = glm::vec3(8.0f, 8.0f, 7.5f);
      }
      image.at(x, y) = colour;
    }
  }
  return image;
}

class ModellingE2E : public test::WindowTest {
 protected:
  void SetUp() override {
    wait_timeout_ = 30s;
    WindowTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    probe_ = dir_ / "room.exr";
    ASSERT_TRUE(writeExr(probe_, syntheticRoom(2048, 1024)).ok());
  }

  // Starts relume with `args` (in the output folder) and waits for its window.
  std::string start(std::unique_ptr<Child>& child, const std::vector<std::string>& args,
                    const std::string& name) {
    return WindowTest::start(child, args, name, {kW, kH}, {600, 400});
  }

  // The window pixel (rounded, as the pointer lands on whole pixels) of a world point.
  glm::ivec2 pixel(const ViewCamera& camera, const glm::dvec3& world) {
    glm::vec2 p(-1.0f);
    EXPECT_TRUE(camera.project(glm::vec3(dirTo(world)), kW, kH, &p));
    // Outside the panels: the Open panel is closed; the View and Modelling panels are right.
    EXPECT_TRUE(p.x > 20 && p.x < 830 && p.y > 30 && p.y < 690) << p.x << ", " << p.y;
    return glm::ivec2(std::lround(p.x), std::lround(p.y));
  }

  fs::path probe_;
};

TEST_F(ModellingE2E, DrawLinesPlaceABoxSaveAndReopen) {
  std::unique_ptr<Child> relume;
  const std::string window = start(relume, {probe_.string(), "--frames", "100000"}, "first");
  ASSERT_FALSE(window.empty()) << readFile(err_);
  ASSERT_TRUE(waitLog("relume: loaded"));
  std::this_thread::sleep_for(1s);  // let the first frames with the probe settle
  // Close the Open panel (its title bar's close button) to free the left of the view.
  click(window, {338, 40});

  // Lines: two on X (the far wall's floor and ceiling edges), two on Y (the left wall's), two
  // on Z (the far corners), drawn with the Line tool (L) and the axis keys.
  ViewCamera camera;
  keys({"l", "x"});
  drag(window, pixel(camera, {-1.5, 6, 0}), pixel(camera, {1.5, 6, 0}));
  drag(window, pixel(camera, {-1.5, 6, 2.5}), pixel(camera, {1.2, 6, 2.5}));
  ASSERT_TRUE(waitLog("added line 1 (X)"));
  keys({"y"});
  drag(window, pixel(camera, {-2, 4.0, 0}), pixel(camera, {-2, 5.8, 0}));
  drag(window, pixel(camera, {-2, 4.0, 2.5}), pixel(camera, {-2, 5.8, 2.5}));
  ASSERT_TRUE(waitLog("added line 3 (Y)"));
  keys({"z"});
  drag(window, pixel(camera, {-2, 6, 0.3}), pixel(camera, {-2, 6, 2.2}));
  drag(window, pixel(camera, {2, 6, 0.3}), pixel(camera, {2, 6, 2.2}));
  ASSERT_TRUE(waitLog("added line 5 (Z)"));
  ASSERT_TRUE(waitLog("relume: solved:"));

  // Turn the camera down six key steps (the view turns; the lines stay where they are), then
  // place the box: two base corners on the floor and the height above the nearer corner.
  keys({"Down", "Down", "Down", "Down", "Down", "Down", "b"});
  for (int i = 0; i < 6; ++i) camera = turnCamera(camera, 0.0f, -1.0f);
  click(window, pixel(camera, {kBoxMin.x, kBoxMin.y, 0.0}));
  click(window, pixel(camera, {kBoxMax.x, kBoxMax.y, 0.0}));
  // The base corner nearest the probe is (0.4, 3): corner 3 (u_b, v_a).
  x_->xdotool({"mousemove", "--window", window, "500", "300", "sleep", "0.3"});
  click(window, pixel(camera, {kBoxMax.x, kBoxMin.y, kBoxMax.z}));
  ASSERT_TRUE(waitLog("tool: added box"));
  ASSERT_TRUE(waitLog("solved: 2 primitives"));
  // (the box and the floor it brought, in one step)
  // Undo takes the box away (one step for three clicks), redo brings it back.
  keys({"ctrl+z"});
  ASSERT_TRUE(waitLog("steps to undo, 1 to redo)"));
  ASSERT_TRUE(waitLog("solved: 0 primitives"));
  keys({"ctrl+shift+z"});
  ASSERT_TRUE(waitLog("relume: redo ("));
  EXPECT_NE(log().find("steps to undo, 0 to redo)"), std::string::npos) << log();
  // Two walls from their floor edges (W), then the scale from two floor points 1 m apart (M,
  // the panel's default distance).
  keys({"w"});
  click(window, pixel(camera, {-1.0, 6.0, 0.0}));
  click(window, pixel(camera, {1.0, 6.0, 0.0}));
  click(window, pixel(camera, {-2.0, 3.6, 0.0}));
  click(window, pixel(camera, {-2.0, 5.0, 0.0}));
  ASSERT_TRUE(waitLog("solved: 4 primitives"));
  keys({"m"});
  click(window, pixel(camera, {-0.5, 2.5, 0.0}));
  click(window, pixel(camera, {0.5, 2.5, 0.0}));
  ASSERT_TRUE(waitLog("tool: scale: the two floor points are 1.000 m apart"));
  ASSERT_TRUE(waitLog("probe 1.5"));
  const std::string title = x_->xdotool({"getwindowname", window});
  EXPECT_NE(title.find("untitled (room.exr)*"), std::string::npos) << title;

  // The modelling view with the wireframe over the photograph.
  x_->xdotool({"mousemove", "--window", window, "560", "520", "sleep", "0.5", "key", "F12"});
  const fs::path shot = dir_ / "relume-screenshot-000.png";
  ASSERT_TRUE(waitUntil([&] { return fs::exists(shot); }, 30s)) << readFile(err_);
  fs::copy_file(shot, dir_ / "modelling.png", fs::copy_options::overwrite_existing);
  if (const char* update = std::getenv("RELUME_UPDATE_DOCS");
      update && std::string(update) == "1") {
    const fs::path docs = fs::path(RELUME_SAMPLES).parent_path() / "docs" / "images";
    fs::create_directories(docs);
    fs::copy_file(shot, docs / "modelling.png", fs::copy_options::overwrite_existing);
  }

  // Save through the File menu: "Save project as...", type the path, Enter.
  const fs::path saved = dir_ / "room.relume.json";
  click(window, {20, 10});
  click(window, {80, kSaveAsMenuY});
  x_->xdotool({"sleep", "0.3", "key", "ctrl+a", "type", "--delay", "20", saved.string()});
  x_->xdotool({"key", "Return", "sleep", "0.3"});
  ASSERT_TRUE(waitLog("saved project " + saved.string())) << readFile(err_);
  EXPECT_TRUE(waitUntil(
      [&] {
        return x_->xdotool({"getwindowname", window}) == "Relume - room.relume.json\n";
      },
      10s))
      << x_->xdotool({"getwindowname", window});
  // Then an edit and Ctrl+S saves to the same file (a new line on Z).
  x_->xdotool({"mousemove", "--window", window, "600", "500", "sleep", "0.3"});
  keys({"l", "z"});
  camera = ViewCamera{};
  keys({"Up", "Up", "Up", "Up", "Up", "Up"});
  drag(window, pixel(camera, {2, 6, 0.4}), pixel(camera, {2, 6, 1.9}));
  ASSERT_TRUE(waitLog("added line 6 (Z)"));
  keys({"ctrl+s"});
  ASSERT_TRUE(waitLog("saved project " + saved.string() + " (7 lines"));
  // Unsaved work at quit goes to the autosave: delete the line just drawn (it is selected).
  keys({"Delete"});
  ASSERT_TRUE(waitLog("tool: deleted line 6"));
  // Quitting with unsaved work asks first: Escape goes back to the project, still running.
  keys({"ctrl+q"});
  ASSERT_TRUE(waitLog("unsaved changes: asking before quitting"));
  keys({"Escape"});
  ASSERT_TRUE(waitLog("quit cancelled"));
  EXPECT_FALSE(relume->wait(std::chrono::milliseconds(500)).has_value())
      << "relume quit although the prompt was cancelled";

  // Asked again, a second Ctrl+Q quits without saving.
  ASSERT_NO_FATAL_FAILURE(quit(relume));
  EXPECT_EQ(count("unsaved changes: asking before quitting"), 2);
  const std::string out = log();
  std::smatch frame;
  if (std::regex_search(out, frame,
                        std::regex("frame time: .*mean ([0-9.]+) ms, median ([0-9.]+)"))) {
    test::reportMeasured("modelling_frame_mean_ms", std::stod(frame[1]));
    test::reportMeasured("modelling_frame_median_ms", std::stod(frame[2]));
  }
  EXPECT_EQ(readFile(err_).find("GL error"), std::string::npos) << readFile(err_);
  EXPECT_NE(out.find("autosaved " + autosavePath(saved).string() + " on quit"), std::string::npos)
      << out;
  Expected<Project> autosaved = loadProject(autosavePath(saved));
  ASSERT_TRUE(autosaved.ok()) << autosaved.error().message;
  EXPECT_EQ(autosaved->lines.size(), 6u);

  // The saved project: the lines and the box with sensible picks.
  Expected<Project> project = loadProject(saved);
  ASSERT_TRUE(project.ok()) << project.error().message;
  ASSERT_EQ(project->lines.size(), 7u);
  int per_axis[3] = {0, 0, 0};
  for (const ModelLine& l : project->lines) ++per_axis[static_cast<int>(l.axis)];
  EXPECT_EQ(per_axis[0], 2);
  EXPECT_EQ(per_axis[1], 2);
  EXPECT_EQ(per_axis[2], 3);
  // One pixel of this view is about 0.11 degrees: every pick within 0.3 degrees of the truth.
  auto angleTo = [](const glm::dvec3& a, const glm::dvec3& world) {
    return glm::degrees(
        std::acos(std::clamp(glm::dot(glm::normalize(a), dirTo(world)), -1.0, 1.0)));
  };
  EXPECT_LT(angleTo(project->lines[0].a, {-1.5, 6, 0}), 0.3);
  EXPECT_LT(angleTo(project->lines[5].b, {2, 6, 2.2}), 0.3);
  ASSERT_EQ(project->primitives.size(), 4u);
  const Primitive& box = project->primitives[1];
  EXPECT_EQ(project->primitives[0].kind, PrimitiveKind::kFloor) << "the box brought the floor";
  EXPECT_EQ(box.kind, PrimitiveKind::kBox);
  EXPECT_EQ(box.support.kind, SupportRef::Kind::kFloor);
  ASSERT_EQ(box.picks.size(), 3u);
  EXPECT_LT(angleTo(box.picks[0].dir, {kBoxMin.x, kBoxMin.y, 0.0}), 0.3);
  EXPECT_LT(angleTo(box.picks[1].dir, {kBoxMax.x, kBoxMax.y, 0.0}), 0.3);
  EXPECT_EQ(box.picks[2].role, PickRole::kTop);
  EXPECT_EQ(box.picks[2].corner, 3);
  EXPECT_LT(angleTo(box.picks[2].dir, {kBoxMax.x, kBoxMin.y, kBoxMax.z}), 0.3);
  EXPECT_EQ(project->primitives[2].kind, PrimitiveKind::kWall);
  EXPECT_EQ(project->primitives[2].wall_axis, Axis::kY);
  EXPECT_EQ(project->primitives[3].wall_axis, Axis::kX);
  ASSERT_TRUE(project->scale.has_value());
  EXPECT_EQ(project->scale->kind, ScaleKind::kTwoPoints);
  // Solved as saved, the room comes out its true size (within 3 cm).
  Expected<RoomSolution> solved = solveRoom(project->roomInputs());
  ASSERT_TRUE(solved.ok()) << solved.error().message;
  ASSERT_EQ(solved->primitives.size(), 4u);
  const glm::dvec3 size = solved->primitives[1].max - solved->primitives[1].min;
  std::cout << "box " << size.x << " x " << size.y << " x " << size.z << " m, probe "
            << solved->probe_height.metres
            << " m, walls at y = " << solved->primitives[2].offset.metres
            << ", x = " << solved->primitives[3].offset.metres << ", tilt "
            << solved->calibration.tilt_deg << " deg\n";
  EXPECT_NEAR(solved->probe_height.metres, kProbeHeight, 0.03);
  EXPECT_NEAR(size.x, 1.0, 0.03);
  EXPECT_NEAR(size.y, 1.0, 0.03);
  EXPECT_NEAR(size.z, 0.9, 0.03);
  EXPECT_NEAR(solved->primitives[2].offset.metres, kRoomMax.y, 0.06);
  EXPECT_NEAR(solved->primitives[3].offset.metres, kRoomMin.x, 0.06);
  EXPECT_LT(solved->calibration.tilt_deg, 0.3);

  // Reopen it: the project, its probe (with the project's mapping) and its model.
  std::unique_ptr<Child> again;
  const std::string window2 =
      start(again, {"--project", saved.string(), "--frames", "100000"}, "second");
  ASSERT_FALSE(window2.empty()) << readFile(err_);
  // The newer autosave is used, and said so.
  EXPECT_TRUE(waitLog("opened project " + saved.string() + " (6 lines, 4 primitives)"));
  EXPECT_TRUE(waitLog("project: restored the newer autosave"));
  EXPECT_TRUE(waitLog("relume: loaded " + probe_.string()));
  EXPECT_TRUE(waitLog("solved: 4 primitives"));
  // The view it was saved with (pitched up again to draw the last line), the wireframe on it.
  x_->xdotool({"mousemove", "--window", window2, "560", "520", "sleep", "0.5", "key", "F12"});
  EXPECT_TRUE(waitUntil([&] { return fs::exists(dir_ / "relume-screenshot-001.png"); }, 30s));
  x_->xdotool({"mousemove", "--window", window2, "600", "400", "sleep", "0.3"});
  // Opening another image inside the project asks before it replaces the project's probe;
  // Escape keeps it.
  const std::string other = test::samplePath("probes/interior.exr").string();
  x_->xdotool({"key", "ctrl+o", "sleep", "0.3", "key", "ctrl+a", "type", "--delay", "20", other});
  x_->xdotool({"key", "Return"});
  EXPECT_TRUE(waitLog("asking before replacing the project's probe"));
  x_->xdotool({"sleep", "0.3", "key", "Escape"});
  EXPECT_TRUE(waitLog("kept the project's probe"));
  EXPECT_EQ(count("relume: loaded " + other), 0) << "the probe was replaced without asking";
  x_->xdotool({"mousemove", "--window", window2, "600", "400", "sleep", "0.3"});
  ASSERT_NO_FATAL_FAILURE(quit(again));
}

TEST_F(ModellingE2E, MalformedProjectIsAnErrorNotACrash) {
  const fs::path bad = dir_ / "bad.relume.json";
  // A valid project with one field broken: line 0's axis.
  Project project;
  project.probe.path = probe_;
  project.lines.push_back({0, Axis::kX, {0.0, 1.0, 0.0}, {0.6, 0.8, 0.0}});
  ASSERT_TRUE(saveProject(project, bad).ok());
  std::string text = test::readBytes(bad);
  const size_t at = text.find("\"X\"");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 3, "\"Q\"");
  test::writeBytes(bad, text);
  std::unique_ptr<Child> relume;
  const std::string window = start(relume, {"--project", bad.string(), probe_.string()}, "bad");
  ASSERT_FALSE(window.empty()) << readFile(err_);
  // The probe given beside it still opens (loading runs in the background: wait for it, a fixed
  // frame count races the load on a fast machine).
  EXPECT_TRUE(waitLog("relume: loaded " + probe_.string()));
  x_->xdotool({"mousemove", "--window", window, "600", "400", "sleep", "0.3"});
  ASSERT_NO_FATAL_FAILURE(quit(relume, 60s));
  const std::string err = readFile(err_);
  EXPECT_NE(err.find("bad.relume.json"), std::string::npos) << err;
  EXPECT_NE(err.find("lines[0]"), std::string::npos) << err;
}

}  // namespace
}  // namespace relume
