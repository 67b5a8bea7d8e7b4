// Safeguarded root finder for nu(K*) = target at a fixed gap, with a bond-network model.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <vector>

namespace dem::calibrate {

/// Finds K* with nu(K*) = target, nu increasing in K*, from as few evaluations as possible.
///
/// Model: in u = K*^(-3/4), nu is close to a Moebius function (A + B u) / (1 + C u). This
/// generalises the bond-network law nu ~ (1 - 1/K*) / (a + b/K*) (the Voigt bound of a network
/// with normal/shear stiffness ratio K* is (1 - 1/K*) / (4 + 1/K*)); the exponent 3/4 and the
/// curvature prior below were fitted to 19 evaluations per gap on 2k and 20k random packings,
/// where one such function matches nu over K* in [1, 100] to 1e-3 (a fit through three nearby
/// points is far better). Each proposal interpolates the tightest bracketing pair and, when one
/// lies about as near the target, a third sample with that function and inverts it; otherwise
/// (at the start, or when the only other samples are far away, e.g. the bracket ends and the
/// runs of an earlier phase) C comes from the gap-dependent prior. Simulated on those curves:
/// 2 bracket runs + 2 to 3 proposals reach |nu - target| <= 2.5e-5 for any target in range.
/// Safeguard: a proposal outside the bracket [largest K* with nu < target, smallest K* with
/// nu > target], or one after two model steps in a row that failed to halve the error, is
/// replaced by bisection in log K*, so the search always converges once the target is bracketed.
class StiffnessRatioSearch {
 public:
  /// @param target nu to reach [-]; @param K_min, K_max the search range of K* [-].
  /// @param prior_curvature C of the two-sample model, e.g. prior_curvature(gap_ratio).
  StiffnessRatioSearch(double target, double K_min, double K_max, double prior_curvature);

  /// Records nu at K* (samples outside [K_min, K_max] are used by the model only).
  void add(double K_star, double nu);

  /// True when samples below and above the target enclose it.
  bool is_bracketed() const;

  /// The next K* to evaluate, strictly inside the bracket. A sample later added at exactly
  /// this K* counts as a search step (for the stall safeguard); others are free information.
  /// @pre is_bracketed()   @throws std::logic_error otherwise.
  double propose();

  /// Curvature prior C(gap) for u = K*^(-3/4): 0.68 at gap 0.1, 0.09 at 0.4, -0.13 at 1.0
  /// (fitted on random packings of radius ratio 1.66, fraction 0.62), linear in log(gap) between
  /// and constant outside. Only the first proposal depends on it.
  static double prior_curvature(double gap_ratio);

  struct Sample {
    double K_star, nu;
    bool is_step;  ///< evaluated at a proposal of this search
  };
  const std::vector<Sample>& samples() const { return samples_; }

 private:
  double next() const;
  double target_, K_min_, K_max_, prior_;
  std::vector<Sample> samples_;
  double proposed_ = 0.0;  // last proposal
};

}  // namespace dem::calibrate
