// Fitted polynomial surrogate: evaluation and Jacobian in original input units, domain-checked.
// SPDX-License-Identifier: MIT
#include "surrogate/polynomial_model.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <utility>

namespace dem::surrogate {

namespace {

int highest_degree(const std::vector<int>& degrees) {
  if (degrees.empty())
    throw std::invalid_argument("PolynomialModel: at least one output is needed");
  for (std::size_t k = 0; k < degrees.size(); ++k) {
    if (degrees[k] < 0 || degrees[k] > PolynomialBasis::kMaxDegree) {
      throw std::invalid_argument("PolynomialModel: output " + std::to_string(k) + " has degree " +
                                  std::to_string(degrees[k]) + " outside [0, " +
                                  std::to_string(PolynomialBasis::kMaxDegree) + "]");
    }
  }
  return *std::max_element(degrees.begin(), degrees.end());
}

}  // namespace

PolynomialModel::PolynomialModel(InputSpace inputs, std::vector<std::string> output_names,
                                 std::vector<int> degrees, Eigen::MatrixXd coefficients,
                                 FitReport report)
    : inputs_(std::move(inputs)),
      output_names_(std::move(output_names)),
      degrees_(std::move(degrees)),
      basis_(inputs_.size(), highest_degree(degrees_)),
      coefficients_(std::move(coefficients)),
      report_(std::move(report)) {
  const std::size_t q = output_names_.size();
  if (degrees_.size() != q) {
    throw std::invalid_argument("PolynomialModel: " + std::to_string(q) + " output names but " +
                                std::to_string(degrees_.size()) + " degrees");
  }
  std::set<std::string> seen;
  for (const std::string& name : output_names_) {
    if (name.empty()) throw std::invalid_argument("PolynomialModel: an output name is empty");
    if (!seen.insert(name).second) {
      throw std::invalid_argument("PolynomialModel: output name '" + name + "' is used twice");
    }
  }
  if (static_cast<std::size_t>(coefficients_.rows()) != basis_.size() ||
      static_cast<std::size_t>(coefficients_.cols()) != q) {
    throw std::invalid_argument("PolynomialModel: coefficients are " +
                                std::to_string(coefficients_.rows()) + " x " +
                                std::to_string(coefficients_.cols()) + ", expected " +
                                std::to_string(basis_.size()) + " x " + std::to_string(q));
  }
  if (!coefficients_.allFinite()) {
    throw std::invalid_argument("PolynomialModel: coefficients contain NaN or inf");
  }
  for (std::size_t k = 0; k < q; ++k) {
    const auto terms =
        static_cast<Eigen::Index>(PolynomialBasis::term_count(inputs_.size(), degrees_[k]));
    const auto column = coefficients_.col(static_cast<Eigen::Index>(k));
    if ((column.tail(column.size() - terms).array() != 0.0).any()) {
      throw std::invalid_argument("PolynomialModel: output '" + output_names_[k] +
                                  "' has nonzero coefficients above its degree " +
                                  std::to_string(degrees_[k]));
    }
  }
  if (report_.outputs.size() != q) {
    throw std::invalid_argument("PolynomialModel: report covers " +
                                std::to_string(report_.outputs.size()) + " outputs, expected " +
                                std::to_string(q));
  }
}

std::size_t PolynomialModel::output_index(const std::string& name) const {
  for (std::size_t k = 0; k < output_names_.size(); ++k) {
    if (output_names_[k] == name) return k;
  }
  throw std::invalid_argument("PolynomialModel: no output is called '" + name + "'");
}

void PolynomialModel::evaluate_scaled(const Eigen::VectorXd& z, Eigen::VectorXd* value,
                                      Eigen::MatrixXd* jacobian_scaled) const {
  if (static_cast<std::size_t>(z.size()) != input_count()) {
    throw std::invalid_argument("PolynomialModel::evaluate_scaled: point has " +
                                std::to_string(z.size()) + " entries, the model has " +
                                std::to_string(input_count()) + " inputs");
  }
  if (jacobian_scaled) {
    Eigen::VectorXd phi;
    Eigen::MatrixXd gradient;
    basis_.evaluate_with_gradient(z, &phi, &gradient);
    if (value) *value = coefficients_.transpose() * phi;
    *jacobian_scaled = coefficients_.transpose() * gradient;
  } else if (value) {
    *value = coefficients_.transpose() * basis_.evaluate(z);
  }
}

void PolynomialModel::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* value,
                               Eigen::MatrixXd* jacobian) const {
  const Eigen::VectorXd z = inputs_.to_scaled(x);  // throws OutOfDomain
  evaluate_scaled(z, value, jacobian);
  if (jacobian) {
    // Chain rule: df/dx_i = df/dz_i * dz_i/dx_i, the map x -> z being diagonal.
    *jacobian = *jacobian * inputs_.scaled_derivative(x).asDiagonal();
  }
}

Eigen::VectorXd PolynomialModel::value(const Eigen::VectorXd& x) const {
  Eigen::VectorXd result;
  evaluate(x, &result, nullptr);
  return result;
}

Eigen::MatrixXd PolynomialModel::jacobian(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd result;
  evaluate(x, nullptr, &result);
  return result;
}

Eigen::MatrixXd PolynomialModel::values(const Eigen::MatrixXd& points) const {
  Eigen::MatrixXd result(points.rows(), static_cast<Eigen::Index>(output_count()));
  for (Eigen::Index s = 0; s < points.rows(); ++s) {
    result.row(s) = value(points.row(s).transpose()).transpose();
  }
  return result;
}

}  // namespace dem::surrogate
