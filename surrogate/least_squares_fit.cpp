// Fixed-degree least-squares fit of a polynomial surrogate to several outputs at once.
// SPDX-License-Identifier: MIT
#include "surrogate/least_squares_fit.hpp"

#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "surrogate/polynomial_basis.hpp"

namespace dem::surrogate {

namespace {

constexpr double kRankTolerance = 1e-10;  // relative pivot size below which QR declares rank loss

}  // namespace

void validate_training_data(const InputSpace& inputs, const std::vector<std::string>& output_names,
                            const Eigen::MatrixXd& samples, const Eigen::MatrixXd& outputs) {
  if (samples.rows() == 0) throw std::invalid_argument("fit: no training samples");
  if (static_cast<std::size_t>(samples.cols()) != inputs.size()) {
    throw std::invalid_argument("fit: samples have " + std::to_string(samples.cols()) +
                                " columns but the domain has " + std::to_string(inputs.size()) +
                                " inputs");
  }
  if (outputs.rows() != samples.rows()) {
    throw std::invalid_argument("fit: " + std::to_string(samples.rows()) + " samples but " +
                                std::to_string(outputs.rows()) + " output rows");
  }
  if (static_cast<std::size_t>(outputs.cols()) != output_names.size()) {
    throw std::invalid_argument("fit: outputs have " + std::to_string(outputs.cols()) +
                                " columns but " + std::to_string(output_names.size()) +
                                " output names are given");
  }
  if (output_names.empty()) throw std::invalid_argument("fit: at least one output is needed");
  for (Eigen::Index s = 0; s < samples.rows(); ++s) {
    for (Eigen::Index i = 0; i < samples.cols(); ++i) {
      if (!std::isfinite(samples(s, i))) {
        throw std::invalid_argument("fit: sample " + std::to_string(s) + ", input " +
                                    std::to_string(i) + " ('" + inputs[i].name +
                                    "') is NaN or inf");
      }
    }
    for (Eigen::Index k = 0; k < outputs.cols(); ++k) {
      if (!std::isfinite(outputs(s, k))) {
        throw std::invalid_argument("fit: sample " + std::to_string(s) + ", output " +
                                    std::to_string(k) + " ('" +
                                    output_names[static_cast<std::size_t>(k)] + "') is NaN or inf");
      }
    }
    try {
      inputs.check_inside(samples.row(s).transpose());
    } catch (const OutOfDomain& e) {
      throw std::invalid_argument("fit: sample " + std::to_string(s) + ": " + e.what());
    }
  }
}

Eigen::MatrixXd scaled_samples(const InputSpace& inputs, const Eigen::MatrixXd& samples) {
  Eigen::MatrixXd z(samples.rows(), samples.cols());
  for (Eigen::Index s = 0; s < samples.rows(); ++s) {
    z.row(s) = inputs.to_scaled(samples.row(s).transpose()).transpose();
  }
  return z;
}

bool solve_least_squares(const Eigen::MatrixXd& design, const Eigen::MatrixXd& rhs,
                         Eigen::MatrixXd* coefficients, Eigen::VectorXd* leverage) {
  if (design.rows() < design.cols()) return false;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design.rows(), design.cols());
  qr.setThreshold(kRankTolerance);
  qr.compute(design);
  if (qr.rank() < design.cols()) return false;
  *coefficients = qr.solve(rhs);
  if (leverage) {
    // h_ss = |row s of the thin Q|^2, Q spanning the column space of the design.
    const Eigen::MatrixXd thin_q =
        qr.householderQ() * Eigen::MatrixXd::Identity(design.rows(), design.cols());
    *leverage = thin_q.rowwise().squaredNorm();
  }
  return true;
}

PolynomialModel fit_polynomial(const InputSpace& inputs,
                               const std::vector<std::string>& output_names,
                               const Eigen::MatrixXd& samples, const Eigen::MatrixXd& outputs,
                               int degree) {
  validate_training_data(inputs, output_names, samples, outputs);
  const PolynomialBasis basis(inputs.size(), degree);  // checks the degree range
  const auto n = static_cast<std::size_t>(samples.rows());
  if (n < basis.size()) {
    throw std::invalid_argument("fit: " + std::to_string(n) + " samples are fewer than the " +
                                std::to_string(basis.size()) + " terms of a degree-" +
                                std::to_string(degree) + " polynomial in " +
                                std::to_string(inputs.size()) + " inputs");
  }
  const Eigen::MatrixXd design = basis.design_matrix(scaled_samples(inputs, samples));
  Eigen::MatrixXd coefficients;
  if (!solve_least_squares(design, outputs, &coefficients)) {
    throw std::invalid_argument("fit: the " + std::to_string(n) +
                                " samples do not determine a degree-" + std::to_string(degree) +
                                " polynomial (rank-deficient design: repeated or aligned samples)");
  }
  const Eigen::MatrixXd residual = design * coefficients - outputs;

  FitReport report;
  report.method = CrossValidationMethod::kNone;
  report.sample_count = n;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index k = 0; k < outputs.cols(); ++k) {
    OutputReport out;
    out.degree = degree;
    out.term_count = basis.size();
    out.training_rms = std::sqrt(residual.col(k).squaredNorm() / static_cast<double>(n));
    out.cv_rms = nan;
    out.cv_max_abs_error = nan;
    out.training_min = outputs.col(k).minCoeff();
    out.training_max = outputs.col(k).maxCoeff();
    report.outputs.push_back(out);
  }
  return PolynomialModel(inputs, output_names, std::vector<int>(output_names.size(), degree),
                         coefficients, report);
}

}  // namespace dem::surrogate
