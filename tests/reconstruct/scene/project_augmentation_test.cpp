// The augmentation in the project file (format 3, docs/project-format.md "augmentation"): the
// objects (an imported file, a sphere, a box) and the render settings round-trip exactly, with
// only the members each source kind uses written and the file path relative to the project's
// folder; every bad value is refused naming its member and what it got, on load and on save.
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reconstruct/scene/project.h"
#include "support/project_examples.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

const auto& writeText = test::writeBytes;
const auto& readText = test::readBytes;

std::set<std::string> keysOf(const Json& object) {
  std::set<std::string> keys;
  for (const auto& item : object.items()) keys.insert(item.key());
  return keys;
}

TEST(ProjectAugmentation, RoundTripsExactlyWithTheFilePathRelative) {
  const fs::path dir = test::outputDir();
  fs::create_directories(dir / "projects");
  Project project;
  project.probe.path = dir / "probe.exr";
  project.augmentation = test::exampleAugmentation(dir);
  const fs::path file = dir / "projects" / "objects.relume.json";
  ASSERT_TRUE(saveProject(project, file)) << saveProject(project, file).message();
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(warnings.empty());
  EXPECT_TRUE(loaded->augmentation == project.augmentation);
  EXPECT_TRUE(*loaded == project);
  // The path is absolute in memory, relative in the file.
  EXPECT_EQ(loaded->augmentation.objects[0].source.path, dir / "furniture" / "armchair.obj");
  const std::string text = readText(file);
  const Json saved = Json::parse(text);
  const Json& objects = saved["augmentation"]["objects"];
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0]["source"]["path"], "../furniture/armchair.obj");
  // Only the members a kind uses.
  EXPECT_EQ(keysOf(objects[0]["source"]),
            (std::set<std::string>{"kind", "path", "metres_per_unit", "up"}));
  EXPECT_EQ(keysOf(objects[1]["source"]), (std::set<std::string>{"kind", "radius_m", "albedo"}));
  EXPECT_EQ(keysOf(objects[2]["source"]), (std::set<std::string>{"kind", "size_m", "albedo"}));
  EXPECT_EQ(keysOf(objects[0]),
            (std::set<std::string>{"name", "source", "position_m", "yaw_deg", "scale"}));
  EXPECT_EQ(objects[0]["source"]["up"], "y");
  EXPECT_EQ(objects[1]["source"]["albedo"], Json::parse("[0.18, 0.5, 0.9]"));  // shortest floats
  EXPECT_EQ(saved["augmentation"]["settings"],
            Json::parse(R"({"lights": 8, "mode": "fast", "shadow_scale": 1})"));
  // Saving what was loaded writes the same bytes.
  const fs::path again = dir / "projects" / "again.relume.json";
  ASSERT_TRUE(saveProject(*loaded, again));
  EXPECT_EQ(readText(again), text);
}

TEST(ProjectAugmentation, AnEmptyAugmentationIsWrittenWithItsSettings) {
  const fs::path file = test::outputDir() / "empty.relume.json";
  Project project;
  project.probe.path = file.parent_path() / "p.exr";
  ASSERT_TRUE(saveProject(project, file));
  const Json saved = Json::parse(readText(file));
  EXPECT_EQ(saved["augmentation"],
            Json::parse(R"({"objects": [], "settings": {"lights": -1, "mode": "accurate",
                                                 "shadow_scale": 0}})"));
  // A format-3 file without the member: no objects, the default settings.
  writeText(file, R"({"format_version": 3, "probe": {"path": "p.exr", "mapping": "equirect"}})");
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_TRUE(loaded->augmentation == Augmentation{});
}

// A member another kind uses is known (no warning) but not read: a sphere keeps its default size.
TEST(ProjectAugmentation, AnotherKindsMembersAreIgnoredWithoutWarning) {
  const fs::path file = test::outputDir() / "sphere.relume.json";
  writeText(file, R"({"format_version": 3, "probe": {"path": "p.exr", "mapping": "equirect"},
    "augmentation": {"objects": [{"name": "ball", "position_m": [0, 0, 0],
      "source": {"kind": "sphere", "radius_m": 0.3, "size_m": [1, 2, 3], "path": "x.obj",
                 "colour": [1, 1, 1]}}]}})");
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(warnings, (std::vector<std::string>{
                          file.string() +
                          ": augmentation.objects[0].source.colour: unknown field, ignored"}));
  const ObjectSource& source = loaded->augmentation.objects[0].source;
  EXPECT_EQ(source.kind, ObjectSource::Kind::kSphere);
  EXPECT_EQ(source.radius_m, 0.3);
  EXPECT_EQ(source.size_m, ObjectSource{}.size_m);
  EXPECT_TRUE(source.path.empty());
  EXPECT_EQ(loaded->augmentation.objects[0].scale, 1.0);
  EXPECT_EQ(loaded->augmentation.objects[0].yaw_deg, 0.0);
}

// One valid document; each case replaces a piece of it and names the error.
const char* const kValid = R"({"format_version": 3,
  "probe": {"path": "p.exr", "mapping": "equirect"},
  "augmentation": {
    "objects": [
      {"name": "chair", "source": {"kind": "file", "path": "chair.obj", "metres_per_unit": 0.01,
                                   "up": "y"},
       "position_m": [0.5, 0.25, 0], "yaw_deg": 30, "scale": 1},
      {"name": "ball", "source": {"kind": "sphere", "radius_m": 0.2, "albedo": [0.5, 0.5, 0.5]},
       "position_m": [1, 0, 0.75]},
      {"name": "crate", "source": {"kind": "box", "size_m": [0.5, 0.4, 0.3]},
       "position_m": [-1, 0, 0], "scale": 2}
    ],
    "settings": {"lights": 16, "mode": "accurate"}
  }
})";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(ProjectAugmentation, BadValuesAreRefusedNamingTheMember) {
  const fs::path file = test::outputDir() / "objects.relume.json";
  writeText(file, kValid);
  Expected<Project> valid = loadProject(file);
  ASSERT_TRUE(valid) << valid.error().message;
  ASSERT_EQ(valid->augmentation.objects.size(), 3u);
  EXPECT_EQ(valid->augmentation.objects[0].source.path, file.parent_path() / "chair.obj");

  const struct {
    const char *from, *to, *message;
  } cases[] = {
      {"\"scale\": 2", "\"scale\": -1", "augmentation.objects[2].scale: must be > 0, got -1"},
      {"\"scale\": 2", "\"scale\": 0", "augmentation.objects[2].scale: must be > 0, got 0"},
      {"\"scale\": 2", "\"scale\": \"2\"",
       "augmentation.objects[2].scale: expected a number, got string"},
      {"\"radius_m\": 0.2", "\"radius_m\": 0",
       "augmentation.objects[1].source.radius_m: must be > 0, got 0"},
      {"\"radius_m\": 0.2, ", "", "augmentation.objects[1].source.radius_m: missing (required)"},
      {"[0.5, 0.4, 0.3]", "[0.5, 0, 0.3]",
       "augmentation.objects[2].source.size_m: must be > 0 in each axis, got [0.5,0,0.3]"},
      {"[0.5, 0.4, 0.3]", "[0.5, 0.4]",
       "augmentation.objects[2].source.size_m: expected an array of 3 numbers"},
      {"\"size_m\": [0.5, 0.4, 0.3]", "\"size\": 1",
       "augmentation.objects[2].source.size_m: missing (required)"},
      {"[0.5, 0.5, 0.5]", "[1.5, 0.5, 0.5]",
       "augmentation.objects[1].source.albedo: expected linear albedo components in [0, 1], got "
       "[1.5,0.5,0.5]"},
      {"[0.5, 0.5, 0.5]", "[0.5, -0.1, 0.5]",
       "augmentation.objects[1].source.albedo: expected linear albedo components in [0, 1]"},
      {"\"kind\": \"sphere\"", "\"kind\": \"cone\"",
       "augmentation.objects[1].source.kind: unknown kind 'cone' (expected file, sphere or box)"},
      {"\"up\": \"y\"", "\"up\": \"x\"",
       "augmentation.objects[0].source.up: unknown up axis 'x' (expected z or y)"},
      {"\"metres_per_unit\": 0.01", "\"metres_per_unit\": -0.01",
       "augmentation.objects[0].source.metres_per_unit: must be > 0, got -0.01"},
      {"\"path\": \"chair.obj\", ", "", "augmentation.objects[0].source.path: missing (required)"},
      {"\"path\": \"chair.obj\"", "\"path\": \"\"",
       "augmentation.objects[0].source.path: empty path"},
      {"{\"kind\": \"box\", \"size_m\": [0.5, 0.4, 0.3]}", "\"box\"",
       "augmentation.objects[2].source: expected an object, got string"},
      {"\"position_m\": [1, 0, 0.75]", "\"position_m\": [1, 1e9, 0.75]",
       "augmentation.objects[1].position_m: more than 100 km from the origin"},
      {"\"position_m\": [1, 0, 0.75]", "\"position_m\": [1, null, 0.75]",
       "augmentation.objects[1].position_m: expected an array of 3 numbers"},
      {"\"albedo\": [0.5, 0.5, 0.5]},\n       \"position_m\": [1, 0, 0.75]",
       "\"albedo\": [0.5, 0.5, 0.5]}", "augmentation.objects[1].position_m: missing (required)"},
      {"\"yaw_deg\": 30", "\"yaw_deg\": [30]",
       "augmentation.objects[0].yaw_deg: expected a number, got array"},
      {"\"name\": \"crate\"", "\"name\": \"ball\"",
       "augmentation.objects[2].name: duplicate name 'ball' (also objects[1])"},
      {"\"name\": \"chair\"", "\"name\": \"\"",
       "augmentation.objects[0].name: empty name (an object needs one)"},
      {"\"name\": \"chair\", ", "", "augmentation.objects[0].name: missing (required)"},
      {"\"name\": \"chair\"", "\"name\": 7",
       "augmentation.objects[0].name: expected a string, got a number"},
      {"\"mode\": \"accurate\"", "\"mode\": \"slow\"",
       "augmentation.settings.mode: unknown mode 'slow' (expected fast or accurate)"},
      {"\"lights\": 16", "\"lights\": -2",
       "augmentation.settings.lights: must be >= -1 (-1: every important light)"},
      {"\"lights\": 16", "\"lights\": 1.5",
       "augmentation.settings.lights: expected an integer, got a number"},
      {"\"lights\": 16", "\"lights\": 16, \"shadow_scale\": 5",
       "augmentation.settings.shadow_scale: must be 0 to 4 (the shadow layer's pixel in the "
       "view's; "
       "0 automatic)"},
      {"\"settings\": {", "\"settings\": 3, \"x\": {",
       "augmentation.settings: expected an object, got a number"},
      {"\"objects\": [", "\"objects\": {\"a\": 1}, \"x\": [",
       "augmentation.objects: expected an array, got object"},
      {"\"augmentation\": {", "\"augmentation\": [], \"x\": {",
       "augmentation: expected an object, got array"},
  };
  for (const auto& c : cases) {
    writeText(file, replaced(kValid, c.from, c.to));
    Expected<Project> loaded = loadProject(file);
    ASSERT_FALSE(loaded) << "accepted: " << c.to;
    EXPECT_EQ(loaded.error().message.rfind(file.string() + ": " + c.message, 0), 0u)
        << "got: " << loaded.error().message << "\nwanted: " << c.message;
  }
}

// saveProject checks what it writes through the reader: an object that would not load back is
// refused, naming the member, and nothing is written.
TEST(ProjectAugmentation, SaveRefusesWhatWouldNotLoadBack) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "refused.relume.json";
  std::error_code ec;
  fs::remove(file, ec);
  Project base;
  base.probe.path = dir / "p.exr";
  base.augmentation = test::exampleAugmentation(dir);
  const auto refusal = [&](auto edit) {
    Project project = base;
    edit(project.augmentation);
    const Status saved = saveProject(project, file);
    EXPECT_EQ(fs::exists(file), saved.ok());
    return saved.ok() ? std::string("saved") : saved.message();
  };
  const std::string prefix = "cannot write '" + file.string() + "': ";
  EXPECT_EQ(refusal([](Augmentation& a) { a.objects[2].scale = -1.0; }),
            prefix + "augmentation.objects[2].scale: must be > 0, got -1.0");
  EXPECT_EQ(refusal([](Augmentation& a) { a.objects[1].name = "crate"; }),
            prefix + "augmentation.objects[2].name: duplicate name 'crate' (also objects[1])");
  EXPECT_EQ(refusal([](Augmentation& a) { a.objects[1].source.radius_m = 0.0; }),
            prefix + "augmentation.objects[1].source.radius_m: must be > 0, got 0.0");
  EXPECT_EQ(refusal([](Augmentation& a) {
              a.objects[0].position_m.y = std::numeric_limits<double>::quiet_NaN();
            }),
            prefix + "augmentation.objects[0].position_m: expected a finite number");
  EXPECT_EQ(refusal([](Augmentation& a) { a.objects[0].source.path.clear(); }),
            prefix + "augmentation.objects[0].source.path: empty path");
  EXPECT_EQ(refusal([](Augmentation& a) { a.objects[2].source.albedo.g = 2.0f; }),
            prefix +
                "augmentation.objects[2].source.albedo: expected linear albedo components in "
                "[0, 1], got [0.25,2.0,1.0]");
  EXPECT_EQ(refusal([](Augmentation& a) { a.settings.lights = -5; }),
            prefix + "augmentation.settings.lights: must be >= -1 (-1: every important light)");
  EXPECT_EQ(refusal([](Augmentation&) {}), "saved");
}

}  // namespace
}  // namespace relume
