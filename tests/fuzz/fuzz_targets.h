#pragma once
// Relume's fuzz targets (docs/architecture.md, "Fuzzing"): one per reader, each a function of
// the input bytes that must never crash, hang, leak or hit undefined behaviour, whatever the
// bytes. They are linked into one binary, which runs the target named by RELUME_FUZZ_TARGET:
//   relume_fuzz         libFuzzer (clang sanitizer build; scripts/fuzz.sh runs it)
//   relume_fuzz_replay  replays corpora and saved crash inputs in every build (ctest)
// Every reader takes a path, so each input is first written to a file of this process's own.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace relume::fuzz {

struct Target {
  const char* name;  // "exr", "obj", "project_solve", ...
  const char* what;  // one line for --list
  void (*run)(const uint8_t* data, size_t size);
};

/// Every target, in a fixed order.
std::span<const Target> targets();

/// The target called `name`, or nullptr.
const Target* findTarget(std::string_view name);

/// Writes `size` bytes to this process's input file "input<extension>" (in a folder of its own
/// under $TMPDIR or /tmp, removed at exit) and returns its path. Throws std::runtime_error when
/// the file cannot be written (a broken machine, not an input).
std::filesystem::path writeInput(const uint8_t* data, size_t size, const char* extension);

}  // namespace relume::fuzz
