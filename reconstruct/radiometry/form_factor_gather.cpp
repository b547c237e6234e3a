// The sparse form-factor matrix's products (form_factors.h): kept apart from the ray casting so
// the reflectance solve and the colour-bleeding update need only these.
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "reconstruct/radiometry/form_factors.h"

namespace relume {

double SparseRows::rowSum(int row) const {
  double sum = 0.0;
  for (int64_t k = row_start[static_cast<size_t>(row)]; k < row_start[static_cast<size_t>(row) + 1];
       ++k) {
    sum += value[static_cast<size_t>(k)];
  }
  return sum;
}

glm::dvec3 SparseRows::rowDot(int row, const std::vector<glm::dvec3>& x) const {
  glm::dvec3 sum(0.0);
  for (int64_t k = row_start[static_cast<size_t>(row)]; k < row_start[static_cast<size_t>(row) + 1];
       ++k) {
    sum += static_cast<double>(value[static_cast<size_t>(k)]) *
           x[static_cast<size_t>(column[static_cast<size_t>(k)])];
  }
  return sum;
}

void SparseRows::multiply(const std::vector<glm::dvec3>& x, std::vector<glm::dvec3>& y) const {
  RELUME_REQUIRE(static_cast<int>(x.size()) == columns, "SparseRows::multiply: size mismatch");
  y.assign(static_cast<size_t>(rows), glm::dvec3(0.0));
  // Rows are independent: each thread writes its own rows, so the result does not depend on
  // the split.
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 256),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int r = range.begin(); r < range.end(); ++r)
                        y[static_cast<size_t>(r)] = rowDot(r, x);
                    });
}

std::vector<glm::dvec3> gatherIrradiance(const FormFactors& form_factors,
                                         const std::vector<glm::dvec3>& radiosity,
                                         std::vector<glm::dvec3>* sigma) {
  const SparseRows& f = form_factors.matrix;
  std::vector<glm::dvec3> irradiance;
  f.multiply(radiosity, irradiance);
  if (sigma) {
    // The hemisphere estimate of row e is the mean over K rays of the radiosity each ray hit
    // (0 for a miss), so its variance is (sum_s F B_s^2 - (sum_s F B_s)^2) / K over the
    // hemisphere-estimated entries. Entries of
    // explicit sources are left out (their area-sampled error is far smaller).
    sigma->assign(static_cast<size_t>(f.rows), glm::dvec3(0.0));
    const double rays = std::max(1, form_factors.rays_per_patch);
    const bool have_explicit = form_factors.explicit_source.size() == radiosity.size();
    for (int e = 0; e < f.rows; ++e) {
      glm::dvec3 m1(0.0), m2(0.0);
      for (int64_t k = f.row_start[static_cast<size_t>(e)];
           k < f.row_start[static_cast<size_t>(e) + 1]; ++k) {
        const size_t s = static_cast<size_t>(f.column[static_cast<size_t>(k)]);
        if (have_explicit && form_factors.explicit_source[s]) continue;
        const double w = f.value[static_cast<size_t>(k)];
        m1 += w * radiosity[s];
        m2 += w * radiosity[s] * radiosity[s];
      }
      const glm::dvec3 variance = glm::max(m2 - m1 * m1, glm::dvec3(0.0)) / rays;
      (*sigma)[static_cast<size_t>(e)] = glm::sqrt(variance);
    }
  }
  return irradiance;
}

}  // namespace relume
