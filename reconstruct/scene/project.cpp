#include "reconstruct/scene/project.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "reconstruct/base/file_io.h"
#include "reconstruct/scene/project_fields.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using project_file::FieldError;
using project_file::Json;

// 1-based line and column of a 0-based byte offset into `text`.
std::pair<size_t, size_t> lineAndColumn(const std::string& text, size_t offset) {
  offset = std::min(offset, text.size());
  const size_t line =
      1 + static_cast<size_t>(std::count(text.begin(), text.begin() + offset, '\n'));
  const size_t last_newline = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
  const size_t column = last_newline == std::string::npos ? offset + 1 : offset - last_newline;
  return {line, column};
}

}  // namespace

glm::dmat3 ProjectRoomMesh::worldFromProbe() const {
  return rotationFromYawPitchRoll(probe_yaw_deg, probe_pitch_deg, probe_roll_deg);
}

ProbeSource defaultProjectProbe() {
  ProbeSource probe;
  probe.mapping = ProbeMapping::kEquirect;
  probe.detect_circle = false;
  probe.latlong_width = 2048;
  return probe;
}

Expected<Project> loadProject(const fs::path& path, std::vector<std::string>* warnings) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Error{file + (fs::exists(path, ec) ? ": not a regular file" : ": no such file")};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{file + ": cannot open for reading"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{file + ": read error"};
  const std::string text = buffer.str();

  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is the 1-based position of the character the parser stopped at.
    const auto [line, column] = lineAndColumn(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    const size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    return Error{file + ": line " + std::to_string(line) + ", column " + std::to_string(column) +
                 ": not valid JSON: " + what};
  } catch (const Json::out_of_range& e) {
    // A number beyond a double ("1e400"): the parser names the number but not where it is
    // (found by fuzzing; it escaped loadProject before).
    const std::string what = e.what();
    const size_t open = what.find("parsing '");
    const size_t close = open == std::string::npos ? open : what.find('\'', open + 9);
    const std::string number =
        close == std::string::npos ? std::string() : what.substr(open + 9, close - open - 9);
    const size_t at = number.empty() ? std::string::npos : text.find(number);
    std::string where;
    if (at != std::string::npos) {
      const auto [line, column] = lineAndColumn(text, at);
      where = "line " + std::to_string(line) + ", column " + std::to_string(column) + ": ";
    }
    return Error{file + ": " + where + "number out of range" +
                 (number.empty() ? std::string() : " (" + number + ")")};
  }

  std::vector<std::string> found;
  try {
    project_file::ReadOptions options;
    options.folder = fs::absolute(path).parent_path();
    options.warnings = &found;
    Project project = project_file::read(root, options);
    if (warnings) {
      for (const std::string& w : found) warnings->push_back(file + ": " + w);
    }
    return project;
  } catch (const FieldError& e) {
    return Error{file + ": " + (e.field.empty() ? std::string("top level") : e.field) + ": " +
                 e.what};
  } catch (const Json::exception& e) {
    return Error{file + ": " + e.what()};  // a check missed above; still no crash
  }
}

Status saveProject(const Project& project, const fs::path& path) {
  const std::string file = path.string();
  const ProbeSource& probe = project.probe;
  if (const std::string problem = probe.check(); !problem.empty()) {
    return Error{"cannot write '" + file + "': probe: " + problem};
  }
  // The file holds the lat-long width only; the height is half of it (both 0: automatic).
  if (probe.latlong_height != 0 &&
      (probe.latlong_width == 0 || probe.latlong_height != probe.latlong_width / 2)) {
    return Error{"cannot write '" + file +
                 "': probe.latlong_height: must be 0 or half of latlong_width (a project holds "
                 "the width only)"};
  }
  // Paths relative to the project's folder, so the folder can move as a whole. What is about to
  // be written is checked with the reader itself, so a project that would not load back (a zero
  // or non-finite direction, a duplicate line id, a negative distance) is refused rather than
  // saved.
  const fs::path folder = fs::absolute(path).parent_path().lexically_normal();
  Json root;
  try {
    root = project_file::write(project, folder);
    project_file::ReadOptions check;
    check.folder = folder;
    check.strict_directions = true;
    project_file::read(root, check);
  } catch (const FieldError& e) {
    return Error{"cannot write '" + file + "': " + e.field + ": " + e.what};
  }
  // nlohmann writes the shortest decimal that reads back to the same double, so save -> load is
  // exact; floats are written in their shortest form and narrow back to themselves.
  return writeFileAtomically(path, root.dump(2) + "\n");
}

fs::path autosavePath(const fs::path& project) {
  std::string name = project.filename().string();
  const std::string suffix = ".json";
  if (name.size() > suffix.size() &&
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    name.resize(name.size() - suffix.size());
  }
  return project.parent_path() / (name + ".autosave.json");
}

Expected<Project> loadNewest(const fs::path& project, fs::path* used,
                             std::vector<std::string>* warnings) {
  const fs::path autosave = autosavePath(project);
  std::error_code ec;
  bool prefer_autosave = fs::is_regular_file(autosave, ec);
  if (prefer_autosave && fs::exists(project, ec)) {
    const auto autosave_time = fs::last_write_time(autosave, ec);
    const auto project_time = fs::last_write_time(project, ec);
    prefer_autosave = !ec && autosave_time > project_time;
  }
  if (prefer_autosave) {
    std::vector<std::string> autosave_warnings;
    Expected<Project> loaded = loadProject(autosave, &autosave_warnings);
    if (loaded) {
      if (used) *used = autosave;
      if (warnings)
        warnings->insert(warnings->end(), autosave_warnings.begin(), autosave_warnings.end());
      return loaded;
    }
    if (warnings) warnings->push_back("newer autosave not used: " + loaded.error().message);
  }
  if (used) *used = project;
  return loadProject(project, warnings);
}

}  // namespace relume
