#pragma once
// The radiometry cache (issue 4: "results are cached in the project folder, keyed by their
// inputs, so reopening a project does not recompute"). An estimate is written beside the
// project as <project folder>/<name>.cache/radiometry-<key>.bin, where the key is a 64-bit hash
// of everything the estimate depends on: the mesh (points, faces, materials), the probe pose, the
// lat-long map's pixels and confidence, the volume bounds and every option. Changing any of them
// changes the key, so a stale cache is never read; the file also stores its key and a format
// version, checked on load. Writes are atomic (temporary file, then rename); a cache that fails
// to load is reported and recomputed, never trusted.
#include <cstdint>
#include <filesystem>

#include "reconstruct/base/result.h"
#include "reconstruct/radiometry/radiometry.h"

namespace relume {

/// Bumped whenever the file layout or the meaning of a stored field changes.
inline constexpr uint32_t kRadiometryCacheVersion = 1;

/// The hash of the estimate's inputs (FNV-1a over their bytes, fields in a fixed order).
uint64_t radiometryInputKey(const RoomMesh& mesh, const EnvironmentMap& map, const ProbePose& pose,
                            const glm::dvec3& bounds_min, const glm::dvec3& bounds_max,
                            const RadiometryOptions& options);

/// "<folder of project_file>/<name>.cache/radiometry-<16 hex digits>.bin", where "room" is the
/// name of "room.relume.json".
std::filesystem::path radiometryCachePath(const std::filesystem::path& project_file, uint64_t key);

/// Writes the estimate (everything but the ray scene, which is rebuilt from the patches).
/// Creates the cache folder; keeps at most `keep` other radiometry caches there (the newest).
Status saveRadiometryCache(const Radiometry& radiometry, uint64_t key,
                           const std::filesystem::path& file, int keep = 3);

/// Reads an estimate back. Errors (naming the file) when it is missing, of another version or
/// key, truncated or malformed.
Expected<Radiometry> loadRadiometryCache(const std::filesystem::path& file, uint64_t key);

/// The estimate from the cache beside `project_file` when there is a matching one, else
/// computed (estimateRadiometry) and cached. `from_cache` tells which; `note` says why a cache
/// was not used or could not be written (empty when all went well).
Expected<Radiometry> estimateRadiometryCached(
    const RoomMesh& mesh, const EnvironmentMap& map, const ProbePose& pose,
    const glm::dvec3& bounds_min, const glm::dvec3& bounds_max, const RadiometryOptions& options,
    const std::filesystem::path& project_file, const ProgressFn& progress = {},
    bool* from_cache = nullptr, std::string* note = nullptr);

}  // namespace relume
