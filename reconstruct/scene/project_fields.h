#pragma once
// The project file's field table (docs/project-format.md): for each kind of JSON object in a
// project (the top level, the probe, its circle and orientation, a line, the scale, the view,
// a material, a primitive, its support, snaps and picks, the room mesh, the radiometry settings,
// the augmentation with its objects, their sources and the render settings) one table of its
// members: the key, the struct member it holds, how the value is read and checked, whether it is
// required, and the format versions that know it. The reader, the writer and the unknown-field
// warnings are all walks of these tables, so a field is declared once.
//
// Internal to reconstruct/scene (project.cpp); the public face is project.h (loadProject,
// saveProject, projectFieldInfo).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reconstruct/scene/project.h"

namespace relume::project_file {

// ordered_json keeps the members in the order written, so a saved file reads top to bottom in
// the order of docs/project-format.md and `primitives` keeps the order it was given in.
using Json = nlohmann::ordered_json;

/// A field that is wrong: its JSON path ("lines[3].a", empty for the top level) and what is
/// wrong. Thrown by read() and write(); turned into an Error naming the file by project.cpp.
struct FieldError {
  std::string field;
  std::string what;
};

struct ReadOptions {
  std::filesystem::path folder;  // relative paths in the file are resolved against it
  /// saveProject's check: a pick direction that load would renormalise is an error, so that
  /// save -> load stays exact.
  bool strict_directions = false;
  /// Unknown members of the file's format version ("probe.sharpness: unknown field, ignored").
  std::vector<std::string>* warnings = nullptr;
};

/// Reads a project document of any format version from 1 to kProjectFormatVersion; throws
/// FieldError. Missing optional members keep the defaults of Project.
Project read(const Json& root, const ReadOptions& options);

/// The document of `project` in format kProjectFormatVersion, every member its kinds use,
/// paths relative to `folder`; throws FieldError for a value that has no spelling (an empty
/// path).
Json write(const Project& project, const std::filesystem::path& folder);

}  // namespace relume::project_file
