// The room solve's residuals bound to Ceres (room_solve_internal.h): tangent bases, a line's
// residual variance, one cost function per spec, and evaluating a spec at given parameters.
#include "reconstruct/model/room_solve_internal.h"

#include <algorithm>
#include <cmath>

namespace relume::room_solve_detail {

void tangentBasis(const Vec3& d, Vec3* t1, Vec3* t2) {
  const Vec3 helper = std::abs(d.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  *t1 = d.cross(helper).normalized();
  *t2 = d.cross(*t1);
}

// Variance of n . v per unit variance of each end direction's tangent noise (calibration.cpp).
double lineResidualVariance(const Vec3& a, const Vec3& b, const Vec3& v) {
  const double sine = a.cross(b).norm();
  Vec3 c1 = b.cross(v), c2 = v.cross(a);
  c1 -= c1.dot(a) * a;
  c2 -= c2.dot(b) * b;
  return std::max((c1.squaredNorm() + c2.squaredNorm()) / (sine * sine), 1e-12);
}

void bindSpecs(Bound* bound) {
  bound->scalars.assign(bound->specs.size(), {});
  bound->costs.clear();
  for (std::size_t i = 0; i < bound->specs.size(); ++i) {
    bound->costs.push_back(std::make_unique<Cost>(bound->specs[i], &bound->scalars[i]));
  }
}

// The residual values of spec i at (delta, x).
std::array<double, 2> evaluate(const Bound& bound, std::size_t i, const Vec3& delta,
                               const std::vector<double>& x) {
  std::vector<const double*> blocks{delta.data()};
  for (int s : bound.scalars[i]) blocks.push_back(&x[static_cast<std::size_t>(s)]);
  std::array<double, 2> r{0.0, 0.0};
  (*bound.costs[i])(blocks.data(), r.data());
  return r;
}

ceres::CostFunction* makeCostFunction(const Spec& spec, const std::vector<int>& scalars) {
  std::vector<int> ignored;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<Cost, 4>(new Cost(spec, &ignored));
  cost->AddParameterBlock(3);
  for (std::size_t k = 0; k < scalars.size(); ++k) cost->AddParameterBlock(1);
  cost->SetNumResiduals(spec.components());
  return cost;
}

}  // namespace relume::room_solve_detail
