// relume_fuzz_replay TARGET PATH... (or --list): runs inputs through a fuzz target without
// libFuzzer: every file named, and every file in every folder named (not recursing), once each, in
// name order. This is how ctest runs the seed corpora and the saved crash inputs in every build
// (the optimised one is built by a compiler without libFuzzer); the sanitizers, where built in,
// turn any memory error or undefined behaviour into a failed test. Each input is printed before it
// runs, so a crash names its input.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include "fuzz_targets.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--list") {  // for scripts/fuzz.sh
    for (const auto& t : relume::fuzz::targets()) std::printf("%s\n", t.name);
    return 0;
  }
  const relume::fuzz::Target* target = argc > 1 ? relume::fuzz::findTarget(argv[1]) : nullptr;
  if (!target || argc < 3) {
    std::fprintf(stderr, "usage: relume_fuzz_replay TARGET PATH...\ntargets:\n");
    for (const auto& t : relume::fuzz::targets())
      std::fprintf(stderr, "  %-14s %s\n", t.name, t.what);
    return 2;
  }
  std::vector<fs::path> inputs;
  for (int i = 2; i < argc; ++i) {
    const fs::path arg = argv[i];
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      for (const auto& entry : fs::directory_iterator(arg, ec)) {
        if (entry.is_regular_file(ec)) inputs.push_back(entry.path());
      }
    } else if (fs::is_regular_file(arg, ec)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "relume_fuzz_replay: %s: no such file or folder\n", arg.c_str());
      return 2;
    }
  }
  std::sort(inputs.begin(), inputs.end());
  if (inputs.empty()) {
    std::fprintf(stderr, "relume_fuzz_replay: no inputs\n");
    return 2;
  }
  for (const fs::path& path : inputs) {
    std::printf("%s: %s\n", target->name, path.c_str());
    std::fflush(stdout);
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    if (in.bad()) {
      std::fprintf(stderr, "relume_fuzz_replay: %s: read error\n", path.c_str());
      return 2;
    }
    target->run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("%s: %zu inputs ran clean\n", target->name, inputs.size());
  return 0;
}
