// Quality report of a surrogate fit: cross-validation and training errors per output.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dem::surrogate {

/// How the generalisation error was estimated.
enum class CrossValidationMethod {
  kNone,         ///< fixed-degree fit, no cross-validation (CV fields are NaN)
  kKFold,        ///< k-fold with a seeded shuffle
  kLeaveOneOut,  ///< leave-one-out, closed form via the hat matrix
};

/// Name used in model files: "none", "k-fold" or "leave-one-out".
std::string cross_validation_method_name(CrossValidationMethod method);

/// Inverse of cross_validation_method_name(). @throws std::invalid_argument for other names.
CrossValidationMethod cross_validation_method_from_name(const std::string& name);

/// Fit quality of one output. All errors are in the output's own units.
struct OutputReport {
  int degree = 0;                 ///< chosen total degree [-]
  std::size_t term_count = 0;     ///< basis terms at that degree [-]
  double training_rms = 0.0;      ///< RMS residual of the final fit on all samples [output units]
  double cv_rms = 0.0;            ///< held-out RMS error, NaN without CV [output units]
  double cv_max_abs_error = 0.0;  ///< largest held-out |error|, NaN without CV [output units]
  double training_min = 0.0;      ///< smallest training value [output units]
  double training_max = 0.0;      ///< largest training value [output units]
};

/// Fit quality of a whole model.
struct FitReport {
  CrossValidationMethod method = CrossValidationMethod::kNone;
  int folds = 0;                 ///< k for kKFold, n_samples for kLeaveOneOut, 0 for kNone
  std::uint64_t seed = 0;        ///< shuffle seed of kKFold (0 otherwise)
  std::size_t sample_count = 0;  ///< training samples [-]
  /// Degrees whose CV error was computed (ascending); empty for kNone.
  std::vector<int> degrees_tried;
  /// CV RMS of every tried degree (rows) and output (columns) [output units].
  Eigen::MatrixXd cv_rms_by_degree;
  std::vector<OutputReport> outputs;  ///< one per model output
};

}  // namespace dem::surrogate
