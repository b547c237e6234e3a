// Reflectance per material, emitters and hole filling (reflectance.h; paper section 3.2, EQ1-EQ3
// and its five-step iteration; issue 4 "Reflectance", "Hole filling").
//
// One outer iteration is one column of the paper's Table 1:
//   (fill)   hidden patches' B = rho_material E (paper steps 3-4; skipped in iteration 1, where
//            hidden patches have B = 0: the paper's first column, no filling);
//   (gather) E = F B for every patch (EQ3, form_factor_gather.cpp);
//   (EQ1)    rho = B / E per channel for every seen patch;
//   (roles)  emitters are decided in iteration 1 and re-checked afterwards;
//   (vote)   each material's reflectance is a robust average of its voters' rho (paper step 2).
// Iteration stops when no material's reflectance moves more than `tolerance`.
//
// Choices the paper leaves open, and why:
//  - The fill's B_hidden = rho E depends on E, which depends on B_hidden (a hidden patch sees
//    other hidden patches). With the materials' reflectance fixed for the iteration, the fill
//    runs up to kFillSweeps Gauss-Seidel sweeps over the hidden patches (E_h from the newest B,
//    in place) instead of the paper's single update: each sweep costs only the hidden rows, and
//    the outer iteration, which re-estimates rho, then sees an almost self-consistent fill, so it
//    converges in a few outer iterations where one update per iteration takes many.
//  - The reflectance used to fill is clamped at 1 per channel: a first-iteration estimate above
//    1 (light the model cannot account for) would otherwise make the fill create energy and
//    diverge. The reported material reflectance is not clamped (a note says it exceeds 1).
//  - Emitters are decided once, in iteration 1, from the seen patches: luminance B/E above
//    emitter_reflectance, or an irradiance below min_vote_irradiance times the median with a B
//    above kBrightOverMedianB times the median B (bright with nothing lighting it: the ratio is
//    unreliable there). Filling only adds irradiance, so later iterations only re-check: a patch
//    whose ratio fell below the threshold is demoted to seen (with a note); none is promoted.
//  - Robust average per material and channel: weighted median m, scale = 1.4826 weighted MAD,
//    then Huber IRLS about m. When the MAD is 0 (more than half the weight agrees exactly) the
//    median itself is the answer (any Huber step would only pull it toward the minority) and the
//    spread is 1.2533 times the weighted mean absolute deviation (the normal-consistent factor).
//  - A material with no voter gets unknown_reflectance, except one whose every seen patch is an
//    emitter (a lamp's material): its reflectance is 0, so its emitted radiance is all of its
//    radiance, and its hidden patches (a lamp's far side) are filled with 0 rather than invented
//    reflected light.
#include "reconstruct/radiometry/reflectance.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "reconstruct/base/finite.h"
#include "reconstruct/base/result.h"

namespace relume {
namespace {

constexpr double kPi = std::numbers::pi;
// Gauss-Seidel sweeps of the fill per outer iteration (see the file comment).
constexpr int kFillSweeps = 8;
// A fill sweep stops early once no hidden B moves more than this relative to the largest B.
constexpr double kFillSweepTolerance = 1e-14;
// "Bright with nothing lighting it": B above this multiple of the seen patches' median B.
constexpr double kBrightOverMedianB = 2.0;
constexpr int kHuberIterations = 20;
constexpr double kMadToSigma = 1.4826;      // MAD -> standard deviation (normal)
constexpr double kMeanAbsToSigma = 1.2533;  // mean absolute deviation -> standard deviation

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

std::string format(const char* fmt, auto... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

std::string rgb(const glm::dvec3& v) { return format("(%.3f, %.3f, %.3f)", v.r, v.g, v.b); }

struct Sample {
  double x = 0.0;
  double w = 0.0;
};

// The weighted median of samples (w > 0): the smallest x whose cumulative weight reaches half.
double weightedMedian(std::vector<Sample> samples) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end(),
            [](const Sample& a, const Sample& b) { return a.x < b.x; });
  double total = 0.0;
  for (const Sample& s : samples) total += s.w;
  if (!(total > 0.0)) return samples[samples.size() / 2].x;
  double cumulative = 0.0;
  for (const Sample& s : samples) {
    cumulative += s.w;
    if (cumulative >= 0.5 * total) return s.x;
  }
  return samples.back().x;
}

struct RobustAverage {
  double value = 0.0;
  double spread = 0.0;
  double standard_error = 0.0;
};

// Weighted median, then Huber IRLS about it (paper step 2, made robust; see the file comment).
RobustAverage robustAverage(const std::vector<Sample>& samples, double huber_k) {
  RobustAverage result;
  if (samples.empty()) return result;
  double sum_w = 0.0, sum_w2 = 0.0;
  for (const Sample& s : samples) {
    sum_w += s.w;
    sum_w2 += s.w * s.w;
  }
  const double median = weightedMedian(samples);
  std::vector<Sample> deviations;
  deviations.reserve(samples.size());
  double mean_abs = 0.0;
  for (const Sample& s : samples) {
    deviations.push_back({std::abs(s.x - median), s.w});
    mean_abs += s.w * std::abs(s.x - median);
  }
  mean_abs = sum_w > 0.0 ? mean_abs / sum_w : 0.0;
  const double mad = weightedMedian(deviations);
  double mu = median;
  if (mad > 0.0) {
    const double scale = kMadToSigma * mad;
    for (int it = 0; it < kHuberIterations; ++it) {
      double num = 0.0, den = 0.0;
      for (const Sample& s : samples) {
        const double r = std::abs(s.x - mu) / scale;
        const double h = r <= huber_k ? 1.0 : huber_k / r;
        num += s.w * h * s.x;
        den += s.w * h;
      }
      if (!(den > 0.0)) break;
      const double next = num / den;
      const bool done = std::abs(next - mu) <= 1e-15 * std::max(1.0, std::abs(mu));
      mu = next;
      if (done) break;
    }
    result.spread = scale;
  } else {
    result.spread = kMeanAbsToSigma * mean_abs;
  }
  result.value = mu;
  const double n_eff = sum_w2 > 0.0 ? sum_w * sum_w / sum_w2 : 0.0;
  result.standard_error = n_eff > 0.0 ? result.spread / std::sqrt(n_eff) : 0.0;
  return result;
}

// The area-weighted median of values over the listed patches (0 when none).
double areaWeightedMedian(const std::vector<double>& values, const std::vector<double>& weights,
                          const std::vector<int>& which) {
  std::vector<Sample> samples;
  samples.reserve(which.size());
  for (int i : which) {
    const size_t k = static_cast<size_t>(i);
    if (weights[k] > 0.0) samples.push_back({values[k], weights[k]});
  }
  return weightedMedian(std::move(samples));
}

// Why a patch that is seen does not vote (for the note of a material with no voter).
enum class NoVote { kVotes, kEmitter, kPartlySeen, kGrazing, kNoIrradiance };

class Estimator {
 public:
  Estimator(const PatchSet& patches, const Observation& observation,
            const FormFactors& form_factors, int material_count, const ReflectanceOptions& options)
      : patches_(patches),
        observation_(observation),
        form_factors_(form_factors),
        material_count_(material_count),
        options_(options),
        n_(static_cast<size_t>(patches.size())) {}

  ReflectanceResult run();

 private:
  void classify();
  void gather();
  void patchReflectances();
  void decideEmitters(bool first);
  void vote();
  void averageMaterials();
  void fill();
  void finish();
  bool isEmitterNow(size_t i) const;

  const PatchSet& patches_;
  const Observation& observation_;
  const FormFactors& form_factors_;
  const int material_count_;
  const ReflectanceOptions& options_;
  const size_t n_;

  ReflectanceResult result_;
  std::vector<PatchRole> role_;
  std::vector<glm::dvec3> observed_b_;  // pi L (seen and emitter patches)
  std::vector<glm::dvec3> b_;           // current radiosity estimate
  std::vector<glm::dvec3> e_;           // current irradiance
  std::vector<glm::dvec3> rho_;         // per patch
  std::vector<uint8_t> voted_;
  std::vector<NoVote> why_;
  std::vector<glm::dvec3> material_rho_;  // current estimate
  std::vector<glm::dvec3> fill_rho_;      // what hidden patches are filled with (clamped)
  std::vector<uint8_t> estimated_;
  std::vector<uint8_t> channel_missing_;  // per material: a voter set lacked a channel
  double tiny_e_ = 1e-30;
  double median_e_ = 0.0;  // of seen non-emitter patches (luminance, area-weighted)
  double median_seen_e_ = 0.0, median_seen_b_ = 0.0;  // of all seen patches, iteration 1
  std::vector<int> demoted_;
};

bool Estimator::isEmitterNow(size_t i) const {
  const double lum_b = luminance(b_[i]);
  const double lum_e = luminance(e_[i]);
  if (lum_b <= 0.0) return false;
  if (lum_e > tiny_e_ && lum_b > options_.emitter_reflectance * lum_e) return true;
  // Bright with nothing lighting it: the ratio is unreliable where E is negligible.
  return lum_e <= options_.min_vote_irradiance * median_seen_e_ &&
         lum_b > kBrightOverMedianB * median_seen_b_;
}

void Estimator::classify() {
  role_.assign(n_, PatchRole::kHidden);
  observed_b_.assign(n_, glm::dvec3(0.0));
  int non_finite = 0;
  for (size_t i = 0; i < n_; ++i) {
    const PatchObservation& o = observation_.patches[i];
    if (!(o.visible_fraction >= options_.min_observed_fraction) || o.pixels <= 0) continue;
    if (!isFinite(o.radiance)) {
      ++non_finite;  // treated as hidden: a NaN in the photograph must not spread
      continue;
    }
    role_[i] = PatchRole::kSeen;
    observed_b_[i] = glm::max(kPi * o.radiance, glm::dvec3(0.0));
  }
  if (non_finite > 0) {
    result_.notes.push_back(
        format("%d patches have a non-finite radiance in the photograph and are treated as hidden",
               non_finite));
  }
}

void Estimator::gather() {
  e_ = gatherIrradiance(form_factors_, b_);
  double max_e = 0.0;
  for (const glm::dvec3& e : e_) {
    max_e = std::max({max_e, e.r, e.g, e.b});
  }
  tiny_e_ = std::max(1e-12 * max_e, 1e-30);
}

// (EQ1) rho = B / E per channel for seen and emitter patches; hidden patches carry their
// material's fill reflectance.
void Estimator::patchReflectances() {
  rho_.assign(n_, glm::dvec3(0.0));
  for (size_t i = 0; i < n_; ++i) {
    if (role_[i] == PatchRole::kHidden) {
      rho_[i] = fill_rho_[static_cast<size_t>(patches_.patches[i].material)];
      continue;
    }
    for (int c = 0; c < 3; ++c) rho_[i][c] = e_[i][c] > tiny_e_ ? b_[i][c] / e_[i][c] : 0.0;
  }
}

void Estimator::decideEmitters(bool first) {
  if (first) {
    std::vector<int> seen;
    std::vector<double> lum_b(n_), lum_e(n_), weight(n_);
    for (size_t i = 0; i < n_; ++i) {
      lum_b[i] = luminance(b_[i]);
      lum_e[i] = luminance(e_[i]);
      weight[i] = patches_.patches[i].area_m2 * observation_.patches[i].visible_fraction;
      if (role_[i] == PatchRole::kSeen) seen.push_back(static_cast<int>(i));
    }
    median_seen_e_ = areaWeightedMedian(lum_e, weight, seen);
    median_seen_b_ = areaWeightedMedian(lum_b, weight, seen);
    for (int i : seen) {
      if (isEmitterNow(static_cast<size_t>(i))) role_[static_cast<size_t>(i)] = PatchRole::kEmitter;
    }
    return;
  }
  for (size_t i = 0; i < n_; ++i) {
    if (role_[i] != PatchRole::kEmitter) continue;
    const double lum_b = luminance(b_[i]);
    const double lum_e = luminance(e_[i]);
    const bool by_ratio = lum_e > tiny_e_ && lum_b > options_.emitter_reflectance * lum_e;
    const bool by_darkness = lum_e <= options_.min_vote_irradiance * median_seen_e_;
    if (!by_ratio && !by_darkness) {
      role_[i] = PatchRole::kSeen;
      demoted_.push_back(static_cast<int>(i));
    }
  }
}

void Estimator::vote() {
  std::vector<int> seen;
  std::vector<double> lum_e(n_), weight(n_);
  for (size_t i = 0; i < n_; ++i) {
    lum_e[i] = luminance(e_[i]);
    weight[i] = patches_.patches[i].area_m2 * observation_.patches[i].visible_fraction;
    if (role_[i] == PatchRole::kSeen) seen.push_back(static_cast<int>(i));
  }
  median_e_ = areaWeightedMedian(lum_e, weight, seen);
  voted_.assign(n_, 0);
  why_.assign(n_, NoVote::kVotes);
  for (size_t i = 0; i < n_; ++i) {
    if (role_[i] == PatchRole::kHidden) continue;
    const PatchObservation& o = observation_.patches[i];
    NoVote why = NoVote::kVotes;
    if (role_[i] == PatchRole::kEmitter) {
      why = NoVote::kEmitter;
    } else if (!(lum_e[i] > tiny_e_) || lum_e[i] < options_.min_vote_irradiance * median_e_) {
      why = NoVote::kNoIrradiance;
    } else if (!(o.visible_fraction >= options_.min_vote_fraction)) {
      why = NoVote::kPartlySeen;
    } else if (!(o.view_cos >= options_.min_vote_view_cos)) {
      why = NoVote::kGrazing;
    } else if (!(weight[i] > 0.0)) {
      why = NoVote::kPartlySeen;
    }
    why_[i] = why;
    voted_[i] = why == NoVote::kVotes;
  }
}

// (paper step 2) each material's robust average over its voters.
void Estimator::averageMaterials() {
  const size_t m_count = static_cast<size_t>(material_count_);
  std::vector<std::array<std::vector<Sample>, 3>> samples(m_count);
  std::vector<int> voters(m_count, 0);
  std::vector<int> seen_count(m_count, 0), emitter_count(m_count, 0);
  std::vector<double> voting_area(m_count, 0.0);
  for (size_t i = 0; i < n_; ++i) {
    const size_t m = static_cast<size_t>(patches_.patches[i].material);
    if (role_[i] != PatchRole::kHidden) ++seen_count[m];
    if (role_[i] == PatchRole::kEmitter) ++emitter_count[m];
    if (!voted_[i]) continue;
    const double w = patches_.patches[i].area_m2 * observation_.patches[i].visible_fraction;
    ++voters[m];
    voting_area[m] += w;
    for (int c = 0; c < 3; ++c) {
      if (e_[i][c] > tiny_e_) samples[m][static_cast<size_t>(c)].push_back({rho_[i][c], w});
    }
  }
  result_.materials.assign(m_count, MaterialReflectance{});
  material_rho_.assign(m_count, glm::dvec3(0.0));
  estimated_.assign(m_count, 0);
  channel_missing_.assign(m_count, 0);
  for (size_t m = 0; m < m_count; ++m) {
    MaterialReflectance& mat = result_.materials[m];
    mat.voters = voters[m];
    mat.voting_area_m2 = voting_area[m];
    mat.emitter_patches = emitter_count[m];
    if (voters[m] == 0) {
      const bool only_emitters = seen_count[m] > 0 && emitter_count[m] == seen_count[m];
      mat.reflectance = only_emitters ? glm::dvec3(0.0) : options_.unknown_reflectance;
      material_rho_[m] = mat.reflectance;
      continue;
    }
    mat.estimated = true;
    estimated_[m] = 1;
    for (int c = 0; c < 3; ++c) {
      const std::vector<Sample>& s = samples[m][static_cast<size_t>(c)];
      if (s.empty()) {
        mat.reflectance[c] = options_.unknown_reflectance[c];
        channel_missing_[m] = 1;
        continue;
      }
      const RobustAverage avg = robustAverage(s, options_.huber_k);
      mat.reflectance[c] = avg.value;
      mat.spread[c] = avg.spread;
      mat.standard_error[c] = avg.standard_error;
    }
    material_rho_[m] = mat.reflectance;
  }
  fill_rho_.assign(m_count, glm::dvec3(0.0));
  for (size_t m = 0; m < m_count; ++m) {
    fill_rho_[m] = glm::clamp(material_rho_[m], glm::dvec3(0.0), glm::dvec3(1.0));
  }
}

// (paper steps 3-4) hidden patches get B = rho_material E, by Gauss-Seidel sweeps over the hidden
// rows with the newest B (see the file comment).
void Estimator::fill() {
  std::vector<int> hidden;
  for (size_t i = 0; i < n_; ++i) {
    if (role_[i] == PatchRole::kHidden) hidden.push_back(static_cast<int>(i));
  }
  if (hidden.empty()) return;
  for (int sweep = 0; sweep < kFillSweeps; ++sweep) {
    double max_b = 0.0, max_change = 0.0;
    for (int h : hidden) {
      const size_t k = static_cast<size_t>(h);
      const glm::dvec3 e = form_factors_.matrix.rowDot(h, b_);
      const glm::dvec3 b =
          fill_rho_[static_cast<size_t>(patches_.patches[k].material)] * glm::max(e, 0.0);
      const glm::dvec3 d = glm::abs(b - b_[k]);
      max_change = std::max({max_change, d.r, d.g, d.b});
      max_b = std::max({max_b, b.r, b.g, b.b});
      b_[k] = b;
    }
    if (max_change <= kFillSweepTolerance * max_b) break;
  }
}

void Estimator::finish() {
  std::vector<glm::dvec3> sigma;
  e_ = gatherIrradiance(form_factors_, b_, &sigma);
  result_.patches.assign(n_, PatchRadiometry{});
  for (size_t i = 0; i < n_; ++i) {
    PatchRadiometry& p = result_.patches[i];
    const size_t m = static_cast<size_t>(patches_.patches[i].material);
    p.role = role_[i];
    p.voted = voted_[i] != 0;
    p.radiosity = b_[i];
    p.irradiance = e_[i];
    p.irradiance_sigma = sigma[i];
    p.reflectance = rho_[i];
    if (role_[i] == PatchRole::kHidden) p.reflectance = material_rho_[m];
    if (role_[i] == PatchRole::kEmitter) {
      const glm::dvec3 rho_mat = estimated_[m] ? material_rho_[m] : glm::dvec3(0.0);
      p.emitted_radiance = glm::max((b_[i] - rho_mat * e_[i]) / kPi, glm::dvec3(0.0));
      result_.emitters.push_back(static_cast<int>(i));
    }
  }

  // Per material: areas, and why a material has no voter.
  const size_t m_count = static_cast<size_t>(material_count_);
  struct Counts {
    int seen = 0, emitter = 0, partly = 0, grazing = 0, dark = 0;
  };
  std::vector<Counts> counts(m_count);
  for (size_t i = 0; i < n_; ++i) {
    const size_t m = static_cast<size_t>(patches_.patches[i].material);
    MaterialReflectance& mat = result_.materials[m];
    mat.total_area_m2 += patches_.patches[i].area_m2;
    mat.visible_area_m2 += patches_.patches[i].area_m2 * observation_.patches[i].visible_fraction;
    if (role_[i] == PatchRole::kHidden) continue;
    Counts& c = counts[m];
    ++c.seen;
    switch (why_[i]) {
      case NoVote::kEmitter:
        ++c.emitter;
        break;
      case NoVote::kPartlySeen:
        ++c.partly;
        break;
      case NoVote::kGrazing:
        ++c.grazing;
        break;
      case NoVote::kNoIrradiance:
        ++c.dark;
        break;
      case NoVote::kVotes:
        break;
    }
  }
  for (size_t m = 0; m < m_count; ++m) {
    MaterialReflectance& mat = result_.materials[m];
    const Counts& c = counts[m];
    if (!mat.estimated) {
      std::string why;
      if (c.seen == 0) {
        why = "never seen";
      } else {
        why = format("%d seen patches:", c.seen);
        if (c.emitter) why += format(" %d only emitters,", c.emitter);
        if (c.partly) why += format(" %d only partly visible,", c.partly);
        if (c.grazing) why += format(" %d only at a grazing angle,", c.grazing);
        if (c.dark) why += format(" %d with no irradiance,", c.dark);
        if (why.back() == ',') why.pop_back();
      }
      const bool only_emitters = c.seen > 0 && c.emitter == c.seen;
      mat.note =
          format("material %zu has no patch the probe saw well enough (%s): ", m, why.c_str()) +
          (only_emitters ? std::string("it is a light source, reflectance 0")
                         : "reflectance " + rgb(options_.unknown_reflectance) + " assumed");
      result_.notes.push_back(mat.note);
      continue;
    }
    if (channel_missing_[m]) {
      mat.note = format(
          "material %zu: a colour channel receives no irradiance at any voter; that channel is "
          "assumed",
          m);
      result_.notes.push_back(mat.note);
    }
    if (mat.reflectance.r > 1.0 || mat.reflectance.g > 1.0 || mat.reflectance.b > 1.0) {
      mat.note = format(
          "material %zu reflectance %s exceeds 1: light from outside the model or a "
          "hidden lamp reaches it",
          m, rgb(mat.reflectance).c_str());
      result_.notes.push_back(mat.note);
    }
  }

  if (result_.emitters.empty()) {
    result_.notes.push_back(
        "no emitter was seen: the light comes from a source the probe did not see or that is not "
        "in the model, so the reflectances may be too high");
  }
  if (!demoted_.empty()) {
    // One note for all of them (a lit wall next to a hidden region can hold hundreds).
    std::string which;
    for (size_t k = 0; k < demoted_.size() && k < 5; ++k) {
      which += (k ? ", " : "") + std::to_string(demoted_[k]);
    }
    if (demoted_.size() > 5) which += ", ...";
    result_.notes.push_back(
        format("%zu %s (%s) looked like emitters before hole filling but are reflectors once the "
               "hidden regions light them",
               demoted_.size(), demoted_.size() == 1 ? "patch" : "patches", which.c_str()));
  }
  double hidden_area = 0.0;
  int dark_count = 0;
  double dark_area = 0.0;
  for (size_t i = 0; i < n_; ++i) {
    if (role_[i] == PatchRole::kHidden) hidden_area += patches_.patches[i].area_m2;
    if (role_[i] != PatchRole::kHidden && why_[i] == NoVote::kNoIrradiance) {
      ++dark_count;
      dark_area += patches_.patches[i].area_m2;
    }
  }
  const double total_area = [&] {
    double a = 0.0;
    for (const Patch& p : patches_.patches) a += p.area_m2;
    return a;
  }();
  if (hidden_area > 0.0) {
    result_.notes.push_back(
        format("%.2f m^2 (%.1f%%) of the room was never seen and is filled from material "
               "reflectances",
               hidden_area, total_area > 0.0 ? 100.0 * hidden_area / total_area : 0.0));
  }
  if (dark_count > 0) {
    result_.notes.push_back(
        format("%d seen patches (%.2f m^2) receive almost no irradiance from the model and do not "
               "vote",
               dark_count, dark_area));
  }
  if (!result_.converged) {
    result_.notes.push_back(format(
        "hole filling stopped after %d iterations with a change of %.3g (tolerance %.3g)",
        static_cast<int>(result_.iterations.size()), result_.final_change, options_.tolerance));
  }
}

ReflectanceResult Estimator::run() {
  classify();
  b_ = observed_b_;  // hidden patches: 0 (paper step 1, no filling yet)
  fill_rho_.assign(static_cast<size_t>(material_count_), glm::dvec3(0.0));
  bool any_hidden = false;
  for (PatchRole r : role_) any_hidden = any_hidden || r == PatchRole::kHidden;

  std::vector<glm::dvec3> previous;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    if (iteration > 1) fill();
    gather();
    patchReflectances();
    decideEmitters(iteration == 1);
    vote();
    averageMaterials();
    HoleFillIteration row;
    row.reflectance = material_rho_;
    if (!previous.empty()) {
      for (size_t m = 0; m < previous.size(); ++m) {
        const glm::dvec3 d = glm::abs(material_rho_[m] - previous[m]);
        row.max_change = std::max({row.max_change, d.r, d.g, d.b});
      }
    }
    result_.iterations.push_back(row);
    result_.final_change = row.max_change;
    previous = material_rho_;
    // Nothing hidden: the next iteration would repeat this one exactly.
    if (!any_hidden) {
      result_.converged = true;
      break;
    }
    if (iteration > 1 && row.max_change <= options_.tolerance) {
      result_.converged = true;
      break;
    }
  }
  // The reported hidden B is the one the final gather used (consistent with E = F B).
  finish();
  return std::move(result_);
}

}  // namespace

bool ReflectanceOptions::check() const {
  const auto fraction = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  return fraction(min_observed_fraction) && fraction(min_vote_fraction) &&
         std::isfinite(min_vote_view_cos) && min_vote_view_cos >= -1.0 &&
         min_vote_view_cos <= 1.0 && std::isfinite(min_vote_irradiance) &&
         min_vote_irradiance >= 0.0 && std::isfinite(emitter_reflectance) &&
         emitter_reflectance > 0.0 && std::isfinite(huber_k) && huber_k > 0.0 &&
         std::isfinite(tolerance) && tolerance >= 0.0 && max_iterations >= 1 &&
         isFinite(unknown_reflectance) && unknown_reflectance.r >= 0.0 &&
         unknown_reflectance.g >= 0.0 && unknown_reflectance.b >= 0.0;
}

const char* patchRoleName(PatchRole role) {
  switch (role) {
    case PatchRole::kSeen:
      return "seen";
    case PatchRole::kHidden:
      return "hidden";
    case PatchRole::kEmitter:
      return "emitter";
  }
  return "unknown";
}

ReflectanceResult estimateReflectance(const PatchSet& patches, const Observation& observation,
                                      const FormFactors& form_factors, int material_count,
                                      const ReflectanceOptions& options) {
  RELUME_REQUIRE(options.check(), "ReflectanceOptions out of range");
  RELUME_REQUIRE(material_count >= 0, "negative material count");
  const int n = patches.size();
  RELUME_REQUIRE(static_cast<int>(observation.patches.size()) == n,
                 "the observation has " + std::to_string(observation.patches.size()) +
                     " patches, the patch set " + std::to_string(n));
  RELUME_REQUIRE(form_factors.matrix.rows == n && form_factors.matrix.columns == n,
                 "the form factors are " + std::to_string(form_factors.matrix.rows) + " x " +
                     std::to_string(form_factors.matrix.columns) + ", the patch set has " +
                     std::to_string(n) + " patches");
  for (int i = 0; i < n; ++i) {
    const int m = patches.patches[static_cast<size_t>(i)].material;
    RELUME_REQUIRE(m >= 0 && m < material_count, "patch " + std::to_string(i) + " has material " +
                                                     std::to_string(m) + ", not below " +
                                                     std::to_string(material_count));
  }
  const auto start = std::chrono::steady_clock::now();
  Estimator estimator(patches, observation, form_factors, material_count, options);
  ReflectanceResult result = estimator.run();
  result.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace relume
