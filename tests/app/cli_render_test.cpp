// `relume render` (app/cli_render.h) on a small imported-mesh project written in the test's folder
// (the lamp box room and an equirect probe with a bright ceiling): objects from the command line
// and from the project render the same; --before is the photograph bit for bit; bad objects and
// bad usage are named.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/cli.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/scene/project.h"
#include "support/radiometry_rooms.h"
#include "support/run_cli.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using glm::dvec3;
using test::runCli;
using test::RunResult;

constexpr int kMapWidth = 128;

// The lamp box room (2 x 2 x 2 m, a lamp in a ceiling corner) as OBJ; a grey probe whose top
// rows are bright; a project with a quick estimate. `augmentation` is saved with it.
fs::path writeProject(const fs::path& dir, const Augmentation& augmentation = {}) {
  const RoomMesh room = test::lampBoxRoom();
  EXPECT_TRUE(writeRoomMesh(room, dir / "room.obj"));
  Image probe(kMapWidth, kMapWidth / 2, glm::vec3(0.4f, 0.35f, 0.3f));
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < kMapWidth; ++x) probe.at(x, y) = glm::vec3(40.0f);
  }
  EXPECT_TRUE(writeExr(dir / "probe.exr", probe));
  Project project;
  project.probe.path = dir / "probe.exr";
  project.probe.mapping = ProbeMapping::kEquirect;
  project.probe.latlong_width = kMapWidth;
  ProjectRoomMesh imported;
  imported.path = dir / "room.obj";
  imported.probe_centre_m = dvec3(0.9, 0.8, 1.1);
  project.room_mesh = imported;
  project.radiometry.patch_area_m2 = 0.2;
  project.radiometry.rays_per_patch = 64;
  project.radiometry.volume_resolution = 4;
  project.radiometry.volume_rays = 64;
  project.augmentation = augmentation;
  const fs::path file = dir / "room.relume.json";
  const Status saved = saveProject(project, file);
  EXPECT_TRUE(saved) << saved.message();
  return file;
}

Image readExr(const fs::path& path) {
  Expected<LoadedImage> image = readImage(path);
  EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error().message);
  return image.ok() ? image->image : Image{};
}

size_t differing(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  size_t n = 0;
  for (size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i) {
    n += a.pixels[i] != b.pixels[i] ? 1 : 0;
  }
  return n;
}

TEST(CliRender, APanoramaWithASphereChangesThePhotographAndBeforeDoesNot) {
  const fs::path dir = test::outputDir();
  const fs::path project = writeProject(dir);
  const RunResult r = runCli({"render", project.string(), (dir / "sphere.exr").string(),
                              "--panorama", "--sphere", "0.2@0.6,0.6,0,0.5", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("object 'sphere 1' (sphere, radius 0.2 m)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame (the second, shaders compiled): "), std::string::npos) << r.out;
  const RunResult before =
      runCli({"render", project.string(), (dir / "before.exr").string(), "--panorama", "--sphere",
              "0.2@0.6,0.6,0", "--before", "--quiet"});
  ASSERT_EQ(before.code, 0) << before.out << before.err;
  const Image with = readExr(dir / "sphere.exr"), photo = readExr(dir / "before.exr");
  ASSERT_EQ(with.width, kMapWidth);
  ASSERT_EQ(with.height, kMapWidth / 2);
  EXPECT_GT(differing(with, photo), 50u);
  // The photograph is the probe's map, pixel for pixel (EXR half floats of the same values).
  const Image probe = readExr(dir / "probe.exr");
  EXPECT_EQ(differing(photo, probe), 0u);
}

TEST(CliRender, TheProjectsObjectsRenderAsTheCommandLinesDo) {
  const fs::path dir = test::outputDir();
  Augmentation augmentation;
  PlacedObject box;
  box.name = "box";
  box.source.kind = ObjectSource::Kind::kBox;
  box.source.size_m = dvec3(0.4, 0.3, 0.5);
  box.source.albedo = glm::vec3(0.5f);
  box.position_m = dvec3(0.7, 0.5, 0.0);
  box.yaw_deg = 30.0;
  augmentation.objects.push_back(box);
  augmentation.settings.mode = ShadingMode::kFast;
  const fs::path with_objects = writeProject(dir, augmentation);
  const RunResult saved = runCli({"render", with_objects.string(), (dir / "saved.exr").string(),
                                  "--view", "200,-30,90", "--size", "96x64", "--quiet"});
  ASSERT_EQ(saved.code, 0) << saved.out << saved.err;
  const fs::path plain = writeProject(dir);
  const RunResult given = runCli({"render", plain.string(), (dir / "given.exr").string(), "--view",
                                  "200,-30,90", "--size", "96x64", "--box",
                                  "0.4x0.3x0.5@0.7,0.5,0,30,0.5", "--mode", "fast", "--quiet"});
  ASSERT_EQ(given.code, 0) << given.out << given.err;
  const Image a = readExr(dir / "saved.exr"), b = readExr(dir / "given.exr");
  EXPECT_EQ(a.width, 96);
  EXPECT_EQ(differing(a, b), 0u);
  const RunResult none = runCli({"render", plain.string(), (dir / "none.exr").string(), "--view",
                                 "200,-30,90", "--size", "96x64", "--quiet"});
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_GT(differing(a, readExr(dir / "none.exr")), 100u);
}

// --frames renders that many frames and prints the median of all but the first; the shadow
// layer's scale is the project's unless given, and the same scale renders the same pixels.
TEST(CliRender, FramesAndTheShadowScaleAreTheProjectsOrGiven) {
  const fs::path dir = test::outputDir();
  Augmentation augmentation;
  augmentation.settings.shadow_scale = 1;
  const fs::path full = writeProject(dir, augmentation);
  const std::vector<std::string> view = {"--view",   "200,-30,90",    "--size", "96x64",
                                         "--sphere", "0.2@0.7,0.5,0", "--quiet"};
  const auto render = [&](const fs::path& project, const std::string& out,
                          std::vector<std::string> extra) {
    std::vector<std::string> args = {"render", project.string(), (dir / out).string()};
    args.insert(args.end(), view.begin(), view.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return runCli(args);
  };
  const RunResult saved = render(full, "full.exr", {"--frames", "4"});
  ASSERT_EQ(saved.code, 0) << saved.out << saved.err;
  EXPECT_NE(saved.out.find("frames (median of 3, shaders compiled): "), std::string::npos)
      << saved.out;
  EXPECT_NE(saved.out.find(", shadows at full resolution; "), std::string::npos) << saved.out;
  // A new project's scale is automatic: for this small, wide view (32 pixels a radian), full.
  const fs::path plain = writeProject(dir);
  const RunResult automatic = render(plain, "automatic.exr", {});
  ASSERT_EQ(automatic.code, 0) << automatic.out << automatic.err;
  EXPECT_NE(automatic.out.find(", shadows at automatic (full resolution); "), std::string::npos)
      << automatic.out;
  EXPECT_EQ(differing(readExr(dir / "full.exr"), readExr(dir / "automatic.exr")), 0u);
  const RunResult half = render(plain, "half.exr", {"--shadow-scale", "2"});
  ASSERT_EQ(half.code, 0) << half.out << half.err;
  EXPECT_NE(half.out.find(", shadows at 1/2; "), std::string::npos) << half.out;
  const RunResult given = render(plain, "given.exr", {"--shadow-scale", "1"});
  ASSERT_EQ(given.code, 0) << given.out << given.err;
  EXPECT_EQ(differing(readExr(dir / "full.exr"), readExr(dir / "given.exr")), 0u);
  const RunResult bad = render(plain, "bad.exr", {"--shadow-scale", "5"});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--shadow-scale: must be in [0, 4], got '5'"), std::string::npos)
      << bad.err;
}

TEST(CliRender, AnObjFileInCentimetresWithYUpStandsInTheRoom) {
  const fs::path dir = test::outputDir();
  const fs::path project = writeProject(dir);
  // A 30 cm cube in centimetres, Y up, its corner at the file's origin.
  std::ofstream obj(dir / "cube.obj");
  for (int i = 0; i < 8; ++i) {
    obj << "v " << ((i & 1) ? 30 : 0) << " " << ((i & 2) ? 30 : 0) << " " << ((i & 4) ? 30 : 0)
        << "\n";
  }
  obj << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  obj.close();
  const RunResult r =
      runCli({"render", project.string(), (dir / "cube.png").string(), "--view", "200,-30,90",
              "--size", "64x48", "--object", (dir / "cube.obj").string() + "@0.6,0.6,0,45",
              "--units", "0.01", "--up", "y", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("12 triangles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("exposure: auto"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "cube.png"));
  // No placement warning: it stands on the floor, inside the room.
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

TEST(CliRender, BadObjectsAreNamed) {
  const fs::path dir = test::outputDir();
  const fs::path project = writeProject(dir);
  const std::string out = (dir / "x.exr").string();
  const RunResult missing =
      runCli({"render", project.string(), out, "--object", (dir / "nope.obj").string() + "@1,1,0"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope.obj"), std::string::npos) << missing.err;
  // Cutting into a wall: rendered, and said.
  const RunResult cut = runCli({"render", project.string(), out, "--box", "0.4x0.4x0.4@1.9,1,0",
                                "--size", "32x16", "--quiet"});
  EXPECT_EQ(cut.code, 0) << cut.err;
  EXPECT_NE(cut.err.find("warning: object 'box 1'"), std::string::npos) << cut.err;
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--sphere", "0@1,1,0"},
                                              {"--sphere", "0.2@1,1"},
                                              {"--box", "1x1@0,0,0"},
                                              {"--sphere", "0.2@1,1,0,1.5"},
                                              {"--object", "@1,1,0"},
                                              {"--view", "0,0,70", "--panorama"},
                                              {"--mode", "slow"},
                                              {"--lights", "-2"}}) {
    std::vector<std::string> args = {"render", project.string(), out};
    args.insert(args.end(), bad.begin(), bad.end());
    const RunResult r = runCli(args);
    EXPECT_EQ(r.code, 2) << bad[0] << " " << bad[1] << "\n" << r.err;
    EXPECT_NE(r.err.find(bad[0]), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace relume
