// Total-degree tensor Legendre basis on [-1, 1]^d, with analytic gradients.
// SPDX-License-Identifier: MIT
#include "surrogate/polynomial_basis.hpp"

#include <stdexcept>
#include <string>

namespace dem::surrogate {

namespace {

// Appends every multi-index over inputs [position, d) whose entries sum to `remaining`, first
// input's exponent decreasing.
void append_exponents(std::size_t position, int remaining, std::vector<int>* current,
                      std::vector<std::vector<int>>* out) {
  if (position + 1 == current->size()) {
    (*current)[position] = remaining;
    out->push_back(*current);
    return;
  }
  for (int e = remaining; e >= 0; --e) {
    (*current)[position] = e;
    append_exponents(position + 1, remaining - e, current, out);
  }
}

}  // namespace

double legendre(int n, double z) {
  if (n < 0) throw std::invalid_argument("legendre: negative order " + std::to_string(n));
  double previous = 1.0, current = z;
  if (n == 0) return previous;
  for (int k = 1; k < n; ++k) {
    const double next = ((2.0 * k + 1.0) * z * current - k * previous) / (k + 1.0);
    previous = current;
    current = next;
  }
  return current;
}

std::size_t PolynomialBasis::term_count(std::size_t dimension, int degree) {
  // C(d + p, p) built incrementally; every partial product is itself a binomial coefficient.
  std::size_t count = 1;
  for (int k = 1; k <= degree; ++k) {
    count = count * (dimension + static_cast<std::size_t>(k)) / static_cast<std::size_t>(k);
  }
  return count;
}

PolynomialBasis::PolynomialBasis(std::size_t dimension, int degree)
    : dimension_(dimension), degree_(degree) {
  if (dimension == 0) throw std::invalid_argument("PolynomialBasis: dimension must be >= 1");
  if (degree < 0 || degree > kMaxDegree) {
    throw std::invalid_argument("PolynomialBasis: degree " + std::to_string(degree) +
                                " outside [0, " + std::to_string(kMaxDegree) + "]");
  }
  std::vector<int> current(dimension, 0);
  for (int total = 0; total <= degree; ++total) append_exponents(0, total, &current, &exponents_);
}

void PolynomialBasis::legendre_table(const Eigen::VectorXd& z, Eigen::MatrixXd* values,
                                     Eigen::MatrixXd* derivatives) const {
  const auto d = static_cast<Eigen::Index>(dimension_);
  values->resize(degree_ + 1, d);
  if (derivatives) derivatives->resize(degree_ + 1, d);
  for (Eigen::Index i = 0; i < d; ++i) {
    auto& p = *values;
    p(0, i) = 1.0;
    if (degree_ >= 1) p(1, i) = z[i];
    for (int n = 1; n < degree_; ++n) {
      p(n + 1, i) = ((2.0 * n + 1.0) * z[i] * p(n, i) - n * p(n - 1, i)) / (n + 1.0);
    }
    if (derivatives) {
      // P'_{n+1} = P'_{n-1} + (2n+1) P_n, with P'_0 = 0 and P'_1 = 1.
      auto& dp = *derivatives;
      dp(0, i) = 0.0;
      if (degree_ >= 1) dp(1, i) = 1.0;
      for (int n = 1; n < degree_; ++n) dp(n + 1, i) = dp(n - 1, i) + (2.0 * n + 1.0) * p(n, i);
    }
  }
}

Eigen::VectorXd PolynomialBasis::evaluate(const Eigen::VectorXd& z) const {
  Eigen::MatrixXd p;
  legendre_table(z, &p, nullptr);
  Eigen::VectorXd phi(static_cast<Eigen::Index>(size()));
  for (std::size_t j = 0; j < size(); ++j) {
    double product = 1.0;
    for (std::size_t i = 0; i < dimension_; ++i) {
      product *= p(exponents_[j][i], static_cast<Eigen::Index>(i));
    }
    phi[static_cast<Eigen::Index>(j)] = product;
  }
  return phi;
}

void PolynomialBasis::evaluate_with_gradient(const Eigen::VectorXd& z, Eigen::VectorXd* values,
                                             Eigen::MatrixXd* gradient) const {
  Eigen::MatrixXd p, dp;
  legendre_table(z, &p, &dp);
  const auto n = static_cast<Eigen::Index>(size());
  const auto d = static_cast<Eigen::Index>(dimension_);
  values->resize(n);
  gradient->resize(n, d);
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::vector<int>& a = exponents_[static_cast<std::size_t>(j)];
    double product = 1.0;
    for (Eigen::Index i = 0; i < d; ++i) product *= p(a[i], i);
    (*values)[j] = product;
    // Product rule term by term; no division by P_{a_i}, which may vanish.
    for (Eigen::Index k = 0; k < d; ++k) {
      double g = dp(a[k], k);
      for (Eigen::Index i = 0; i < d; ++i) {
        if (i != k) g *= p(a[i], i);
      }
      (*gradient)(j, k) = g;
    }
  }
}

Eigen::MatrixXd PolynomialBasis::design_matrix(const Eigen::MatrixXd& scaled_points) const {
  if (scaled_points.cols() != static_cast<Eigen::Index>(dimension_)) {
    throw std::invalid_argument("PolynomialBasis::design_matrix: points have " +
                                std::to_string(scaled_points.cols()) + " columns, expected " +
                                std::to_string(dimension_));
  }
  Eigen::MatrixXd a(scaled_points.rows(), static_cast<Eigen::Index>(size()));
  for (Eigen::Index s = 0; s < scaled_points.rows(); ++s) {
    a.row(s) = evaluate(scaled_points.row(s).transpose()).transpose();
  }
  return a;
}

}  // namespace dem::surrogate
