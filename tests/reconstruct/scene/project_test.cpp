// The scene project file (reconstruct/scene/project.h, docs/project-format.md): exact round trips,
// relative probe paths, defaults, forward-compatible warnings, an Error naming the field for
// every kind of malformed input (in format 1 and 2), atomic saves and the autosave choice. The
// format-2 changes and the field table: tests/reconstruct/scene/project_format_test.cpp.
#include "reconstruct/scene/project.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "support/project_examples.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using test::exampleRadiometry;
using test::exampleRoomMesh;
using test::fullProject;

const auto& writeText = test::writeBytes;
const auto& readText = test::readBytes;

// A valid format-1 project touching every field; malformed cases replace one piece of it.
const std::string kValid = R"({
  "format_version": 1,
  "probe": {
    "path": "interior.exr",
    "mapping": "mirrorball",
    "circle": {"centre": [512, 384], "radius": 300},
    "camera_fov_y_deg": 20,
    "blind_spot_deg": 15,
    "orientation": {"yaw_deg": 10, "pitch_deg": 2, "roll_deg": -1},
    "latlong_width": 1024
  },
  "lines": [
    {"id": 4, "axis": "X", "a": [1, 0.5, 0], "b": [1, -0.5, 0]},
    {"id": 7, "axis": "Z", "a": [0, 1, 1], "b": [0, 1, -1]}
  ],
  "scale": {"kind": "two_points", "metres": 2.5, "a": [0.3, 0.4, -1], "b": [-0.3, 0.4, -1]},
  "view": {"camera": {"yaw_deg": 30, "pitch_deg": -5, "fov_y_deg": 60},
           "tone": {"exposure_stops": -1.5, "srgb": false, "gamma": 2.4}},
  "materials": [{"name": "floor", "colour": [0.5, 0.25, 0]}, {"name": "walls", "colour": [1, 1, 1]}],
  "primitives": [
    {"id": 1, "kind": "floor", "material": 0},
    {"id": 2, "kind": "wall", "name": "north", "material": 1, "axis": "Y",
     "picks": [{"role": "floor_edge", "dir": [0, 1, -0.5]}]},
    {"id": 3, "kind": "box", "name": "bed", "material": 1, "support": {"kind": "floor"},
     "snaps": [{"wall": 2}],
     "picks": [{"role": "corner", "corner": 0, "dir": [0.5, 1, -1]},
               {"role": "top", "corner": 1, "dir": [-0.5, 1, -0.2]}]},
    {"id": 4, "kind": "rectangle", "name": "door", "support": {"kind": "wall", "id": 2},
     "picks": [{"role": "corner", "corner": 2, "dir": [0.2, 1, 0.1]}]}
  ]
}
)";

std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the document";
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

TEST(Project, RoundTripOfEveryFieldIsExact) {
  const fs::path dir = test::outputDir();
  const Project project = fullProject(dir);
  const fs::path file = dir / "room.relume.json";
  ASSERT_TRUE(saveProject(project, file)) << saveProject(project, file).message();

  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(warnings.empty());
  EXPECT_TRUE(*loaded == project);  // bit-exact: operator== compares every double and float
  EXPECT_EQ(loaded->lines[0].a, project.lines[0].a);
  EXPECT_TRUE(loaded->primitives == project.primitives);  // in the order given
  EXPECT_TRUE(loaded->materials == project.materials);
  EXPECT_EQ(loaded->primitives[5].picks[3].dir, project.primitives[5].picks[3].dir);

  // Saving what was loaded writes the same bytes.
  const std::string first = readText(file);
  const fs::path again = dir / "again.relume.json";
  ASSERT_TRUE(saveProject(*loaded, again));
  EXPECT_EQ(readText(again), first);
  // Pretty JSON with a 2-space indent, in the documented order.
  EXPECT_EQ(first.rfind("{\n  \"format_version\": 3,\n  \"probe\": {\n    \"path\": ", 0), 0u)
      << first;
}

TEST(Project, ProbePathIsWrittenRelativeAndResolvedOnLoad) {
  const fs::path dir = test::outputDir();
  fs::create_directories(dir / "projects");
  Project project;
  project.probe.path = dir / "shared" / "probe.exr";
  const fs::path file = dir / "projects" / "a.relume.json";
  ASSERT_TRUE(saveProject(project, file));
  EXPECT_NE(readText(file).find("\"path\": \"../shared/probe.exr\""), std::string::npos)
      << readText(file);
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->probe.path, dir / "shared" / "probe.exr");
  EXPECT_TRUE(loaded->probe.path.is_absolute());

  // Beside the project: just the file name. A stored absolute path is kept.
  project.probe.path = dir / "projects" / "probe.exr";
  ASSERT_TRUE(saveProject(project, file));
  EXPECT_NE(readText(file).find("\"path\": \"probe.exr\""), std::string::npos);
  writeText(file, replaced(kValid, "\"interior.exr\"", "\"/data/probes/x.exr\""));
  loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->probe.path, fs::path("/data/probes/x.exr"));
}

TEST(Project, HandWrittenFileLoadsWithRenormalisedDirections) {
  const fs::path file = test::outputDir() / "hand.relume.json";
  writeText(file, replaced(kValid, "[0, 1, 1]", "[0, 3, 4]"));
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Project& p = *loaded;
  EXPECT_EQ(p.probe.path, file.parent_path() / "interior.exr");
  EXPECT_EQ(p.probe.mapping, ProbeMapping::kMirrorBallOrthographic);
  ASSERT_TRUE(p.probe.circle.has_value());
  EXPECT_EQ(p.probe.circle->centre, glm::vec2(512, 384));
  EXPECT_EQ(p.probe.circle->radius, 300.0f);
  EXPECT_EQ(p.probe.latlong_width, 1024);
  ASSERT_EQ(p.lines.size(), 2u);
  EXPECT_EQ(p.lines[1].id, 7);
  EXPECT_EQ(p.lines[1].axis, Axis::kZ);
  // [0,3,4] -> [0,0.6,0.8]; tolerance 1e-15 (one rounding in the division).
  EXPECT_NEAR(p.lines[1].a.y, 0.6, 1e-15);
  EXPECT_NEAR(p.lines[1].a.z, 0.8, 1e-15);
  EXPECT_NEAR(glm::length(p.lines[0].a), 1.0, 1e-15);
  ASSERT_TRUE(p.scale.has_value());
  EXPECT_EQ(p.scale->kind, ScaleKind::kTwoPoints);
  EXPECT_EQ(p.scale->metres, 2.5);
  EXPECT_NEAR(glm::length(p.scale->pick_b), 1.0, 1e-15);
  EXPECT_EQ(p.view.camera, (ViewCamera{30.0f, -5.0f, 60.0f}));
  EXPECT_EQ(p.view.tone, (ToneMap{-1.5f, false, 2.4f}));

  // The probe source as the converter reads it: resolved, nothing left to detect.
  EXPECT_EQ(p.probe.mapping, ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(p.probe.blind_spot_deg, 15.0f);
  EXPECT_EQ(p.probe.yaw_deg, 10.0f);
  EXPECT_EQ(p.probe.pitch_deg, 2.0f);
  EXPECT_EQ(p.probe.roll_deg, -1.0f);
  EXPECT_FALSE(p.probe.detect_circle);
}

// Directions a damaged file can hold that are numbers but not directions (issue 9): a component
// that is denormal next to the others is read as 0, and a direction whose every component is
// tiny is an error, also where the squared length would underflow to 0.
TEST(Project, DenormalDirectionComponentsReadAsZero) {
  const fs::path file = test::outputDir() / "denormal.relume.json";
  writeText(file, replaced(kValid, "[0, 1, 1]", "[1e-320, 3, 4]"));
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->lines[1].a.x, 0.0);
  EXPECT_NEAR(loaded->lines[1].a.y, 0.6, 1e-15);
  EXPECT_NEAR(loaded->lines[1].a.z, 0.8, 1e-15);
  // Huge components: the squared length would overflow, the direction does not.
  writeText(file, replaced(kValid, "[0, 1, 1]", "[1e308, 0, -1e308]"));
  loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_NEAR(loaded->lines[1].a.x, std::sqrt(0.5), 1e-15);
  EXPECT_EQ(loaded->lines[1].a.y, 0.0);
  EXPECT_NEAR(loaded->lines[1].a.z, -std::sqrt(0.5), 1e-15);
  for (const auto& [to, message] : std::vector<std::pair<std::string, std::string>>{
           {"[1e-320, 0, 0]", "lines[1].a: nearly zero direction (largest component 1e-320)"},
           {"[1e-200, -1e-200, 0]", "lines[1].a: nearly zero direction (largest component 1e-200)"},
           {"[0, 1e-10, 0]", "lines[1].a: nearly zero direction"},
       }) {
    writeText(file, replaced(kValid, "[0, 1, 1]", to));
    Expected<Project> bad = loadProject(file);
    ASSERT_FALSE(bad) << "accepted: " << to;
    EXPECT_EQ(bad.error().message.rfind(file.string() + ": " + message, 0), 0u)
        << "got: " << bad.error().message << "\nwanted: " << message;
  }
}

TEST(Project, MissingOptionalFieldsTakeDefaults) {
  const fs::path file = test::outputDir() / "minimal.relume.json";
  writeText(file, R"({"format_version": 1, "probe": {"path": "p.exr", "mapping": "equirect"}})");
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  Project expected;
  expected.format_version = 1;
  expected.probe.path = file.parent_path() / "p.exr";
  EXPECT_TRUE(*loaded == expected);
  // Format 2: the same defaults.
  writeText(file, R"({"format_version": 2, "probe": {"path": "p.exr", "mapping": "equirect"}})");
  loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  expected.format_version = 2;
  EXPECT_TRUE(*loaded == expected);
  // Format 3: the same, and no objects.
  writeText(file, R"({"format_version": 3, "probe": {"path": "p.exr", "mapping": "equirect"}})");
  loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  expected.format_version = 3;
  EXPECT_TRUE(*loaded == expected);
}

TEST(Project, UnknownFieldsAreWarningsNotErrors) {
  const fs::path file = test::outputDir() / "future.relume.json";
  std::string text =
      replaced(kValid, "\"format_version\": 1,", R"("format_version": 1, "sky": 3,)");
  text = replaced(text, "\"latlong_width\": 1024", R"("latlong_width": 1024, "sharpness": 0.5)");
  writeText(file, text);
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0], file.string() + ": sky: unknown field, ignored");
  EXPECT_EQ(warnings[1], file.string() + ": probe.sharpness: unknown field, ignored");
}

TEST(Project, UnknownFieldsInPrimitivesAndMaterialsAreWarnings) {
  const fs::path file = test::outputDir() / "future.relume.json";
  std::string text = replaced(kValid, "{\"name\": \"walls\",", R"({"name": "walls", "gloss": 1,)");
  text = replaced(text, "\"name\": \"bed\",", R"("name": "bed", "mass_kg": 80,)");
  text = replaced(text, "{\"kind\": \"floor\"}", R"({"kind": "floor", "tilt": 0})");
  text = replaced(text, "{\"wall\": 2}", R"({"wall": 2, "gap": 0.01})");
  text = replaced(text, "\"role\": \"top\",", R"("role": "top", "weight": 2,)");
  // Members a kind does not use are known fields, read by the kinds that use them.
  text = replaced(text, "{\"id\": 1, \"kind\": \"floor\",",
                  R"({"id": 1, "kind": "floor", "axis": "Q",)");
  writeText(file, text);
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const std::vector<std::string> expected = {
      file.string() + ": materials[1].gloss: unknown field, ignored",
      file.string() + ": primitives[2].mass_kg: unknown field, ignored",
      file.string() + ": primitives[2].support.tilt: unknown field, ignored",
      file.string() + ": primitives[2].snaps[0].gap: unknown field, ignored",
      file.string() + ": primitives[2].picks[1].weight: unknown field, ignored",
  };
  EXPECT_EQ(warnings, expected);

  // What was read is the document's content.
  const Project& p = *loaded;
  ASSERT_EQ(p.materials.size(), 2u);
  EXPECT_EQ(p.materials[0].name, "floor");
  EXPECT_EQ(p.materials[0].display_colour, glm::vec3(0.5f, 0.25f, 0.0f));
  ASSERT_EQ(p.primitives.size(), 4u);
  EXPECT_EQ(p.primitives[0].kind, PrimitiveKind::kFloor);
  EXPECT_EQ(p.primitives[0].wall_axis, Axis::kX);  // not a wall: "axis" is not read
  EXPECT_EQ(p.primitives[1].wall_axis, Axis::kY);
  ASSERT_EQ(p.primitives[1].picks.size(), 1u);
  EXPECT_EQ(p.primitives[1].picks[0].role, PickRole::kFloorEdge);
  EXPECT_NEAR(glm::length(p.primitives[1].picks[0].dir), 1.0, 1e-15);  // renormalised
  EXPECT_NEAR(p.primitives[1].picks[0].dir.z, -0.5 / std::sqrt(1.25), 1e-15);
  const Primitive& bed = p.primitives[2];
  EXPECT_EQ(bed.name, "bed");
  EXPECT_EQ(bed.material, 1);
  EXPECT_EQ(bed.support, (SupportRef{SupportRef::Kind::kFloor, -1}));
  ASSERT_EQ(bed.snaps.size(), 1u);
  EXPECT_EQ(bed.snaps[0].wall_id, 2);
  ASSERT_EQ(bed.picks.size(), 2u);
  EXPECT_EQ(bed.picks[1].role, PickRole::kTop);
  EXPECT_EQ(bed.picks[1].corner, 1);
  const Primitive& door = p.primitives[3];
  EXPECT_EQ(door.material, 0);  // "material" left out: the first group
  EXPECT_EQ(door.support, (SupportRef{SupportRef::Kind::kWall, 2}));
  EXPECT_EQ(door.picks[0].corner, 2);
}

TEST(Project, FileWithoutMaterialsGetsTheDefaultGroups) {
  const fs::path file = test::outputDir() / "old.relume.json";
  writeText(file, R"({"format_version": 1, "probe": {"path": "p.exr", "mapping": "equirect"},
                      "primitives": [{"id": 0, "kind": "floor", "material": 4}]})");
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(loaded->materials == defaultMaterialGroups());
  EXPECT_EQ(loaded->primitives.at(0).material, 4);  // "furniture" of the defaults
  // An explicitly empty list is the user's choice and is kept; nothing may index it then.
  writeText(file, R"({"format_version": 1, "probe": {"path": "p.exr", "mapping": "equirect"},
                      "materials": []})");
  loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(loaded->materials.empty());
  writeText(file, R"({"format_version": 1, "probe": {"path": "p.exr", "mapping": "equirect"},
                      "materials": [], "primitives": [{"id": 0, "kind": "floor", "material": 0}]})");
  loaded = loadProject(file);
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find("primitives[0].material: no material groups"),
            std::string::npos)
      << loaded.error().message;
}

TEST(Project, SaveRefusesPrimitivesThatWouldNotLoadBack) {
  const fs::path dir = test::outputDir();
  const Project project = fullProject(dir);
  const fs::path file = dir / "room.relume.json";
  struct Case {
    std::function<void(Project&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](Project& p) { p.primitives[4].id = 5; }, "primitives[4].id: duplicate id 5"},
      {[](Project& p) { p.primitives[4].support.primitive_id = 8; },
       "primitives[4].support.id: primitive 8 is a box, expected a wall"},
      {[](Project& p) { p.primitives[6].support.primitive_id = 42; },
       "primitives[6].support.id: no primitive with id 42"},
      {[](Project& p) {
         p.primitives[5].support = {SupportRef::Kind::kBoxTop, 9};
       },
       "primitives[5].support: boxes stacked in a cycle"},
      {[](Project& p) {
         p.primitives[5].support = {SupportRef::Kind::kCeiling, -1};
       },
       "primitives[5].support.kind: a box rests on the floor or on a box_top, not on a ceiling"},
      {[](Project& p) {
         p.primitives[5].snaps = {{5}, {20}};
       },
       "primitives[5].snaps[1].wall: primitive 20 is a floor, expected a wall"},
      {[](Project& p) {
         p.primitives[5].snaps = {{6}, {6}};
       },
       "primitives[5].snaps[1].wall: a second snap on a wall of axis Y (at most one per axis)"},
      {[](Project& p) { p.primitives[2].material = 3; },
       "primitives[2].material: expected an index into materials (0..2), got 3"},
      {[](Project& p) { p.primitives[5].picks[1].corner = 4; },
       "primitives[5].picks[1].corner: expected an integer 0..3, got 4"},
      {[](Project& p) {
         p.primitives[3].picks[0].dir = {0.0, 0.0, 0.0};
       },
       "primitives[3].picks[0].dir: zero direction"},
      {[](Project& p) {
         p.primitives[3].picks[0].dir = {0.0, 2.0, 0.0};
       },
       "primitives[3].picks[0].dir: not a unit direction (length 2.0)"},
      {[](Project& p) { p.primitives[3].picks[0].dir.x = std::nan(""); },
       "primitives[3].picks[0].dir: expected a finite number"},
      {[](Project& p) { p.primitives[2].wall_axis = Axis::kZ; },
       "primitives[2].axis: unknown wall axis 'Z'"},
      {[](Project& p) { p.primitives[2].picks[0].role = PickRole::kTop; },
       "primitives[2].picks[0].role: a wall has no 'top' picks"},
      {[](Project& p) { p.materials[1].display_colour.g = 1.5f; },
       "materials[1].colour: expected sRGB components in [0, 1]"},
      {[](Project& p) { p.primitives.push_back(p.primitives[1]), p.primitives.back().id = 99; },
       "primitives[11].kind: a second ceiling (a room has one)"},
      {[](Project& p) { p.primitives.erase(p.primitives.begin() + 1); },
       "primitives[8].support.kind: the project has no ceiling"},
  };
  ASSERT_TRUE(saveProject(project, file));
  const std::string before = readText(file);
  for (const Case& c : cases) {
    Project broken = project;
    c.edit(broken);
    const Status status = saveProject(broken, file);
    ASSERT_FALSE(status) << "saved: " << c.message;
    EXPECT_EQ(status.message().rfind("cannot write '" + file.string() + "': " + c.message, 0), 0u)
        << "got: " << status.message() << "\nwanted: " << c.message;
  }
  EXPECT_EQ(readText(file), before);
  // Directions that are unit to the last bit but not exactly 1 in length are kept as they are.
  Project fine = project;
  fine.primitives[3].picks[0].dir = glm::normalize(glm::dvec3(1.0, 1.0, 1.0));
  ASSERT_TRUE(saveProject(fine, file)) << saveProject(fine, file).message();
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(*loaded == fine);
}

TEST(Project, NotJsonGivesLineAndColumn) {
  const fs::path file = test::outputDir() / "bad.relume.json";
  writeText(file, "{\n  \"format_version\": 1,\n  \"probe\": x\n}\n");
  Expected<Project> loaded = loadProject(file);
  ASSERT_FALSE(loaded);
  const std::string& m = loaded.error().message;
  EXPECT_EQ(m.rfind(file.string() + ": line 3, column 12: not valid JSON", 0), 0u) << m;

  // A file cut off half way (a crash while writing with a non-atomic tool), and an empty one.
  const std::string truncated = kValid.substr(0, kValid.find("\"view\""));
  writeText(file, truncated);
  loaded = loadProject(file);
  ASSERT_FALSE(loaded);
  const size_t last_line = 1 + std::count(truncated.begin(), truncated.end(), '\n');
  EXPECT_NE(loaded.error().message.find(": line " + std::to_string(last_line) + ", column "),
            std::string::npos)
      << loaded.error().message;
  EXPECT_NE(loaded.error().message.find("unexpected end of input"), std::string::npos)
      << loaded.error().message;
  writeText(file, "");
  loaded = loadProject(file);
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find(": line 1, column 1: not valid JSON"), std::string::npos)
      << loaded.error().message;

  // A number beyond a double escaped the reader as an exception (found by fuzzing).
  writeText(file, "{\n  \"format_version\": 1,\n  \"probe\": {\"yaw\": 0.3E1374}\n}\n");
  loaded = loadProject(file);
  ASSERT_FALSE(loaded);
  EXPECT_EQ(loaded.error().message,
            file.string() + ": line 3, column 20: number out of range (0.3E1374)");

  loaded = loadProject(test::outputDir() / "nope.relume.json");
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find("nope.relume.json: no such file"), std::string::npos);
  loaded = loadProject(test::outputDir());
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find(": not a regular file"), std::string::npos);
}

struct Malformed {
  const char* from;
  const char* to;
  const char* message;  // expected after "<file>: "
};

TEST(Project, EveryMalformedFieldIsNamed) {
  const Malformed cases[] = {
      // Each kind of field with the wrong type.
      {"\"mapping\": \"mirrorball\"", "\"mapping\": 3", "probe.mapping: expected a string"},
      {"\"blind_spot_deg\": 15", "\"blind_spot_deg\": \"15\"",
       "probe.blind_spot_deg: expected a number"},
      {"\"latlong_width\": 1024", "\"latlong_width\": 10.5",
       "probe.latlong_width: expected an integer"},
      {"\"srgb\": false", "\"srgb\": 0", "view.tone.srgb: expected true or false"},
      {"\"primitives\": [", "\"primitives\": {}, \"x\": [", "primitives: expected an array"},
      {"\"lines\": [", "\"lines\": 5, \"x\": [", "lines: expected an array"},
      {"{\"id\": 7, \"axis\": \"Z\", \"a\": [0, 1, 1], \"b\": [0, 1, -1]}", "[7]",
       "lines[1]: expected an object"},
      {"\"id\": 7", "\"id\": \"7\"", "lines[1].id: expected an integer"},
      {"\"yaw_deg\": 10", "\"yaw_deg\": [10]", "probe.orientation.yaw_deg: expected a number"},
      {"\"probe\": {", "\"probe\": true, \"x\": {", "probe: expected an object"},
      {"[0, 1, 1]", "[0, 1]", "lines[1].a: expected an array of 3 numbers"},
      {"[0, 1, -1]", "[0, \"1\", -1]", "lines[1].b: expected an array of 3 numbers"},
      {"[0.3, 0.4, -1]", "{}", "scale.a: expected an array of 3 numbers"},
      {"[512, 384]", "[512]", "probe.circle.centre: expected an array of 2 numbers"},
      // Values that are the right type but wrong.
      {"[0, 1, 1]", "[0, 0, 0]", "lines[1].a: zero direction"},
      {"[-0.3, 0.4, -1]", "[0, 0, 0.0]", "scale.b: zero direction"},
      {"\"axis\": \"Z\"", "\"axis\": \"W\"", "lines[1].axis: unknown axis 'W'"},
      {"\"mirrorball\"", "\"fisheye\"", "probe.mapping: unknown mapping 'fisheye'"},
      {"\"two_points\"", "\"two_pints\"", "scale.kind: unknown kind 'two_pints'"},
      {"\"format_version\": 1", "\"format_version\": 7",
       "format_version: format_version 7 is newer than this Relume understands (3)"},
      {"\"format_version\": 1", "\"format_version\": 0", "format_version: expected 1 or more"},
      {"\"id\": 7", "\"id\": 4", "lines[1].id: duplicate id 4"},
      {"\"metres\": 2.5", "\"metres\": -2", "scale.metres: expected a positive distance"},
      {"\"radius\": 300", "\"radius\": 0", "probe.circle.radius: expected a positive radius"},
      {"\"latlong_width\": 1024", "\"latlong_width\": 99999999999",
       "probe.latlong_width: integer out of range"},
      {"\"fov_y_deg\": 60", "\"fov_y_deg\": 1e300", "view.camera.fov_y_deg: number out of range"},
      // Required fields that are missing.
      {"\"path\": \"interior.exr\",", "", "probe.path: missing (required)"},
      {"\"path\": \"interior.exr\",", "\"path\": \"\",", "probe.path: empty path"},
      {"\"format_version\": 1,", "", "format_version: missing (required)"},
      {"\"axis\": \"Z\",", "", "lines[1].axis: missing (required)"},
      {", \"a\": [0.3, 0.4, -1]", "", "scale.a: missing (required)"},
      // Primitives and materials: wrong types, values and references, each naming its path.
      {"\"materials\": [", "\"materials\": 3, \"y\": [", "materials: expected an array"},
      {"{\"name\": \"walls\", ", "{", "materials[1].name: missing (required)"},
      {"[1, 1, 1]", "[1, 2, 1]", "materials[1].colour: expected sRGB components in [0, 1]"},
      {"[0.5, 0.25, 0]", "[0.5, 0.25]", "materials[0].colour: expected an array of 3 numbers"},
      {"{\"id\": 1, \"kind\": \"floor\", \"material\": 0}", "[1]",
       "primitives[0]: expected an object"},
      {"\"id\": 1, \"kind\": \"floor\", ", "\"kind\": \"floor\", ",
       "primitives[0].id: missing (required)"},
      {"\"kind\": \"box\"", "\"kind\": \"sofa\"", "primitives[2].kind: unknown kind 'sofa'"},
      {"\"name\": \"bed\"", "\"name\": 5", "primitives[2].name: expected a string"},
      {"\"corner\": 2", "\"corner\": 5",
       "primitives[3].picks[0].corner: expected an integer 0..3, got 5"},
      {"\"corner\": 0", "\"corner\": 1.5",
       "primitives[2].picks[0].corner: expected an integer 0..3, got 1.5"},
      {"\"role\": \"top\", \"corner\": 1, ", "\"role\": \"top\", ",
       "primitives[2].picks[1].corner: missing (required)"},
      {"\"role\": \"top\"", "\"role\": \"side\"",
       "primitives[2].picks[1].role: unknown role 'side'"},
      {"\"role\": \"top\"", "\"role\": \"floor_edge\"",
       "primitives[2].picks[1].role: a box has no 'floor_edge' picks"},
      {"\"role\": \"floor_edge\"", "\"role\": \"corner\"",
       "primitives[1].picks[0].role: a wall has no 'corner' picks"},
      {"[-0.5, 1, -0.2]", "[0, 0, 0]", "primitives[2].picks[1].dir: zero direction"},
      {"[-0.5, 1, -0.2]", "[-0.5, 1]",
       "primitives[2].picks[1].dir: expected an array of 3 numbers"},
      {", \"dir\": [0.2, 1, 0.1]", "", "primitives[3].picks[0].dir: missing (required)"},
      {"\"picks\": [{\"role\": \"floor_edge\", \"dir\": [0, 1, -0.5]}]", "\"picks\": 1",
       "primitives[1].picks: expected an array"},
      {"\"axis\": \"Y\"", "\"axis\": \"Z\"", "primitives[1].axis: unknown wall axis 'Z'"},
      {", \"axis\": \"Y\"", "", "primitives[1].axis: missing (required)"},
      {"\"material\": 1, \"axis\"", "\"material\": 2, \"axis\"",
       "primitives[1].material: expected an index into materials (0..1), got 2"},
      {"\"material\": 0}", "\"material\": -1}",
       "primitives[0].material: expected an index into materials (0..1), got -1"},
      {"\"id\": 3, \"kind\": \"box\"", "\"id\": 2, \"kind\": \"box\"",
       "primitives[2].id: duplicate id 2"},
      {"\"support\": {\"kind\": \"floor\"},", "", "primitives[2].support: missing (required)"},
      {"{\"kind\": \"floor\"}", "{\"kind\": \"attic\"}",
       "primitives[2].support.kind: unknown support 'attic'"},
      {"{\"kind\": \"floor\"}", "{\"kind\": \"wall\", \"id\": 2}",
       "primitives[2].support.kind: a box rests on the floor or on a box_top, not on a wall"},
      {"{\"kind\": \"floor\"}", "{\"kind\": \"box_top\", \"id\": 3}",
       "primitives[2].support.id: a box cannot rest on itself"},
      {"{\"kind\": \"floor\"}", "{\"kind\": \"box_top\"}",
       "primitives[2].support.id: missing (required)"},
      {"\"kind\": \"wall\", \"id\": 2", "\"kind\": \"wall\", \"id\": 3",
       "primitives[3].support.id: primitive 3 is a box, expected a wall"},
      {"\"kind\": \"wall\", \"id\": 2", "\"kind\": \"wall\", \"id\": 99",
       "primitives[3].support.id: no primitive with id 99"},
      {"\"kind\": \"wall\", \"id\": 2}", "\"kind\": \"ceiling\"}",
       "primitives[3].support.kind: the project has no ceiling"},
      {"{\"wall\": 2}", "{\"wall\": 3}",
       "primitives[2].snaps[0].wall: primitive 3 is a box, expected a wall"},
      {"{\"wall\": 2}", "{\"wall\": 9}", "primitives[2].snaps[0].wall: no primitive with id 9"},
      {"{\"wall\": 2}", "{\"wall\": 2}, {\"wall\": 2}",
       "primitives[2].snaps[1].wall: a second snap on a wall of axis Y (at most one per axis)"},
      {"\"snaps\": [{\"wall\": 2}]", "\"snaps\": {\"wall\": 2}",
       "primitives[2].snaps: expected an array"},
      {"{\"id\": 1, \"kind\": \"floor\", \"material\": 0}",
       "{\"id\": 1, \"kind\": \"floor\", \"material\": 0}, {\"id\": 8, \"kind\": \"floor\"}",
       "primitives[1].kind: a second floor (a room has one)"},
  };
  const fs::path file = test::outputDir() / "room.relume.json";
  // The same document as format 2 gives the same errors (its room mesh and probe spellings are
  // tested in project_format_test.cpp).
  const std::string version2 = replaced(kValid, "\"format_version\": 1", "\"format_version\": 2");
  for (const std::string& valid : {kValid, version2}) {
    for (const Malformed& c : cases) {
      if (valid == version2 && std::string(c.from).find("format_version") != std::string::npos) {
        continue;
      }
      writeText(file, replaced(valid, c.from, c.to));
      Expected<Project> loaded = loadProject(file);
      ASSERT_FALSE(loaded) << "accepted: " << c.to;
      EXPECT_EQ(loaded.error().message.rfind(file.string() + ": " + c.message, 0), 0u)
          << "got: " << loaded.error().message << "\nwanted: " << c.message;
    }
  }
  writeText(file, "[1, 2]");
  Expected<Project> loaded = loadProject(file);
  ASSERT_FALSE(loaded);
  EXPECT_EQ(loaded.error().message, file.string() + ": top level: expected an object, got array");
}

TEST(Project, SaveNeverLeavesAHalfWrittenFile) {
  const fs::path dir = test::outputDir();
  const Project project = fullProject(dir);

  // Into a missing folder: an Error, no folder made, nothing left behind.
  Status status = saveProject(project, dir / "missing" / "p.relume.json");
  EXPECT_FALSE(status);
  EXPECT_NE(status.message().find("does not exist"), std::string::npos) << status.message();
  EXPECT_FALSE(fs::exists(dir / "missing"));
  EXPECT_TRUE(fs::is_empty(dir));

  // A save that fails over an existing project leaves it as it was, and no temporary beside it.
  const fs::path file = dir / "room.relume.json";
  ASSERT_TRUE(saveProject(project, file));
  const std::string before = readText(file);
  Project broken = project;
  broken.primitives[1].id = broken.primitives[0].id;
  EXPECT_FALSE(saveProject(broken, file));
  broken = project;
  broken.lines[1].b.y = std::nan("");
  status = saveProject(broken, file);
  EXPECT_FALSE(status);
  EXPECT_NE(status.message().find("lines[1].b: expected a finite number"), std::string::npos)
      << status.message();
  broken = project;
  broken.lines[1].id = broken.lines[0].id;
  status = saveProject(broken, file);
  EXPECT_NE(status.message().find("lines[1].id: duplicate id 3"), std::string::npos)
      << status.message();
  EXPECT_EQ(readText(file), before);
  int entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(Project, DocumentedExampleLoads) {
  // The example in docs/project-format.md is the first ```json block after "## Example".
  const std::string doc = readText(test::samplePath("../docs/project-format.md"));
  const size_t heading = doc.find("## Example");
  ASSERT_NE(heading, std::string::npos);
  const size_t begin = doc.find("```json\n", heading);
  ASSERT_NE(begin, std::string::npos);
  const size_t end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const fs::path file = test::outputDir() / "example.relume.json";
  writeText(file, doc.substr(begin + 8, end - begin - 8));
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(loaded->probe.path, file.parent_path() / "probes" / "interior.exr");
  EXPECT_EQ(loaded->lines.size(), 2u);
  ASSERT_TRUE(loaded->scale.has_value());
  EXPECT_EQ(loaded->scale->kind, ScaleKind::kTwoPoints);
  ASSERT_EQ(loaded->materials.size(), 4u);
  EXPECT_EQ(loaded->materials[3].name, "furniture");
  ASSERT_EQ(loaded->primitives.size(), 4u);
  const Primitive& bed = loaded->primitives[3];
  EXPECT_EQ(bed.kind, PrimitiveKind::kBox);
  EXPECT_EQ(bed.snaps, std::vector<WallSnap>{{1}});
  ASSERT_EQ(bed.picks.size(), 3u);
  EXPECT_EQ(bed.picks[2].role, PickRole::kTop);
  EXPECT_EQ(bed.picks[2].corner, 3);
  // The picks are what the prose says: the bed's base corner 1 at (-1.2, 0.8, 0) seen from the
  // probe 1.3 m up.
  EXPECT_NEAR(glm::length(glm::normalize(glm::dvec3(-1.2, 0.8, -1.3)) - bed.picks[1].dir), 0.0,
              1e-15);
}

TEST(Project, AutosavePathSitsBesideTheProject) {
  EXPECT_EQ(autosavePath("/x/room.relume.json"), fs::path("/x/room.relume.autosave.json"));
  EXPECT_EQ(autosavePath("/x/room"), fs::path("/x/room.autosave.json"));
  EXPECT_EQ(autosavePath("room.json"), fs::path("room.autosave.json"));
}

TEST(Project, LoadNewestPrefersANewerParsingAutosave) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "room.relume.json";
  const fs::path autosave = autosavePath(file);
  Project saved = fullProject(dir);
  saved.view.camera.yaw_deg = 1.0f;
  Project autosaved = saved;
  autosaved.view.camera.yaw_deg = 2.0f;
  ASSERT_TRUE(saveProject(saved, file));

  fs::path used;
  Expected<Project> loaded = loadNewest(file, &used);  // no autosave yet
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(used, file);

  // Times set explicitly, 10 s apart, so the test does not depend on the clock's resolution.
  ASSERT_TRUE(saveProject(autosaved, autosave));
  const auto t = fs::last_write_time(file);
  fs::last_write_time(autosave, t + std::chrono::seconds(10));
  loaded = loadNewest(file, &used);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(used, autosave);
  EXPECT_TRUE(*loaded == autosaved);

  fs::last_write_time(autosave, t - std::chrono::seconds(10));  // older: the project wins
  loaded = loadNewest(file, &used);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(used, file);
  EXPECT_TRUE(*loaded == saved);

  writeText(autosave, "{\"format_version\": 1, \"probe\": ");  // newer but broken
  fs::last_write_time(autosave, t + std::chrono::seconds(10));
  std::vector<std::string> warnings;
  loaded = loadNewest(file, &used, &warnings);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(used, file);
  EXPECT_TRUE(*loaded == saved);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("autosave not used"), std::string::npos) << warnings[0];

  // Only the autosave exists (the project was never saved, or was lost).
  ASSERT_TRUE(saveProject(autosaved, autosave));
  fs::remove(file);
  loaded = loadNewest(file, &used);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(used, autosave);
}

// The imported room mesh and the radiometry settings: an exact round trip, the mesh path written
// relative to the project's folder, and a bad value named by its JSON path.
TEST(Project, RoomMeshAndRadiometryRoundTripWithARelativeMeshPath) {
  const fs::path dir = test::outputDir();
  Project project;
  project.probe.path = dir / "probe.exr";
  const ProjectRoomMesh mesh = exampleRoomMesh(dir);
  project.room_mesh = mesh;
  project.radiometry = exampleRadiometry();
  const fs::path file = dir / "room.relume.json";
  ASSERT_TRUE(saveProject(project, file)) << saveProject(project, file).message();
  EXPECT_NE(readText(file).find("\"path\": \"scans/room.obj\""), std::string::npos)
      << readText(file);
  // Format 2: the probe's orientation in the mesh is an object, as the probe's own.
  EXPECT_NE(readText(file).find("\"probe_orientation\": {\n      \"yaw_deg\": 12.5,\n      "
                                "\"pitch_deg\": -3.0,\n      \"roll_deg\": 0.1\n    }"),
            std::string::npos)
      << readText(file);
  EXPECT_EQ(readText(file).find("probe_yaw_deg"), std::string::npos);
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_TRUE(loaded->room_mesh.has_value());
  EXPECT_EQ(loaded->room_mesh->path, fs::absolute(mesh.path).lexically_normal());
  EXPECT_TRUE(*loaded->room_mesh == mesh);
  EXPECT_TRUE(loaded->radiometry == project.radiometry);
  EXPECT_TRUE(*loaded == project);

  // Without a mesh: none is written and none comes back; the defaults round trip too.
  project.room_mesh.reset();
  project.radiometry = {};
  ASSERT_TRUE(saveProject(project, file));
  EXPECT_EQ(readText(file).find("room_mesh"), std::string::npos);
  loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_FALSE(loaded->room_mesh.has_value());
  EXPECT_TRUE(loaded->radiometry == RadiometrySettings{});
}

TEST(Project, WorldFromProbeIsTheRightHandedYawPitchRoll) {
  ProjectRoomMesh mesh;
  const auto near = [](const glm::dvec3& a, const glm::dvec3& b) {
    return glm::length(a - b) < 1e-12;
  };
  EXPECT_TRUE(near(mesh.worldFromProbe() * glm::dvec3(0, 1, 0), {0, 1, 0}));
  mesh.probe_yaw_deg = 90.0;  // forward +Y turns right, towards +X
  EXPECT_TRUE(near(mesh.worldFromProbe() * glm::dvec3(0, 1, 0), {1, 0, 0}));
  mesh.probe_yaw_deg = 0.0;
  mesh.probe_pitch_deg = 90.0;  // forward turns up
  EXPECT_TRUE(near(mesh.worldFromProbe() * glm::dvec3(0, 1, 0), {0, 0, 1}));
  mesh.probe_pitch_deg = 0.0;
  mesh.probe_roll_deg = 90.0;  // up turns towards +X
  EXPECT_TRUE(near(mesh.worldFromProbe() * glm::dvec3(0, 0, 1), {1, 0, 0}));
  // The order: roll first, then pitch, then yaw.
  mesh = {};
  mesh.probe_yaw_deg = 90.0;
  mesh.probe_pitch_deg = 90.0;
  EXPECT_TRUE(near(mesh.worldFromProbe() * glm::dvec3(0, 1, 0), {0, 0, 1}));
  EXPECT_TRUE(near(mesh.worldFromProbe() * glm::dvec3(1, 0, 0), {0, -1, 0}));
  mesh.probe_roll_deg = 33.0;
  const glm::dmat3 r = mesh.worldFromProbe();
  const glm::dmat3 should_be_identity = glm::transpose(r) * r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(should_be_identity[i][j], i == j ? 1.0 : 0.0, 1e-12);
  }
}

TEST(Project, BadRoomMeshAndRadiometryValuesNameTheField) {
  const fs::path file = test::outputDir() / "bad.relume.json";
  const std::string head = "\"format_version\": 1,";
  const struct {
    std::string insert, expected;
  } cases[] = {
      {R"("radiometry": {"rays_per_patch": 0},)", "radiometry.rays_per_patch: must be >= 1"},
      {R"("radiometry": {"patch_area_m2": -1},)", "radiometry.patch_area_m2: must be > 0"},
      {R"("radiometry": {"patch_area_m2": 0.01, "min_patch_area_m2": 0.02},)",
       "radiometry.min_patch_area_m2: must be <= patch_area_m2"},
      {R"("radiometry": {"max_iterations": 0},)", "radiometry.max_iterations: must be >= 1"},
      {R"("radiometry": {"light_count": -2},)", "radiometry.light_count: must be >= 0"},
      {R"("radiometry": {"light_flux_fraction": 1.5},)",
       "radiometry.light_flux_fraction: must be in (0, 1]"},
      {R"("radiometry": {"volume_resolution": 1},)", "radiometry.volume_resolution: must be >= 2"},
      {R"("radiometry": {"volume_rays": 8},)", "radiometry.volume_rays: must be >= 16"},
      {R"("radiometry": {"rays_per_patch": 1.5},)",
       "radiometry.rays_per_patch: expected an integer"},
      {R"("radiometry": [],)", "radiometry: expected an object"},
      {R"("room_mesh": {"path": "r.obj", "metres_per_unit": 0},)",
       "room_mesh.metres_per_unit: must be > 0"},
      {R"("room_mesh": {"metres_per_unit": 1},)", "room_mesh.path: missing (required)"},
      {R"("room_mesh": {"path": ""},)", "room_mesh.path: empty path"},
      {R"("room_mesh": {"path": "r.obj", "flip_faces": 1},)",
       "room_mesh.flip_faces: expected true or false"},
      {R"("room_mesh": {"path": "r.obj", "probe_centre": [0, 1]},)",
       "room_mesh.probe_centre: expected an array of 3 numbers"},
      {R"("room_mesh": {"path": "r.obj", "probe_centre": [0, 1e308, 1]},)",
       "room_mesh.probe_centre: more than 100 km from the origin: not a room in metres"},
      {R"("room_mesh": {"path": "r.obj", "probe_yaw_deg": "north"},)",
       "room_mesh.probe_yaw_deg: expected a number"},
      // Format 2 (the version replaced below): the orientation as an object.
      {R"("format_version": 2, "room_mesh": {"path": "r.obj", "probe_orientation": {"roll_deg": []}},)",
       "room_mesh.probe_orientation.roll_deg: expected a number"},
      {R"("format_version": 2, "room_mesh": {"path": "r.obj", "probe_orientation": 3},)",
       "room_mesh.probe_orientation: expected an object"},
  };
  for (const auto& c : cases) {
    const bool version2 = c.insert.rfind("\"format_version\": 2", 0) == 0;
    writeText(file, replaced(kValid, head, version2 ? c.insert : head + c.insert));
    Expected<Project> loaded = loadProject(file);
    ASSERT_FALSE(loaded) << c.insert;
    EXPECT_NE(loaded.error().message.find(c.expected), std::string::npos)
        << c.insert << " -> " << loaded.error().message;
    EXPECT_NE(loaded.error().message.find(file.string()), std::string::npos);
  }

  // saveProject refuses what would not load back.
  Project project;
  project.probe.path = file.parent_path() / "probe.exr";
  project.radiometry.volume_rays = 3;
  Status saved = saveProject(project, file);
  ASSERT_FALSE(saved);
  EXPECT_NE(saved.message().find("radiometry.volume_rays"), std::string::npos) << saved.message();
  project.radiometry = {};
  project.room_mesh = ProjectRoomMesh{};
  saved = saveProject(project, file);
  ASSERT_FALSE(saved);
  EXPECT_NE(saved.message().find("room_mesh.path"), std::string::npos) << saved.message();
  project.room_mesh->path = "r.obj";
  project.room_mesh->metres_per_unit = std::nan("");
  saved = saveProject(project, file);
  ASSERT_FALSE(saved);
  EXPECT_NE(saved.message().find("room_mesh.metres_per_unit"), std::string::npos)
      << saved.message();
}

}  // namespace
}  // namespace relume
