// Moebius-model inverse interpolation in u = K*^(-3/4), safeguarded by bisection in log K*.
// SPDX-License-Identifier: MIT
#include "calibrate/stiffness_ratio_search.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dem::calibrate {
namespace {

constexpr double kExponent = 0.75;

double u_of(double K) { return std::pow(K, -kExponent); }
double K_of(double u) { return std::pow(u, -1.0 / kExponent); }

}  // namespace

StiffnessRatioSearch::StiffnessRatioSearch(double target, double K_min, double K_max,
                                           double prior_curvature)
    : target_(target), K_min_(K_min), K_max_(K_max), prior_(prior_curvature) {
  if (!(K_min > 0.0) || !(K_max > K_min) || !std::isfinite(target)) {
    throw std::invalid_argument("StiffnessRatioSearch: need 0 < K_min < K_max, finite target");
  }
}

double StiffnessRatioSearch::prior_curvature(double gap_ratio) {
  const double g[3] = {std::log(0.1), std::log(0.4), std::log(1.0)};
  const double c[3] = {0.68, 0.09, -0.13};
  const double t = std::log(std::max(gap_ratio, 1e-12));
  if (t <= g[0]) return c[0];
  if (t >= g[2]) return c[2];
  const int k = t < g[1] ? 0 : 1;
  return c[k] + (c[k + 1] - c[k]) * (t - g[k]) / (g[k + 1] - g[k]);
}

void StiffnessRatioSearch::add(double K_star, double nu) {
  if (!(K_star > 0.0) || !std::isfinite(nu)) return;
  for (const Sample& s : samples_)
    if (s.K_star == K_star) return;
  samples_.push_back({K_star, nu, K_star == proposed_});
}

bool StiffnessRatioSearch::is_bracketed() const {
  bool below = false, above = false;
  for (const Sample& s : samples_) {
    if (s.K_star < K_min_ || s.K_star > K_max_) continue;
    below = below || s.nu <= target_;
    above = above || s.nu >= target_;
  }
  return below && above;
}

double StiffnessRatioSearch::propose() {
  proposed_ = next();
  return proposed_;
}

double StiffnessRatioSearch::next() const {
  double K_lo = 0.0, K_hi = INFINITY;  // bracket
  for (const Sample& s : samples_) {
    if (s.K_star < K_min_ || s.K_star > K_max_) continue;
    if (s.nu <= target_) K_lo = std::max(K_lo, s.K_star);
    if (s.nu >= target_) K_hi = std::min(K_hi, s.K_star);
  }
  if (!(K_lo > 0.0) || !std::isfinite(K_hi)) {
    throw std::logic_error("StiffnessRatioSearch::propose: the target is not bracketed");
  }
  if (K_lo >= K_hi) return K_lo;  // nu = target exactly at a sample
  const double bisection = std::sqrt(K_lo * K_hi);

  // Model samples. The tightest bracket (nearest sample below and above the target) always;
  // a third sample only when it is about as near the target as they are (a far one makes the
  // three-point fit global, and the Moebius form is accurate locally, not over the whole
  // range) and not crowded onto one of them (two near-coincident samples fix the curvature
  // badly). Otherwise the curvature comes from the prior.
  const Sample* below = nullptr;
  const Sample* above = nullptr;
  for (const Sample& s : samples_) {
    if (s.K_star < K_min_ || s.K_star > K_max_) continue;
    if (s.nu <= target_ && (!below || s.nu > below->nu)) below = &s;
    if (s.nu >= target_ && (!above || s.nu < above->nu)) above = &s;
  }
  const double reach = std::max(target_ - below->nu, above->nu - target_);
  const Sample* third = nullptr;
  for (const Sample& s : samples_) {
    if (&s == below || &s == above) continue;
    const double error = std::abs(s.nu - target_);
    if (error > 4.0 * reach) continue;
    const bool is_crowded = std::abs(s.nu - below->nu) < 0.1 * (target_ - below->nu) ||
                            std::abs(s.nu - above->nu) < 0.1 * (above->nu - target_);
    if (is_crowded) continue;
    if (!third || error < std::abs(third->nu - target_)) third = &s;
  }
  double A, B, C;
  if (third) {
    // (A + B u)/(1 + C u) = nu  <=>  A + B u - C u nu = nu: linear in (A, B, C).
    Eigen::Matrix3d M;
    Eigen::Vector3d rhs;
    int k = 0;
    for (const Sample* s : {below, above, third}) {
      const double u = u_of(s->K_star);
      M.row(k) << 1.0, u, -u * s->nu;
      rhs[k++] = s->nu;
    }
    const Eigen::Vector3d p = M.fullPivLu().solve(rhs);
    A = p[0];
    B = p[1];
    C = p[2];
  } else {
    // Two samples: C from the prior, then A + B u = nu (1 + C u) is linear in (A, B).
    const double u0 = u_of(below->K_star), u1 = u_of(above->K_star);
    C = prior_;
    const double r0 = below->nu * (1.0 + C * u0), r1 = above->nu * (1.0 + C * u1);
    B = (r0 - r1) / (u0 - u1);
    A = r0 - B * u0;
  }
  const double denominator = B - C * target_;
  if (!std::isfinite(A + B + C) || !(std::abs(denominator) > 0.0)) return bisection;
  const double u = (target_ - A) / denominator;
  if (!(u > 0.0) || !std::isfinite(u)) return bisection;
  const double K = K_of(u);
  if (!(K > K_lo * (1.0 + 1e-12) && K < K_hi * (1.0 - 1e-12))) return bisection;
  // Bisect after two model steps in a row that failed to halve the best error so far: the
  // model is then poor here, and bisection guarantees progress.
  int stalled = 0;
  double best = INFINITY;
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    const double error = std::abs(samples_[k].nu - target_);
    if (samples_[k].is_step) stalled = error > 0.5 * best ? stalled + 1 : 0;
    best = std::min(best, error);
  }
  if (stalled >= 2) return bisection;
  return K;
}

}  // namespace dem::calibrate
