// The room solve's refinement (room_solve_internal.h): Levenberg-Marquardt over every residual,
// the outlier search with a Cauchy loss, the covariance scaled to the pick noise, and the
// dimensions' uncertainties propagated through it.
#include "reconstruct/model/room_solve_internal.h"

#include <algorithm>
#include <cmath>

namespace relume::room_solve_detail {

double metresPerUnit(const DimensionPlan& plan, const std::vector<double>& x,
                     const std::optional<int>& ceiling) {
  switch (plan.scale) {
    case DimensionPlan::Scale::kNone:
      return 1.0;
    case DimensionPlan::Scale::kProbeHeight:
      return plan.metres;
    case DimensionPlan::Scale::kFloorToCeiling:
      return plan.metres / x[static_cast<std::size_t>(*ceiling)];
    case DimensionPlan::Scale::kTwoPoints:
      const auto at = [&](int k) { return x[static_cast<std::size_t>(plan.scale_points[k])]; };
      return plan.metres / std::hypot(at(0) - at(2), at(1) - at(3));
  }
  return 1.0;
}

// The entries' values in metres followed by the probe height in metres.
std::vector<double> dimensionValues(const DimensionPlan& plan, const std::vector<double>& x,
                                    const std::optional<int>& ceiling) {
  const double s = metresPerUnit(plan, x, ceiling);
  std::vector<double> out;
  out.reserve(plan.entries.size() + 1);
  for (const auto& e : plan.entries) {
    const double d = eval(e.b, x) - eval(e.a, x);
    out.push_back(s * (e.absolute ? std::abs(d) : d));
  }
  out.push_back(s);
  return out;
}

void Solver::refine(RoomSolution* solution) {
  const std::size_t n = model_.x.size();
  outlier_.assign(bound_.specs.size(), false);
  const auto buildProblem = [&](ceres::Problem* problem) {
    problem->AddParameterBlock(delta_.data(), 3);
    for (std::size_t j = 0; j < n; ++j) problem->AddParameterBlock(&model_.x[j], 1);
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      std::vector<double*> blocks{delta_.data()};
      for (int s : bound_.scalars[i]) blocks.push_back(&model_.x[static_cast<std::size_t>(s)]);
      const bool robust = outlier_[i] || (robust_all_ && bound_.specs[i].kind != Spec::Kind::kLine);
      ceres::LossFunction* loss = robust ? new ceres::CauchyLoss(cauchy_scale_) : nullptr;
      problem->AddResidualBlock(makeCostFunction(bound_.specs[i], bound_.scalars[i]), loss, blocks);
    }
  };
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = n < 400 ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options_.max_iterations;
  solver_options.function_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-16;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;

  const auto solve = [&]() {
    if (!options_.refine || options_.max_iterations == 0) return;
    ceres::Problem problem;
    buildProblem(&problem);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    iterations_ += static_cast<int>(summary.iterations.size()) - 1;
    if (summary.termination_type == ceres::FAILURE) {
      warnings_.push_back("refinement: Ceres failed (" + summary.message +
                          "); the closed-form placement is reported");
    }
  };
  solve();

  // Outliers: picks far above the residuals' robust spread (kOutlierSigmas).
  const auto pickAngles = [&]() {
    std::vector<double> angles(bound_.specs.size(), 0.0);
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      const auto r = evaluate(bound_, i, delta_, model_.x);
      angles[i] = std::asin(std::min(1.0, std::hypot(r[0], r[1])));
    }
    return angles;
  };
  // The robust spread of the pick residuals (per component), floored at the assumed noise.
  const auto robustSpread = [&](const std::vector<double>& angles) {
    std::vector<double> normalised;
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      if (bound_.specs[i].kind == Spec::Kind::kLine || bound_.specs[i].primitive_index < 0) {
        continue;
      }
      normalised.push_back(angles[i] / std::sqrt(bound_.specs[i].components()));
    }
    double spread = 0.0;
    if (!normalised.empty()) {
      std::nth_element(normalised.begin(), normalised.begin() + normalised.size() / 2,
                       normalised.end());
      spread = 1.4826 * normalised[normalised.size() / 2];
    }
    return std::max(spread, options_.pick_sigma_deg * kRadPerDeg);
  };
  const auto exceeds = [&](const std::vector<double>& angles, double spread, std::size_t i) {
    const Spec& s = bound_.specs[i];
    return s.kind != Spec::Kind::kLine && s.primitive_index >= 0 &&
           angles[i] > kOutlierSigmas * std::sqrt(s.components()) * spread;
  };
  std::vector<double> angles = pickAngles();
  double spread = robustSpread(angles);
  bool any = false;
  for (std::size_t i = 0; i < bound_.specs.size(); ++i) any |= exceeds(angles, spread, i);
  if (any) {
    // A mis-click drags the least-squares fit, so its neighbours look bad too: judge the picks
    // against a fit with a Cauchy loss on every pick, then refit with it on the flagged only.
    robust_all_ = true;
    cauchy_scale_ = kCauchyScale * spread;
    solve();
    robust_all_ = false;
    angles = pickAngles();
    spread = robustSpread(angles);
    cauchy_scale_ = kCauchyScale * spread;
    for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
      if (!exceeds(angles, spread, i)) continue;
      const Spec& s = bound_.specs[i];
      outlier_[i] = true;
      warnings_.push_back(label(prim(static_cast<std::size_t>(s.primitive_index))) + ": pick " +
                          std::to_string(s.pick_index) + " is an outlier (residual " +
                          format("%.3f", angles[i] * kDegPerRad) +
                          " deg, far above the others); it was probably mis-clicked and counts "
                          "less");
    }
    solve();
  }

  // Sigma from the inlier residuals (components), floored at the assumed pick noise.
  double ssr = 0.0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < bound_.specs.size(); ++i) {
    if (outlier_[i]) continue;
    const auto r = evaluate(bound_, i, delta_, model_.x);
    ssr += r[0] * r[0] + r[1] * r[1];
    m += static_cast<std::size_t>(bound_.specs[i].components());
  }
  const std::size_t params = n + 3;
  sigma_rad_ = options_.pick_sigma_deg * kRadPerDeg;
  if (m > params) {
    sigma_rad_ = std::max(sigma_rad_, std::sqrt(ssr / static_cast<double>(m - params)));
  }
  solution->sigma_deg = sigma_rad_ * kDegPerRad;

  if (!options_.uncertainties) return;
  ceres::Problem problem;
  buildProblem(&problem);
  std::vector<const double*> blocks{delta_.data()};
  for (std::size_t j = 0; j < n; ++j) blocks.push_back(&model_.x[j]);
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::SPARSE_QR;
  cov_options.num_threads = 1;
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < blocks.size(); ++a) {
    for (std::size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(params, params);
  bool ok = false;
  {
    ceres::Covariance covariance(cov_options);
    ok = covariance.Compute(pairs, &problem) && covariance.GetCovarianceMatrix(blocks, cov.data());
  }
  if (!ok) {
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.null_space_rank = -1;  // pseudo-inverse: drop the undetermined directions
    ceres::Covariance covariance(cov_options);
    ok = covariance.Compute(pairs, &problem) && covariance.GetCovarianceMatrix(blocks, cov.data());
    warnings_.push_back(
        "uncertainties: the parameters are not all determined by the picks (rank-deficient "
        "covariance); the sigmas use a pseudo-inverse and understate what is undetermined");
  }
  if (!ok) {
    warnings_.push_back("uncertainties: the covariance could not be computed; sigmas are 0");
    return;
  }
  covariance_ = cov * (sigma_rad_ * sigma_rad_);
}

}  // namespace relume::room_solve_detail
