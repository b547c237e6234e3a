// Format version 3 of the project file and its field table (reconstruct/scene/project_fields.h,
// docs/project-format.md): every member the table declares is written, read back and documented;
// version-1 files (the committed sample, a room mesh with the flat orientation) open and migrate
// to version 3 unchanged; a probe source not yet resolved round-trips; unknown members warn per
// version (an augmentation in a version-2 file); a file from the future is refused naming the
// file and the version. The augmentation's own round trips and errors:
// project_augmentation_test.cpp.
#include <functional>
#include <regex>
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

// `project` as if it had been read from a file of `version` (saveProject ignores the member).
Project asVersion(Project project, int version) {
  project.format_version = version;
  return project;
}

// Every member different from its default, so that a member the reader skipped shows.
Project everyMemberSet(const fs::path& dir) {
  Project p = test::fullProject(dir);
  p.room_mesh = test::exampleRoomMesh(dir);
  p.radiometry = test::exampleRadiometry();
  p.augmentation = test::exampleAugmentation(dir);
  return p;
}

// The members of `root` at a table path ("primitives[i].picks[k].dir"): each as its parent
// object and key, for every element of the arrays on the way.
void membersAt(Json& node, const std::string& path,
               std::vector<std::pair<Json*, std::string>>& out) {
  const size_t dot = path.find('.');
  std::string head = path.substr(0, dot);
  const bool array = head.size() > 3 && head[head.size() - 3] == '[';  // "lines[i]"
  if (array) head.resize(head.size() - 3);
  if (!node.is_object() || !node.contains(head)) return;
  if (dot == std::string::npos) {
    out.emplace_back(&node, head);
    return;
  }
  const std::string rest = path.substr(dot + 1);
  if (!array) {
    membersAt(node[head], rest, out);
    return;
  }
  for (Json& item : node[head]) membersAt(item, rest, out);
}

// "primitives[3].picks[0].dir" -> "primitives[i].picks[k].dir", the table's spelling.
std::string tablePath(std::string field) {
  const std::regex index(R"(\[[0-9]+\])");
  field = std::regex_replace(field, index, "[i]", std::regex_constants::format_first_only);
  return std::regex_replace(field, index, "[k]");
}

TEST(ProjectFormat, EveryTableMemberIsWrittenAndReadBack) {
  const fs::path dir = test::outputDir();
  const Project project = everyMemberSet(dir);
  const fs::path file = dir / "every.relume.json";
  ASSERT_TRUE(saveProject(project, file)) << saveProject(project, file).message();
  Expected<Project> loaded = loadProject(file);
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_TRUE(*loaded == project);
  const Json saved = Json::parse(readText(file));

  const std::vector<ProjectFieldInfo> fields = projectFieldInfo(kProjectFormatVersion);
  ASSERT_GT(fields.size(), 60u);
  for (const ProjectFieldInfo& field : fields) {
    // Written: the saved file has the member.
    Json without = saved;
    std::vector<std::pair<Json*, std::string>> members;
    membersAt(without, field.path, members);
    ASSERT_FALSE(members.empty()) << field.path << " is not written";
    // Read: without it, the project is refused naming it (required) or reads differently.
    for (auto& [parent, key] : members) parent->erase(key);
    const fs::path cut = dir / "cut.relume.json";
    writeText(cut, without.dump(2));
    Expected<Project> partial = loadProject(cut);
    if (field.required) {
      ASSERT_FALSE(partial) << field.path << " is required but was not missed";
      const std::string& message = partial.error().message;
      const std::string prefix = cut.string() + ": ";
      ASSERT_EQ(message.rfind(prefix, 0), 0u) << message;
      const std::string named = message.substr(prefix.size(), message.rfind(": ") - prefix.size());
      EXPECT_EQ(tablePath(named), field.path) << message;
      EXPECT_NE(message.find("missing (required)"), std::string::npos) << message;
    } else {
      ASSERT_TRUE(partial) << field.path << ": " << partial.error().message;
      EXPECT_FALSE(*partial == project) << field.path << " is written but not read";
    }
  }
  // The table's members are all the file has: nothing is written that it does not declare.
  std::set<std::string> declared;
  for (const ProjectFieldInfo& field : fields) declared.insert(field.path);
  std::function<void(const Json&, const std::string&)> walk = [&](const Json& node,
                                                                  const std::string& path) {
    for (const auto& item : node.items()) {
      const std::string p = (path.empty() ? "" : path + ".") + item.key();
      EXPECT_TRUE(declared.count(p)) << p << " is written but not in the table";
      const Json& value = item.value();
      if (value.is_object()) walk(value, p);
      if (value.is_array() && !value.empty() && value[0].is_object()) {
        const std::string element = p + (p.find('[') == std::string::npos ? "[i]" : "[k]");
        for (const Json& e : value) walk(e, element);
      }
    }
  };
  walk(saved, "");
}

TEST(ProjectFormat, EveryTableMemberIsDocumented) {
  const std::string doc = readText(test::samplePath("../docs/project-format.md"));
  for (int version = 1; version <= kProjectFormatVersion; ++version) {
    for (const ProjectFieldInfo& field : projectFieldInfo(version)) {
      EXPECT_NE(doc.find("`" + field.path + "`"), std::string::npos)
          << field.path << " (format " << version << ") is not in docs/project-format.md";
    }
  }
  EXPECT_TRUE(projectFieldInfo(0).empty());
  EXPECT_TRUE(projectFieldInfo(kProjectFormatVersion + 1).empty());
}

TEST(ProjectFormat, RoomMeshOrientationIsFlatInVersion1AndAnObjectInVersion2) {
  const auto keys = [](int version) {
    std::set<std::string> paths;
    for (const ProjectFieldInfo& f : projectFieldInfo(version)) paths.insert(f.path);
    return paths;
  };
  const std::set<std::string> v1 = keys(1), v2 = keys(2);
  EXPECT_TRUE(v1.count("room_mesh.probe_yaw_deg"));
  EXPECT_FALSE(v1.count("room_mesh.probe_orientation"));
  EXPECT_FALSE(v2.count("room_mesh.probe_yaw_deg"));
  // Mirrors the probe's own orientation member for member.
  for (const char* angle : {"yaw_deg", "pitch_deg", "roll_deg"}) {
    EXPECT_TRUE(v2.count(std::string("room_mesh.probe_orientation.") + angle)) << angle;
    EXPECT_TRUE(v2.count(std::string("probe.orientation.") + angle)) << angle;
  }
}

// The sample as it was committed in format 1 (tests/fixtures/projects; the sample itself is now
// format 3, with an augmentation): it opens, and saving it writes the current format that reads
// back as the same project.
TEST(ProjectFormat, Version1SampleMigratesUnchanged) {
  const fs::path sample = test::fixturePath("projects/hotel-room-v1.relume.json");
  ASSERT_NE(readText(sample).find("\"format_version\": 1,"), std::string::npos);
  std::vector<std::string> warnings;
  Expected<Project> v1 = loadProject(sample, &warnings);
  ASSERT_TRUE(v1) << v1.error().message;
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(v1->format_version, 1);
  const fs::path file = test::outputDir() / "hotel-room.relume.json";
  ASSERT_TRUE(saveProject(*v1, file));
  const std::string text = readText(file);
  EXPECT_EQ(text.rfind("{\n  \"format_version\": 3,", 0), 0u);
  Expected<Project> v2 = loadProject(file, &warnings);
  ASSERT_TRUE(v2) << v2.error().message;
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(v2->format_version, 3);
  EXPECT_TRUE(asVersion(*v2, 1) == *v1);
  EXPECT_EQ(v2->probe, v1->probe);
  EXPECT_EQ(v2->primitives, v1->primitives);
  EXPECT_EQ(v2->lines, v1->lines);
  EXPECT_EQ(v2->scale, v1->scale);
  EXPECT_EQ(v2->materials, v1->materials);
  EXPECT_EQ(v2->view, v1->view);
  EXPECT_EQ(v2->radiometry, v1->radiometry);
  EXPECT_EQ(v2->augmentation, Augmentation{});
}

TEST(ProjectFormat, Version1RoomMeshWithFlatOrientationMigrates) {
  const fs::path fixture = test::fixturePath("projects/room-mesh-v1.relume.json");
  std::vector<std::string> warnings;
  Expected<Project> v1 = loadProject(fixture, &warnings);
  ASSERT_TRUE(v1) << v1.error().message;
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  ASSERT_TRUE(v1->room_mesh.has_value());
  const ProjectRoomMesh& mesh = *v1->room_mesh;
  EXPECT_EQ(mesh.path,
            (fixture.parent_path().parent_path() / "blender" / "room.obj").lexically_normal());
  EXPECT_EQ(mesh.metres_per_unit, 0.01);
  EXPECT_TRUE(mesh.flip_faces);
  EXPECT_EQ(mesh.probe_centre_m, glm::dvec3(0.25, -0.5, 1.25));
  EXPECT_EQ(mesh.probe_yaw_deg, 30.0);
  EXPECT_EQ(mesh.probe_pitch_deg, -4.5);
  EXPECT_EQ(mesh.probe_roll_deg, 1.5);
  EXPECT_EQ(v1->probe.mapping, ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(v1->radiometry.volume_rays, 32);

  const fs::path dir = test::outputDir() / "projects";
  fs::create_directories(dir);
  const fs::path file = dir / "room-mesh.relume.json";
  ASSERT_TRUE(saveProject(*v1, file));
  const Json saved = Json::parse(readText(file));
  EXPECT_EQ(saved["format_version"], 3);
  EXPECT_EQ(saved["room_mesh"]["probe_orientation"],
            Json::parse(R"({"yaw_deg": 30.0, "pitch_deg": -4.5, "roll_deg": 1.5})"));
  EXPECT_FALSE(saved["room_mesh"].contains("probe_yaw_deg"));
  Expected<Project> v2 = loadProject(file, &warnings);
  ASSERT_TRUE(v2) << v2.error().message;
  EXPECT_TRUE(warnings.empty());
  EXPECT_TRUE(asVersion(*v2, 1) == *v1);
  // The same mesh pose, as the rotation the radiometry uses.
  EXPECT_EQ(v2->room_mesh->worldFromProbe(), v1->room_mesh->worldFromProbe());
}

// Format 2 saves a probe that has not been resolved yet: a mapping to guess, a circle to detect,
// an automatic lat-long width; and each of them next to resolved ones.
TEST(ProjectFormat, UnresolvedProbeSourceRoundTrips) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "unresolved.relume.json";
  ProbeSource open;  // as the open dialog starts: everything automatic
  open.path = dir / "ball.exr";
  ASSERT_FALSE(open.mapping.has_value());
  ASSERT_TRUE(open.detect_circle);
  ASSERT_EQ(open.latlong_width, 0);
  ProbeSource guessed_with_circle = open;
  guessed_with_circle.circle = BallCircle{{100.5f, 99.0f}, 80.25f};
  guessed_with_circle.detect_circle = false;
  ProbeSource ball_to_detect = open;
  ball_to_detect.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball_to_detect.latlong_width = 512;
  ProbeSource inscribed = open;
  inscribed.detect_circle = false;
  for (const ProbeSource& source : {open, guessed_with_circle, ball_to_detect, inscribed}) {
    Project project;
    project.probe = source;
    ASSERT_TRUE(saveProject(project, file)) << saveProject(project, file).message();
    Expected<Project> loaded = loadProject(file);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_EQ(loaded->probe, source) << readText(file);
    EXPECT_TRUE(*loaded == project);
  }
  Project project;
  project.probe = open;
  ASSERT_TRUE(saveProject(project, file));
  const Json saved = Json::parse(readText(file));
  EXPECT_EQ(saved["probe"]["mapping"], "guess");
  EXPECT_EQ(saved["probe"]["circle"], "detect");
  EXPECT_EQ(saved["probe"]["latlong_width"], 0);

  // Only the height has no member: one that is not half the width is refused, naming it.
  project.probe.latlong_width = 1024;
  project.probe.latlong_height = 300;
  const Status refused = saveProject(project, file);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.message().find("probe.latlong_height"), std::string::npos) << refused.message();
  project.probe.latlong_height = 512;  // what resolvedSource gives: kept as the width's half
  EXPECT_TRUE(saveProject(project, file));
}

// The automatic spellings are format 2's: a format-1 file with them is refused as before.
TEST(ProjectFormat, Version1RefusesTheVersion2Spellings) {
  const fs::path file = test::outputDir() / "v1.relume.json";
  const std::string head = R"({"format_version": VERSION, "probe": {"path": "p.exr", )";
  const struct {
    std::string probe, v1_error;
  } cases[] = {
      {R"("mapping": "guess"}})", "probe.mapping: unknown mapping 'guess' (expected equirect"},
      {R"("mapping": "mirrorball", "circle": "detect"}})",
       "probe.circle: expected an object, got string"},
      {R"("mapping": "mirrorball", "latlong_width": 0}})",
       "probe.latlong_width: expected a width in [1, 65536]"},
  };
  for (const auto& c : cases) {
    std::string text = head + c.probe;
    writeText(file, std::regex_replace(text, std::regex("VERSION"), "1"));
    Expected<Project> loaded = loadProject(file);
    ASSERT_FALSE(loaded) << c.probe;
    EXPECT_EQ(loaded.error().message.rfind(file.string() + ": " + c.v1_error, 0), 0u)
        << loaded.error().message;
    writeText(file, std::regex_replace(text, std::regex("VERSION"), "2"));
    loaded = loadProject(file);
    EXPECT_TRUE(loaded) << c.probe << ": " << loaded.error().message;
  }
  // Format 2's own errors say what it takes.
  const std::pair<const char*, const char*> bad[] = {
      {R"("mapping": "fisheye"}})",
       "probe.mapping: unknown mapping 'fisheye' (expected guess, equirect, mirrorball, "
       "mirrorball-perspective, angular or cubecross)"},
      {R"("mapping": "guess", "circle": "find"}})",
       "probe.circle: expected \"detect\" or an object, got 'find'"},
      {R"("mapping": "guess", "latlong_width": -1}})",
       "probe.latlong_width: expected 0 (automatic) or a width in [1, 65536]"},
  };
  for (const auto& [probe, error] : bad) {
    writeText(file, std::regex_replace(head + probe, std::regex("VERSION"), "2"));
    Expected<Project> loaded = loadProject(file);
    ASSERT_FALSE(loaded) << probe;
    EXPECT_EQ(loaded.error().message, file.string() + ": " + error);
  }
}

TEST(ProjectFormat, UnknownMembersWarnNamingFileAndFieldPerVersion) {
  const fs::path file = test::outputDir() / "future.relume.json";
  // In format 2 the flat orientation is unknown (and not read); in format 1 the object is.
  writeText(file, R"({"format_version": 2, "probe": {"path": "p.exr", "mapping": "guess",
    "orientation": {"yaw_deg": 1, "tilt_deg": 2}},
    "room_mesh": {"path": "r.obj", "probe_yaw_deg": 40, "probe_orientation": {"yaw_deg": 5}}})");
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(warnings, (std::vector<std::string>{
                          file.string() + ": probe.orientation.tilt_deg: unknown field, ignored",
                          file.string() + ": room_mesh.probe_yaw_deg: unknown field, ignored"}));
  EXPECT_EQ(loaded->room_mesh->probe_yaw_deg, 5.0);
  EXPECT_EQ(loaded->probe.yaw_deg, 1.0f);

  writeText(file, R"({"format_version": 1, "probe": {"path": "p.exr", "mapping": "equirect"},
    "room_mesh": {"path": "r.obj", "probe_yaw_deg": 40, "probe_orientation": {"yaw_deg": 5}}})");
  warnings.clear();
  loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(warnings,
            (std::vector<std::string>{file.string() +
                                      ": room_mesh.probe_orientation: unknown field, ignored"}));
  EXPECT_EQ(loaded->room_mesh->probe_yaw_deg, 40.0);
}

TEST(ProjectFormat, AugmentationIsFormat3sOnly) {
  const auto has = [](int version, const std::string& path) {
    for (const ProjectFieldInfo& f : projectFieldInfo(version)) {
      if (f.path == path) return true;
    }
    return false;
  };
  for (int version : {1, 2}) {
    for (const ProjectFieldInfo& f : projectFieldInfo(version)) {
      EXPECT_NE(f.path.rfind("augmentation", 0), 0u) << f.path << " in format " << version;
    }
  }
  for (const char* path :
       {"augmentation", "augmentation.objects", "augmentation.objects[i].name",
        "augmentation.objects[i].source.kind", "augmentation.objects[i].source.path",
        "augmentation.objects[i].source.metres_per_unit", "augmentation.objects[i].source.up",
        "augmentation.objects[i].source.radius_m", "augmentation.objects[i].source.size_m",
        "augmentation.objects[i].source.albedo", "augmentation.objects[i].position_m",
        "augmentation.objects[i].yaw_deg", "augmentation.objects[i].scale",
        "augmentation.settings.lights", "augmentation.settings.mode",
        "augmentation.settings.shadow_scale"}) {
    EXPECT_TRUE(has(3, path)) << path;
  }
}

// An augmentation in a version-2 file is a member that version does not have: a warning, not
// read (the file was not written by a Relume that had objects).
TEST(ProjectFormat, AugmentationInAVersion2FileIsUnknownAndIgnored) {
  const fs::path file = test::outputDir() / "v2-objects.relume.json";
  writeText(file, R"({"format_version": 2, "probe": {"path": "p.exr", "mapping": "guess"},
    "augmentation": {"objects": [{"name": "ball", "source": {"kind": "sphere", "radius_m": 0.2},
                                  "position_m": [0, 0, 0]}]}})");
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(warnings,
            (std::vector<std::string>{file.string() + ": augmentation: unknown field, ignored"}));
  EXPECT_EQ(loaded->augmentation, Augmentation{});
}

TEST(ProjectFormat, Version4IsRefusedNamingTheFileAndTheVersion) {
  const fs::path file = test::outputDir() / "from-the-future.relume.json";
  writeText(file, R"({"format_version": 4, "probe": {"path": "p.exr", "mapping": "guess"},
                      "hologram": {}})");
  std::vector<std::string> warnings;
  Expected<Project> loaded = loadProject(file, &warnings);
  ASSERT_FALSE(loaded);
  EXPECT_EQ(loaded.error().message,
            file.string() +
                ": format_version: format_version 4 is newer than this Relume understands (3)");
  EXPECT_TRUE(warnings.empty());  // refused before anything else is looked at
}

}  // namespace
}  // namespace relume
