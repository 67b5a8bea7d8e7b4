// Degree selection by k-fold or leave-one-out cross-validation, then the final least-squares fit.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "surrogate/fit_report.hpp"
#include "surrogate/input_space.hpp"
#include "surrogate/polynomial_model.hpp"

namespace dem::surrogate {

/// Settings of fit_with_cross_validation().
struct CrossValidationOptions {
  /// kKFold or kLeaveOneOut (kNone is refused: use fit_polynomial for a fixed degree).
  CrossValidationMethod method = CrossValidationMethod::kKFold;
  int folds = 5;                  ///< k of k-fold, 2 <= k <= n_samples [-]
  std::uint64_t seed = 20240531;  ///< seed of the fold shuffle (k-fold only)
  int min_degree = 1;             ///< lowest degree tried [-]
  int max_degree = 6;             ///< highest degree tried, if the samples allow it [-]
  /// Parsimony: the chosen degree is the smallest whose CV RMS is at most
  /// (1 + parsimony) * best + 1e-10 * max|y|; the second term absorbs round-off on exact data [-].
  double parsimony = 0.01;
};

/// Fold (0..folds-1) of each of `sample_count` samples: sample perm[s] goes to fold s % folds,
/// perm being a Fisher-Yates shuffle driven by splitmix64(seed). Identical on every platform for a
/// given seed; fold sizes differ by at most one.
/// @throws std::invalid_argument unless 2 <= folds <= sample_count.
std::vector<int> fold_assignment(std::size_t sample_count, int folds, std::uint64_t seed);

/// Chooses a degree per output by cross-validation and fits the model on all samples.
///
/// For each degree p = min_degree..max_degree (stopping at the first p whose training folds have
/// fewer samples than terms or a rank-deficient design), the held-out errors of every sample give,
/// per output, CV RMS = sqrt(mean e^2) and CV max |e|. Each output independently gets the smallest
/// degree within the parsimony margin of its lowest CV RMS (outputs of different smoothness need
/// not share a degree), then every output is refitted on all samples at its degree. The report
/// holds the whole CV RMS table and, per output, the chosen degree, term count, CV RMS, CV max
/// |error| and training RMS.
/// @throws std::invalid_argument for bad data (see validate_training_data), bad options, or when
/// not even min_degree can be cross-validated with these samples.
PolynomialModel fit_with_cross_validation(const InputSpace& inputs,
                                          const std::vector<std::string>& output_names,
                                          const Eigen::MatrixXd& samples,
                                          const Eigen::MatrixXd& outputs,
                                          const CrossValidationOptions& options = {});

}  // namespace dem::surrogate
