// libFuzzer's entry points for relume_fuzz: the target is chosen once, from RELUME_FUZZ_TARGET
// (scripts/fuzz.sh sets it; libFuzzer's worker processes inherit it).
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_targets.h"

namespace {
const relume::fuzz::Target* target = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* name = std::getenv("RELUME_FUZZ_TARGET");
  target = name ? relume::fuzz::findTarget(name) : nullptr;
  if (!target) {
    std::fprintf(stderr, "relume_fuzz: set RELUME_FUZZ_TARGET to one of:\n");
    for (const auto& t : relume::fuzz::targets())
      std::fprintf(stderr, "  %-14s %s\n", t.name, t.what);
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  target->run(data, size);
  return 0;
}
