// `relume solve` (app/cli_solve.h): a synthetic project made by projecting a known room solves
// to that room within 1 %, writes an OBJ, a PLY and a report; a malformed or unsolvable project
// exits 1 naming the file and the field; bad usage exits 2. The real executable runs too.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/scene/project.h"
#include "reconstruct/scene/synthetic_room.h"
#include "support/run_cli.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

using test::runBinary;
using test::runCli;
using test::RunResult;

// The synthetic room of reconstruct/scene/synthetic_room.h (4.2 x 3.6 x 2.6 m, a bed snapped to a
// wall, a table with a crate on it, a door and a picture), picked with 0.5 px of noise, saved as a
// project.
fs::path saveSyntheticProject(const fs::path& dir, double noise_px = 0.5) {
  synthetic::SyntheticOptions options;
  options.noise_px = noise_px;
  options.seed = 7;
  Project project = synthetic::syntheticProject(options);
  project.probe.path = dir / "probe.exr";  // not read by the solve
  const fs::path file = dir / "room.relume.json";
  const Status saved = saveProject(project, file);
  EXPECT_TRUE(saved) << saved.message();
  return file;
}

double relativeError(double got, double want) { return std::abs(got - want) / want; }

TEST(CliSolve, SyntheticRoomSolvesToTheKnownRoomAndWritesMeshesAndReport) {
  const fs::path dir = test::outputDir();
  const fs::path project = saveSyntheticProject(dir);
  const RunResult r =
      runCli({"solve", project.string(), "--mesh", (dir / "room.obj").string(), "--mesh",
              (dir / "room.ply").string(), "--report", (dir / "report.json").string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("room: width (X) "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("box 10"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("solved in "), std::string::npos) << r.out;

  // The report's dimensions against the truth, within 1 %.
  const synthetic::RoomTruth truth;
  const nlohmann::json report = nlohmann::json::parse(test::readBytes(dir / "report.json"));
  const double width = report["room"]["width"]["metres"].get<double>();
  const double length = report["room"]["length"]["metres"].get<double>();
  const double height = report["room"]["height"]["metres"].get<double>();
  EXPECT_LT(relativeError(width, truth.x_hi - truth.x_lo), 0.01) << width;
  EXPECT_LT(relativeError(length, truth.y_hi - truth.y_lo), 0.01) << length;
  EXPECT_LT(relativeError(height, truth.height), 0.01) << height;
  test::reportMeasured("solve_width_error_pct",
                       100 * relativeError(width, truth.x_hi - truth.x_lo));
  test::reportMeasured("solve_height_error_pct", 100 * relativeError(height, truth.height));
  int boxes = 0;
  for (const nlohmann::json& p : report["primitives"]) {
    if (p["kind"] != "box") continue;
    for (const synthetic::RoomTruth::Box& b : truth.boxes) {
      if (b.id != p["id"].get<int>()) continue;
      ++boxes;
      EXPECT_LT(relativeError(p["size"]["width"]["metres"].get<double>(), b.max.x - b.min.x), 0.01)
          << "box " << b.id;
      EXPECT_LT(relativeError(p["size"]["depth"]["metres"].get<double>(), b.max.y - b.min.y), 0.01)
          << "box " << b.id;
      EXPECT_LT(relativeError(p["size"]["height"]["metres"].get<double>(), b.max.z - b.min.z), 0.01)
          << "box " << b.id;
    }
  }
  EXPECT_EQ(boxes, 3);

  // Both meshes read back with the same counts; the room is closed (four walls and a ceiling).
  RoomPolyMesh obj, ply;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(obj, (dir / "room.obj").string()));
  ASSERT_TRUE(OpenMesh::IO::read_mesh(ply, (dir / "room.ply").string()));
  EXPECT_TRUE(fs::exists(dir / "room.mtl"));
  EXPECT_GT(obj.n_faces(), 20u);
  EXPECT_EQ(obj.n_faces(), ply.n_faces());
  EXPECT_EQ(obj.n_vertices(), ply.n_vertices());
  int boundary = 0;
  for (const auto e : ply.edges()) boundary += ply.is_boundary(e);
  EXPECT_EQ(boundary, 0);
  EXPECT_EQ(static_cast<int>(ply.n_vertices()) - static_cast<int>(ply.n_edges()) +
                static_cast<int>(ply.n_faces()),
            2);
}

TEST(CliSolve, RealExecutableSolvesAndFailsWithExitCodes) {
  const fs::path dir = test::outputDir();
  const fs::path project = saveSyntheticProject(dir, 0.0);
  RunResult r = runBinary({"solve", project.string(), "--mesh", (dir / "m.ply").string()}, dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::exists(dir / "m.ply"));

  // A malformed project: exit 1, naming the file and the field.
  std::string text = test::readBytes(project);
  const size_t at = text.find("\"kind\": \"box\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 13, "\"kind\": \"sofa\"");
  const fs::path bad = dir / "bad.relume.json";
  test::writeBytes(bad, text);
  r = runBinary({"solve", bad.string()}, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(bad.string() + ": primitives["), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("].kind: unknown kind 'sofa'"), std::string::npos) << r.err;

  // An unknown mesh extension is a usage error.
  r = runBinary({"solve", project.string(), "--mesh", (dir / "m.stl").string()}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unsupported extension '.stl'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "m.stl"));
}

TEST(CliSolve, ErrorsNameTheProblem) {
  const fs::path dir = test::outputDir();
  const fs::path project = saveSyntheticProject(dir, 0.0);
  // A project that loads but cannot be solved: no lines.
  Expected<Project> loaded = loadProject(project);
  ASSERT_TRUE(loaded) << loaded.error().message;
  Project no_lines = *loaded;
  no_lines.lines.clear();
  const fs::path unsolvable = dir / "nolines.relume.json";
  ASSERT_TRUE(saveProject(no_lines, unsolvable));

  struct Case {
    std::vector<std::string> args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"solve"}, 2, "missing arguments: expected PROJECT"},
      {{"solve", project.string(), "extra"}, 2, "unexpected argument 'extra'"},
      {{"solve", project.string(), "--bogus"}, 2, "unknown option '--bogus'"},
      {{"solve", project.string(), "--mesh"}, 2, "--mesh: missing value"},
      {{"solve", project.string(), "--mesh", "x.off"}, 2, "unsupported extension '.off'"},
      {{"solve", (dir / "missing.relume.json").string()}, 1, "missing.relume.json: no such file"},
      {{"solve", unsolvable.string()}, 1, unsolvable.string() + ": "},
      {{"solve", project.string(), "--report", (dir / "no" / "r.json").string()}, 1, "r.json"},
      {{"solve", project.string(), "--mesh", (dir / "no" / "m.obj").string()}, 1, "m.mtl"},
  };
  for (const Case& c : cases) {
    const RunResult r = runCli(c.args);
    std::string joined;
    for (const std::string& a : c.args) joined += a + " ";
    EXPECT_EQ(r.code, c.code) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find("relume solve: "), std::string::npos) << joined << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos)
        << joined << "\nexpected '" << c.message << "' in:\n"
        << r.err;
  }
  const RunResult help = runCli({"help", "solve"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("usage: relume solve PROJECT"), std::string::npos);
  EXPECT_NE(runCli({"help"}).out.find("solve PROJECT"), std::string::npos);
}

}  // namespace
}  // namespace relume
