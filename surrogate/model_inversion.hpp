// Inverse use of a surrogate: inputs in the box that make chosen outputs hit target values.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <utility>
#include <vector>

#include "surrogate/polynomial_model.hpp"

namespace dem::surrogate {

/// What to match: f_{outputs[k]}(x) = values[k], with some inputs held at given values.
struct InversionTarget {
  std::vector<std::size_t> outputs;  ///< indices of the targeted outputs (distinct)
  Eigen::VectorXd values;            ///< target of each, same length [output units]
  /// (input index, value) pairs held fixed [input units]; the other inputs are solved for.
  std::vector<std::pair<std::size_t, double>> fixed_inputs;
};

/// Settings of invert().
struct InversionOptions {
  /// Output k is matched when |f_k - target_k| <= relative_tolerance * s_k, with
  /// s_k = max(|target_k|, training_max_k - training_min_k) so that a target of 0 still has a
  /// scale. The residuals are weighted by 1 / (relative_tolerance * s_k) in the least squares [-].
  double relative_tolerance = 1e-8;
  int starts_per_dimension = 3;  ///< start grid z = -2/3, 0, 2/3 per free input (scaled) [-]
  int max_iterations = 200;      ///< Levenberg-Marquardt iterations per start [-]
  /// Points of the grid that bounds the reachable range when the target is missed, in total over
  /// the free inputs (at least 3 per input, at most 101) [-].
  int range_grid_points = 4096;
};

/// Smallest and largest value of one output over the box (fixed inputs held).
struct OutputRange {
  std::size_t output = 0;
  double min = 0.0;        ///< [output units]
  double max = 0.0;        ///< [output units]
  Eigen::VectorXd argmin;  ///< inputs where min is attained [input units]
  Eigen::VectorXd argmax;  ///< inputs where max is attained [input units]
};

/// Outcome of invert(); the Ceres/NLopt-style report instead of an exception on failure.
struct InversionResult {
  bool converged = false;    ///< every targeted output within tolerance
  Eigen::VectorXd inputs;    ///< best inputs found, all of them, fixed ones included [input units]
  Eigen::VectorXd values;    ///< targeted outputs at `inputs` [output units]
  Eigen::VectorXd residual;  ///< values - targets [output units]
  /// max_k |residual_k| / (relative_tolerance * s_k); converged iff <= 1 [-].
  double scaled_residual = 0.0;
  int iterations = 0;  ///< Levenberg-Marquardt iterations, summed over all starts [-]
  int starts = 0;      ///< starting points tried [-]
  /// Reachable range of every targeted output (same order as the targets); filled only when
  /// !converged, so a caller can say "nu = 0.45 is out of reach: reachable [0.01, 0.27]".
  std::vector<OutputRange> reachable;
};

/// Finds inputs x in the training box with f_k(x) = target_k for the targeted outputs.
///
/// Works in scaled coordinates z in [-1, 1]^m of the m free inputs: bounded Levenberg-Marquardt
/// (damping lambda * max_j (J^T J)_jj * I; steps projected onto the box; inputs on a bound whose
/// gradient points outwards are held for that step) from the points of a
/// starts_per_dimension^m grid, nearest the box centre first. The first start that converges
/// wins. If none does, the reachable ranges are computed and their extremes compete as further
/// starts; the smallest weighted residual wins. The result is deterministic. Fewer targets than
/// free inputs give one of many solutions; more give the weighted least-squares compromise.
/// @throws std::invalid_argument on an empty/mismatched target, an output or input index out of
/// range or repeated, a non-finite target or bad options; OutOfDomain if a fixed input lies outside
/// the domain.
InversionResult invert(const PolynomialModel& model, const InversionTarget& target,
                       const InversionOptions& options = {});

/// Range of output `output` over the box with `fixed_inputs` held: the extremes of a grid of about
/// `grid_points` points over the free inputs (box corners included), each refined by projected
/// gradient descent. Both ends are attained values, so [min, max] lies inside the true range.
/// @throws std::invalid_argument / OutOfDomain as invert().
OutputRange reachable_range(const PolynomialModel& model, std::size_t output,
                            const std::vector<std::pair<std::size_t, double>>& fixed_inputs = {},
                            int grid_points = 4096);

}  // namespace dem::surrogate
