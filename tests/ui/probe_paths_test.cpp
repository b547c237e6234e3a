// One probe source, one map (issue 10, item 1): the same file and options give the same lat-long
// map, bit for bit, whether the window opens it (ProbeDisplay's background load), `relume
// convert` writes it, or a project's radiometry reads it (loadProjectMap).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/probe_source.h"
#include "reconstruct/scene/project_room.h"
#include "support/probe_fixtures.h"
#include "support/run_cli.h"
#include "support/test_support.h"
#include "ui/view/probe_display.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// The map the window shows for `source`: the viewer's background load, as the window runs it.
Expected<EnvironmentMap> windowMap(const ProbeSource& source) {
  ProbeDisplay display;
  display.requestLoad(source, ProbeDisplay::Intent::kOpen);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < end) {
    if (std::optional<ProbeDisplay::Finished> done = display.poll()) {
      if (!done->probe) return Error{done->error};
      return done->probe->map;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return Error{"the window's load did not finish in 120 s"};
}

// The map `relume convert IN OUT.exr ARGS...` writes (float RGB, confidence as alpha).
Expected<Image> commandLineMap(const fs::path& input, const std::vector<std::string>& args,
                               const fs::path& dir) {
  const fs::path out = dir / "converted.exr";
  std::vector<std::string> command = {"convert", input.string(), out.string()};
  command.insert(command.end(), args.begin(), args.end());
  const test::RunResult run = test::runBinary(command, dir);
  if (run.code != 0) return Error{"relume convert failed: " + run.err};
  Expected<LoadedImage> read = readImage(out);
  if (!read) return read.error();
  return std::move(read->image);
}

struct Case {
  const char* name;
  ProbeSource source;  // path filled in by the test
  std::vector<std::string> cli_args;
  bool ball = true;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  {
    Case c{"ball, guessed and detected, turned", {}, {"--rotate", "30,0,0"}};
    c.source.yaw_deg = 30.0f;
    out.push_back(c);
  }
  {
    Case c{
        "ball, perspective, circle given",
        {},
        {"--mapping", "mirrorball-perspective", "--circle", "128,128,110", "--camera-fov", "25"}};
    c.source.mapping = ProbeMapping::kMirrorBallPerspective;
    c.source.circle = test::kBallPhotoCircle;
    c.source.camera_fov_y_deg = 25.0f;
    out.push_back(c);
  }
  {
    Case c{"equirect, resized and tilted", {}, {"--width", "512", "--rotate", "0,10,0"}, false};
    c.source.latlong_width = 512;
    c.source.pitch_deg = 10.0f;
    out.push_back(c);
  }
  {
    Case c{"equirect as it is", {}, {}, false};
    out.push_back(c);
  }
  return out;
}

TEST(ProbePaths, TheSameSourceGivesTheSameMapInTheWindowTheCommandLineAndTheRadiometry) {
  const fs::path dir = test::outputDir();
  const fs::path ball = test::writeBallPhoto(dir);
  for (Case c : cases()) {
    SCOPED_TRACE(c.name);
    c.source.path = c.ball ? ball : test::samplePath("probes/interior.exr");

    Expected<LoadedProbe> direct = loadProbe(c.source);
    ASSERT_TRUE(direct.ok()) << direct.error().message;
    const EnvironmentMap& map = direct->map;

    Expected<EnvironmentMap> window = windowMap(c.source);
    ASSERT_TRUE(window.ok()) << window.error().message;
    EXPECT_EQ(window->radiance.pixels, map.radiance.pixels);
    EXPECT_EQ(window->confidence.values, map.confidence.values);

    Project project;
    project.probe = c.source;
    Expected<EnvironmentMap> radiometry = loadProjectMap(project);
    ASSERT_TRUE(radiometry.ok()) << radiometry.error().message;
    EXPECT_EQ(radiometry->radiance.pixels, map.radiance.pixels);
    EXPECT_EQ(radiometry->confidence.values, map.confidence.values);

    Expected<Image> cli = commandLineMap(c.source.path, c.cli_args, dir);
    ASSERT_TRUE(cli.ok()) << cli.error().message;
    EXPECT_EQ(cli->width, map.radiance.width);
    EXPECT_EQ(cli->height, map.radiance.height);
    EXPECT_TRUE(cli->pixels == map.radiance.pixels) << "relume convert wrote another map";
  }
}

}  // namespace
}  // namespace relume
