#pragma once
// Form factors with visibility (paper EQ3; issue 4 "Irradiance"): F(e, s) is the fraction of
// the light leaving patch e's front hemisphere, cosine-weighted, that arrives at patch s, so the
// irradiance of e is E_e = sum_s F(e, s) B_s. Kept as a sparse matrix for the later
// colour-bleeding update (a changed material changes some B_s; E follows by one product).
//
// How: from each patch e, rays_per_patch cosine-weighted rays from stratified points on e in
// stratified directions (a jittered grid over the area and over the cosine-warped disc of
// directions) are cast with Embree, in parallel with TBB; each ray that hits the front of patch
// s adds 1/rays to F(e, s). Rays that escape (an open mesh) or strike a back face are counted in
// `escaped` and add nothing. This is an unbiased estimate whose error is known: per patch, the
// irradiance's standard error is sqrt((sum_s F B_s^2 - E^2) / rays) (gatherIrradiance).
//
// Small bright sources (lamps) would catch only a few hemisphere rays and make E noisy, so the
// patches listed as explicit sources are instead integrated by area sampling: for a receiver e
// and a source s farther apart than twice their sizes, F(e, s) = (A_s / M) sum over M stratified
// point pairs of cos_e cos_s / (pi r^2) V (shadow ray); hemisphere rays that hit such a source
// from such a receiver are then dropped, so every pair (e, s) is counted by exactly one of the
// two estimators (no bias, no double counting). Near pairs keep the hemisphere estimate.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "reconstruct/base/progress.h"
#include "reconstruct/base/result.h"
#include "reconstruct/radiometry/patches.h"
#include "reconstruct/radiometry/ray_scene.h"

namespace relume {

/// A sparse matrix in compressed rows (CSR), float values, column indices sorted per row.
struct SparseRows {
  int rows = 0, columns = 0;
  std::vector<int64_t> row_start{0};  // rows + 1 entries
  std::vector<int> column;
  std::vector<float> value;

  int64_t nonZeros() const { return static_cast<int64_t>(column.size()); }
  double rowSum(int row) const;
  /// sum_s M(row, s) x[s]
  glm::dvec3 rowDot(int row, const std::vector<glm::dvec3>& x) const;
  /// y = M x (y resized to rows).
  void multiply(const std::vector<glm::dvec3>& x, std::vector<glm::dvec3>& y) const;
};

struct FormFactorOptions {
  /// Cosine-weighted hemisphere rays per patch (rounded up to a square for stratification).
  int rays_per_patch = 256;
  /// Point pairs per (receiver, explicit source) pair.
  int source_samples = 16;
  uint64_t seed = 1;

  bool check() const;
};

struct FormFactors {
  SparseRows matrix;  // F(e, s), patches x patches
  /// Per patch: the fraction of its hemisphere rays that escaped or hit a back face.
  std::vector<float> escaped;
  /// Per patch: 1 when it was integrated as an explicit source.
  std::vector<uint8_t> explicit_source;
  int rays_per_patch = 0;  // as used (after rounding)
  int64_t rays_cast = 0;   // hemisphere and shadow rays
  double milliseconds = 0.0;
  std::vector<std::string> warnings;  // e.g. "8.0% of the hemisphere rays escape: the mesh is open"
};

/// Computes the form factors of every patch to every other. explicit_sources lists patch indices
/// (the bright ones) to integrate by area sampling. Errors when the scene does not match the
/// patches or when cancelled.
Expected<FormFactors> computeFormFactors(const PatchSet& patches, const RayScene& scene,
                                         const std::vector<int>& explicit_sources,
                                         const FormFactorOptions& options,
                                         const ProgressFn& progress = {});

/// (EQ3) E = F B per channel, with the Monte Carlo standard error of each E in `sigma` when given
/// (from the hemisphere estimate's spread; the explicit part's error is much smaller and not
/// counted).
std::vector<glm::dvec3> gatherIrradiance(const FormFactors& form_factors,
                                         const std::vector<glm::dvec3>& radiosity,
                                         std::vector<glm::dvec3>* sigma = nullptr);

/// The textbook form factor between two directly opposed, parallel, equal squares of side `side`
/// at distance `distance` (Howell's catalogue, configuration C-11 for rectangles), for tests.
double parallelSquaresFormFactor(double side, double distance);

}  // namespace relume
