#pragma once
// Files as the user's work needs them: written whole or not at all (DESIGN.md section 4,
// "Errors": never lost or half-written), and named by their extension without regard to case.
#include <filesystem>
#include <string>

#include "reconstruct/base/result.h"

namespace relume {

/// Writes `bytes` to `path` atomically (temporary file in the same folder, fsync, rename).
/// Errors name the file and the step that failed; the temporary file is removed on failure.
Status writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);

/// The extension with its dot, in lower case ("room.OBJ" -> ".obj"; "" when there is none).
std::string lowerExtension(const std::filesystem::path& path);

}  // namespace relume
