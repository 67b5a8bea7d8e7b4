// Fitted polynomial surrogate: evaluation and Jacobian in original input units, domain-checked.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "surrogate/fit_report.hpp"
#include "surrogate/input_space.hpp"
#include "surrogate/polynomial_basis.hpp"

namespace dem::surrogate {

/// Vector-valued polynomial y = f(x) on a box: output k is
///   f_k(x) = sum_j c_{j,k} phi_j(z(x)),   z = InputSpace::to_scaled(x) in [-1, 1]^d,
/// where phi_j are the Legendre terms of PolynomialBasis(d, max_degree()). Each output has its
/// own degree; its coefficients of terms above that degree are zero (the bases are nested).
/// Evaluation outside the box throws OutOfDomain instead of extrapolating.
class PolynomialModel {
 public:
  /// Assembles a model from its parts (used by the fitters and the loader).
  /// `coefficients` is PolynomialBasis::term_count(d, max degree) x output_names.size().
  /// @throws std::invalid_argument on size mismatch, empty/repeated output names, a degree
  /// outside [0, PolynomialBasis::kMaxDegree], non-finite coefficients, nonzero coefficients above
  /// an output's degree, or a report with the wrong number of outputs.
  PolynomialModel(InputSpace inputs, std::vector<std::string> output_names,
                  std::vector<int> degrees, Eigen::MatrixXd coefficients, FitReport report);

  const InputSpace& inputs() const { return inputs_; }
  std::size_t input_count() const { return inputs_.size(); }
  std::size_t output_count() const { return output_names_.size(); }
  const std::vector<std::string>& output_names() const { return output_names_; }
  /// Index of the output called `name`. @throws std::invalid_argument if there is none.
  std::size_t output_index(const std::string& name) const;

  const std::vector<int>& degrees() const { return degrees_; }  ///< per output
  const PolynomialBasis& basis() const { return basis_; }       ///< basis of the highest degree
  /// c_{j,k}: basis().size() x output_count().
  const Eigen::MatrixXd& coefficients() const { return coefficients_; }
  const FitReport& report() const { return report_; }

  /// Free-form provenance (what the model was trained on); saved and loaded verbatim.
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  void set_metadata(std::map<std::string, std::string> metadata) {
    metadata_ = std::move(metadata);
  }

  /// True when x (original units) lies in the training domain; never throws.
  bool is_inside(const Eigen::VectorXd& x) const { return inputs_.is_inside(x); }

  /// f(x), one entry per output.
  /// @throws std::invalid_argument if x.size() != input_count(); OutOfDomain outside the domain.
  Eigen::VectorXd value(const Eigen::VectorXd& x) const;

  /// df/dx (output_count() x input_count()) with respect to the original, untransformed inputs
  /// [output units / input units]. @throws as value().
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& x) const;

  /// f(x) and df/dx in one pass. Either pointer may be null. @throws as value().
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* value, Eigen::MatrixXd* jacobian) const;

  /// f at every row of `points` (n x input_count()); returns n x output_count().
  /// @throws as value() for the first offending row.
  Eigen::MatrixXd values(const Eigen::MatrixXd& points) const;

  /// f and df/dz at scaled coordinates z in [-1, 1]^d (no domain check, z is not clamped).
  /// For optimisers that work on the unit box. Either pointer may be null.
  /// @pre z.size() == input_count().
  void evaluate_scaled(const Eigen::VectorXd& z, Eigen::VectorXd* value,
                       Eigen::MatrixXd* jacobian_scaled) const;

 private:
  InputSpace inputs_;
  std::vector<std::string> output_names_;
  std::vector<int> degrees_;
  PolynomialBasis basis_;
  Eigen::MatrixXd coefficients_;
  FitReport report_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace dem::surrogate
