// `relume estimate` (app/cli_estimate.h) on a small imported-mesh project written in the test's
// folder (a box room OBJ and an equirect EXR probe): the summary lists every material, the report
// is JSON, the second run reads the cache and --no-cache does not; bad usage exits 2; a project
// whose probe or room mesh fails exits 1 naming the file. The real executable runs too.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
using test::runBinary;
using test::runCli;
using test::RunResult;

const std::vector<std::string>& kMaterials = test::kLampBoxMaterials;

// A 2 x 2 x 2 m room with a lamp in a ceiling corner, as OBJ; a grey equirect probe with a bright
// spot, as EXR; the project pointing at both.
fs::path writeProject(const fs::path& dir) {
  const RoomMesh room = test::lampBoxRoom();
  const Status mesh = writeRoomMesh(room, dir / "room.obj");
  EXPECT_TRUE(mesh) << mesh.message();

  Image probe(128, 64, glm::vec3(0.4f, 0.35f, 0.3f));
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 128; ++x) probe.at(x, y) = glm::vec3(40.0f);
  }
  const Status exr = writeExr(dir / "probe.exr", probe);
  EXPECT_TRUE(exr) << exr.message();

  Project project;
  project.probe.path = dir / "probe.exr";
  project.probe.mapping = ProbeMapping::kEquirect;
  project.probe.latlong_width = 128;
  ProjectRoomMesh imported;
  imported.path = dir / "room.obj";
  imported.probe_centre_m = dvec3(0.9, 0.8, 1.1);
  project.room_mesh = imported;
  const fs::path file = dir / "room.relume.json";
  const Status saved = saveProject(project, file);
  EXPECT_TRUE(saved) << saved.message();
  return file;
}

std::vector<std::string> fastArgs(const fs::path& project) {
  return {"estimate", project.string(), "--patch-area", "0.2", "--rays",
          "64",       "--no-volume",    "--quiet"};
}

TEST(CliEstimate, ImportedMeshProjectEstimatesWritesAReportAndCaches) {
  const fs::path dir = test::outputDir();
  const fs::path project = writeProject(dir);
  std::vector<std::string> args = fastArgs(project);
  args.insert(args.end(), {"--report", (dir / "report.json").string()});
  const RunResult r = runCli(args);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("(imported mesh)"), std::string::npos) << r.out;
  for (const std::string& m : kMaterials) {
    EXPECT_NE(r.out.find("  " + m + " "), std::string::npos) << m << "\n" << r.out;
  }
  EXPECT_NE(r.out.find("hole filling: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("important lights: "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("read from the cache"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("irradiance volume"), std::string::npos) << r.out;  // --no-volume
  EXPECT_EQ(r.err.find("% done"), std::string::npos) << r.err;             // --quiet

  const nlohmann::json report = nlohmann::json::parse(test::readBytes(dir / "report.json"));
  EXPECT_EQ(report["format"], "relume-estimate-report");
  ASSERT_EQ(report["materials"].size(), kMaterials.size());
  for (size_t m = 0; m < kMaterials.size(); ++m) {
    EXPECT_EQ(report["materials"][m]["name"], kMaterials[m]);
  }
  EXPECT_EQ(report["counts"]["rays_per_patch"].get<int>(), 64);
  EXPECT_FALSE(report.contains("irradiance_volume"));
  // The cache is beside the project.
  EXPECT_TRUE(fs::is_directory(dir / "room.cache"));

  // Again: read from the cache, the same table.
  const RunResult again = runCli(fastArgs(project));
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("read from the cache"), std::string::npos) << again.out;
  const auto table = [](const std::string& out) {
    return out.substr(out.find("reflectance ("), out.find("timings:") - out.find("reflectance ("));
  };
  EXPECT_EQ(table(again.out), table(r.out));

  // --no-cache neither reads it nor says so.
  std::vector<std::string> no_cache = fastArgs(project);
  no_cache.push_back("--no-cache");
  const RunResult fresh = runCli(no_cache);
  ASSERT_EQ(fresh.code, 0) << fresh.out << fresh.err;
  EXPECT_EQ(fresh.out.find("read from the cache"), std::string::npos) << fresh.out;
  EXPECT_EQ(table(fresh.out), table(r.out));

  // Another setting is another key: estimated again.
  std::vector<std::string> other = fastArgs(project);
  other[5] = "49";  // --rays
  const RunResult changed = runCli(other);
  ASSERT_EQ(changed.code, 0) << changed.err;
  EXPECT_EQ(changed.out.find("read from the cache"), std::string::npos) << changed.out;
}

TEST(CliEstimate, UsageErrorsExit2) {
  const fs::path dir = test::outputDir();
  const fs::path project = dir / "room.relume.json";  // never read: usage fails first
  const std::vector<std::vector<std::string>> cases = {
      {"estimate", project.string(), "--bogus"},
      {"estimate", project.string(), "--light-fraction", "1.5"},
      {"estimate", project.string(), "--volume", "1"},
      {"estimate", project.string(), "--volume", "4", "--no-volume"},
      {"estimate", project.string(), "--rays", "0"},
      {"estimate", project.string(), "--patch-area"},
      {"estimate"},
      {"estimate", project.string(), "second"},
  };
  for (const std::vector<std::string>& args : cases) {
    std::string joined;
    for (const std::string& a : args) joined += a + " ";
    const RunResult r = runCli(args);
    EXPECT_EQ(r.code, 2) << joined << "\n" << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << joined;
  }
  const RunResult missing = runCli({"estimate"});
  EXPECT_NE(missing.err.find("PROJECT"), std::string::npos) << missing.err;
  const RunResult fraction = runCli({"estimate", project.string(), "--light-fraction", "1.5"});
  EXPECT_NE(fraction.err.find("--light-fraction"), std::string::npos) << fraction.err;
}

TEST(CliEstimate, MissingProbeOrBadRoomMeshExits1NamingTheFile) {
  const fs::path dir = test::outputDir();
  const fs::path project = writeProject(dir);

  // The probe file is gone.
  fs::rename(dir / "probe.exr", dir / "elsewhere.exr");
  RunResult r = runCli(fastArgs(project));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("probe.exr"), std::string::npos) << r.err;
  fs::rename(dir / "elsewhere.exr", dir / "probe.exr");

  // The room mesh path is not a string.
  {
    nlohmann::json j = nlohmann::json::parse(test::readBytes(project));
    j["room_mesh"]["path"] = 42;
    const fs::path bad = dir / "bad-path.relume.json";
    test::writeBytes(bad, j.dump(2));
    r = runCli(fastArgs(bad));
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("bad-path.relume.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("room_mesh.path"), std::string::npos) << r.err;
  }
  // The room mesh file is missing, or not an OBJ at all.
  {
    nlohmann::json j = nlohmann::json::parse(test::readBytes(project));
    j["room_mesh"]["path"] = "no-such-room.obj";
    const fs::path bad = dir / "missing-mesh.relume.json";
    test::writeBytes(bad, j.dump(2));
    r = runCli(fastArgs(bad));
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("no-such-room.obj"), std::string::npos) << r.err;

    test::writeBytes(dir / "garbage.obj", "v 0 0 0\nf 1 2 3 4\nthis is not an obj\n");
    j["room_mesh"]["path"] = "garbage.obj";
    const fs::path garbage = dir / "garbage-mesh.relume.json";
    test::writeBytes(garbage, j.dump(2));
    r = runCli(fastArgs(garbage));
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("garbage.obj"), std::string::npos) << r.err;
  }
  // The project file itself is missing.
  r = runCli(fastArgs(dir / "nothing.relume.json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nothing.relume.json"), std::string::npos) << r.err;
}

TEST(CliEstimate, HelpPrintsTheUsage) {
  const RunResult help = runCli({"help", "estimate"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("usage: relume estimate PROJECT"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--no-cache"), std::string::npos);
  const RunResult flag = runCli({"estimate", "--help"});
  EXPECT_EQ(flag.code, 0);
  EXPECT_NE(flag.out.find("usage: relume estimate PROJECT"), std::string::npos) << flag.out;
}

TEST(CliEstimate, RealExecutableEstimates) {
  const fs::path dir = test::outputDir();
  const fs::path project = writeProject(dir);
  std::vector<std::string> args = fastArgs(project);
  args.erase(args.begin() + 7);  // with progress on stderr
  const RunResult r = runBinary(args, dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("lamp"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("100% done"), std::string::npos) << r.err;
  EXPECT_EQ(runBinary({"estimate", "--light-fraction"}, dir).code, 2);
}

}  // namespace
}  // namespace relume
