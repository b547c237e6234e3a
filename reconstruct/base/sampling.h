#pragma once
// Private to reconstruct/: the random stream the Monte Carlo estimators share (form factors,
// irradiance volume). Each estimator seeds one stream per work item from (seed, item) itself, so
// its result does not depend on how TBB schedules the items.
#include <cstdint>

namespace relume {

/// splitmix64 (Steele, Lea, Flood 2014, "Fast splittable pseudorandom number generators"): a
/// tiny, well-mixed generator with a 64-bit state, cheap to create per patch or grid point.
struct SplitMix64 {
  uint64_t state;

  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1): the top 53 bits as a double.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [0, n).
  int below(int n) { return static_cast<int>(uniform() * n); }
};

}  // namespace relume
