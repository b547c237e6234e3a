// The fuzz targets, one function per reader, each running the reader as the product does and,
// on what reads, the first step the product takes with it.
#include "fuzz_targets.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <glm/geometric.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_import.h"
#include "reconstruct/model/object_mesh.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/radiometry/radiometry_cache.h"
#include "reconstruct/scene/project.h"

namespace relume::fuzz {
namespace {

namespace fs = std::filesystem;

// The folder of this process's inputs, created on first use and removed at exit.
const fs::path& inputFolder() {
  static const fs::path folder = [] {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = tmp && *tmp ? fs::path(tmp) : fs::path("/tmp");
    const fs::path made = base / ("relume-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(made);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(inputFolder(), ec);
    });
    return made;
  }();
  return folder;
}

[[noreturn]] void invariantBroken(const std::string& what) {
  std::fprintf(stderr, "fuzz: invariant broken: %s\n", what.c_str());
  std::abort();
}

// readImage chooses its decoder from the magic bytes, so the image targets differ only in their
// corpora (each keeps the fuzzer inside one decoder). The pixel statistics, which every probe
// goes through first, run on every image that reads.
void image(const uint8_t* data, size_t size) {
  ReadOptions options;
  // Smaller than the defaults so a header that claims a huge image is refused instead of
  // allocated: the fuzzer looks for decoder bugs, not for the memory limit.
  options.max_dimension = 4096;
  options.max_pixels = size_t(1) << 18;
  const auto read = readImage(writeInput(data, size, ".img"), options);
  if (read) (void)computeStats(read->image);
}

// The room mesh importer (by extension) and the mesh check every imported room gets.
void mesh(const uint8_t* data, size_t size, const char* extension) {
  MeshImportReport report;
  const auto read = importRoomMesh(writeInput(data, size, extension), {}, &report);
  if (read) (void)checkRoomMesh(*read);
}
void obj(const uint8_t* data, size_t size) { mesh(data, size, ".obj"); }
void ply(const uint8_t* data, size_t size) { mesh(data, size, ".ply"); }

// The object importer: a PLY when the input starts with "ply", else an OBJ (one corpus for both,
// as a user's furniture folder holds both). Inputs of odd length are read in centimetres with Y
// up (the bundled furniture's units), so both axis mappings run. What imports must be a mesh the
// renderer can draw as it is.
void object(const uint8_t* data, size_t size) {
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  ObjectImportOptions options;
  if (size % 2 == 1) {
    options.metres_per_unit = 0.01;
    options.up = UpAxis::kY;
  }
  ObjectImportReport report;
  const auto read =
      importObjectMesh(writeInput(data, size, ply ? ".ply" : ".obj"), options, &report);
  if (!read) return;
  const ObjectMesh& mesh = *read;
  const size_t n = mesh.positions.size();
  if (n == 0 || mesh.triangles.empty() || mesh.materials.empty())
    invariantBroken("an empty object");
  if (mesh.normals.size() != n || (!mesh.uvs.empty() && mesh.uvs.size() != n) ||
      mesh.triangle_material.size() != mesh.triangles.size()) {
    invariantBroken("an object's arrays differ in length");
  }
  if (report.triangles != mesh.triangleCount()) invariantBroken("the report's triangle count");
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3& p = mesh.positions[i];
    const float length = glm::length(mesh.normals[i]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !(std::abs(length - 1.0f) < 1e-4f)) {
      invariantBroken("a vertex that is not finite, or a normal that is not unit");
    }
    if (!mesh.uvs.empty() && !(std::isfinite(mesh.uvs[i].x) && std::isfinite(mesh.uvs[i].y))) {
      invariantBroken("a uv that is not finite");
    }
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3& tri = mesh.triangles[t];
    const int m = mesh.triangle_material[t];
    if (tri.x >= n || tri.y >= n || tri.z >= n || m < 0 ||
        m >= static_cast<int>(mesh.materials.size())) {
      invariantBroken("a triangle's vertex or material out of range");
    }
  }
  const glm::vec3 size_m = mesh.bounds_max - mesh.bounds_min;
  if (mesh.bounds_min.z != 0.0f || std::max({size_m.x, size_m.y, size_m.z}) > 100.0f ||
      std::abs(mesh.bounds_min.x + mesh.bounds_max.x) > 1e-3f * (1.0f + size_m.x)) {
    invariantBroken("an object not standing on its origin, or larger than 100 m");
  }
}

// The project reader. A project that loads must save and load back equal: the user's work is
// never lost on save.
void project(const uint8_t* data, size_t size) {
  const fs::path path = writeInput(data, size, ".relume.json");
  std::vector<std::string> warnings;
  const auto loaded = loadProject(path, &warnings);
  if (!loaded) return;
  const fs::path saved = path.parent_path() / "saved.relume.json";
  if (Status s = saveProject(*loaded, saved); !s) {
    invariantBroken("a project that loaded does not save: " + s.message());
  }
  const auto again = loadProject(saved);
  if (!again) invariantBroken("a saved project does not load: " + again.error().message);
  // The format version is the file's, not the user's work: an older file saves as the newest.
  Project expected = *loaded;
  expected.format_version = again->format_version;
  if (!(*again == expected)) invariantBroken("a saved project loads back different");
}

// A project loaded and solved as `relume solve` does: the joint solve with its covariance
// (where the rank-deficient fallback is), the report and the room mesh.
void projectSolve(const uint8_t* data, size_t size) {
  const auto loaded = loadProject(writeInput(data, size, ".relume.json"));
  if (!loaded) return;
  const auto solution = solveRoom(loaded->roomInputs());
  if (!solution) return;
  (void)roomReportJson(*solution, loaded->roomInputs());
  const auto room = buildRoomMesh(*solution, loaded->primitives, loaded->materials);
  if (room) (void)checkRoomMesh(*room);
}

// The estimate cache. The key a reader asks for is taken from the input itself (bytes 12..19,
// after the magic and the format version, where the file stores it), so mutations reach past
// the key check into the body.
void cache(const uint8_t* data, size_t size) {
  uint64_t key = 0;
  constexpr size_t kKeyOffset = 8 + 4;
  if (size >= kKeyOffset + sizeof key) std::memcpy(&key, data + kKeyOffset, sizeof key);
  (void)loadRadiometryCache(writeInput(data, size, ".bin"), key);
}

constexpr Target kTargets[] = {
    {"exr", "OpenEXR images (readImage)", image},
    {"radiance_hdr", "Radiance .hdr images (readImage)", image},
    {"pfm", "PFM images (readImage)", image},
    {"ldr", "PNG and JPEG images through Relume's wrapper (readImage)", image},
    {"obj", "Wavefront OBJ room meshes (importRoomMesh)", obj},
    {"ply", "PLY room meshes, ascii and binary (importRoomMesh)", ply},
    {"object", "OBJ and PLY objects (importObjectMesh), and the mesh they give", object},
    {"project", "project files: load, then save and load back equal", project},
    {"project_solve", "project files: load, solve, report, room mesh", projectSolve},
    {"cache", "the estimate cache (loadRadiometryCache)", cache},
};

}  // namespace

std::span<const Target> targets() { return kTargets; }

const Target* findTarget(std::string_view name) {
  for (const Target& t : kTargets) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

fs::path writeInput(const uint8_t* data, size_t size, const char* extension) {
  const fs::path path = inputFolder() / (std::string("input") + extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw std::runtime_error("cannot write the fuzz input " + path.string());
  return path;
}

}  // namespace relume::fuzz
