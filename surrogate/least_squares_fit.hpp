// Fixed-degree least-squares fit of a polynomial surrogate to several outputs at once.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "surrogate/input_space.hpp"
#include "surrogate/polynomial_model.hpp"

namespace dem::surrogate {

/// Checks training data before a fit: `samples` is n x inputs.size() (one sample per row, original
/// units), `outputs` is n x output_names.size(); n >= 1, every value finite and every sample inside
/// `inputs` (with InputSpace::kTolerance).
/// @throws std::invalid_argument naming the offending row/column otherwise.
void validate_training_data(const InputSpace& inputs, const std::vector<std::string>& output_names,
                            const Eigen::MatrixXd& samples, const Eigen::MatrixXd& outputs);

/// Scaled coordinates (n x d) of every sample row, clamped to [-1, 1].
/// @throws OutOfDomain for a sample outside `inputs`.
Eigen::MatrixXd scaled_samples(const InputSpace& inputs, const Eigen::MatrixXd& samples);

/// Least-squares solution C of design * C = rhs by column-pivoting Householder QR. Returns false
/// (outputs untouched) when design has fewer rows than columns or is numerically rank deficient
/// (|R_jj| <= 1e-10 max |R_ii|). If `leverage` is given it receives the hat-matrix diagonal
/// h_ss = [A (A^T A)^-1 A^T]_ss, used for closed-form leave-one-out errors e_s / (1 - h_ss).
bool solve_least_squares(const Eigen::MatrixXd& design, const Eigen::MatrixXd& rhs,
                         Eigen::MatrixXd* coefficients, Eigen::VectorXd* leverage = nullptr);

/// Fits every output with a total-degree-`degree` Legendre polynomial in the scaled inputs by
/// least squares. The report has method kNone (CV fields NaN) and the training errors.
/// @throws std::invalid_argument for bad data (see validate_training_data), a degree outside
/// [0, PolynomialBasis::kMaxDegree], fewer samples than basis terms, or samples that do not
/// determine the polynomial (rank-deficient design, e.g. all samples on a line in 2-D).
PolynomialModel fit_polynomial(const InputSpace& inputs,
                               const std::vector<std::string>& output_names,
                               const Eigen::MatrixXd& samples, const Eigen::MatrixXd& outputs,
                               int degree);

}  // namespace dem::surrogate
