// Total-degree tensor Legendre basis on [-1, 1]^d, with analytic gradients.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace dem::surrogate {

/// Basis functions phi_a(z) = prod_i P_{a_i}(z_i) for every multi-index a with |a| = sum_i a_i
/// <= degree, where P_n is the Legendre polynomial with P_n(1) = 1. Terms are ordered by total
/// degree, then lexicographically with the first input's exponent decreasing, so the basis of a
/// lower degree is a prefix of the basis of a higher one (size C(d + degree, d)).
/// Legendre rather than monomials: on [-1, 1] the design matrix stays well conditioned up to
/// degree ~10 where z^n columns become nearly parallel.
class PolynomialBasis {
 public:
  /// Highest degree accepted.
  static constexpr int kMaxDegree = 20;

  /// @throws std::invalid_argument if dimension == 0 or degree outside [0, kMaxDegree].
  PolynomialBasis(std::size_t dimension, int degree);

  std::size_t dimension() const { return dimension_; }  ///< number of inputs d
  int degree() const { return degree_; }
  std::size_t size() const { return exponents_.size(); }  ///< number of terms

  /// Multi-index a of every term, in basis order.
  const std::vector<std::vector<int>>& exponents() const { return exponents_; }

  /// Number of terms C(d + degree, d) of a total-degree basis.
  static std::size_t term_count(std::size_t dimension, int degree);

  /// phi(z), one entry per term. @pre z.size() == dimension().
  Eigen::VectorXd evaluate(const Eigen::VectorXd& z) const;

  /// phi(z) and d phi / d z (size() x dimension()). @pre z.size() == dimension().
  void evaluate_with_gradient(const Eigen::VectorXd& z, Eigen::VectorXd* values,
                              Eigen::MatrixXd* gradient) const;

  /// Design matrix A_{s,j} = phi_j(z_s) for rows z_s of `scaled_points` (n x dimension()).
  Eigen::MatrixXd design_matrix(const Eigen::MatrixXd& scaled_points) const;

 private:
  // Legendre values P_0..P_degree (and derivatives) at every coordinate of z, (degree+1) x d.
  void legendre_table(const Eigen::VectorXd& z, Eigen::MatrixXd* values,
                      Eigen::MatrixXd* derivatives) const;

  std::size_t dimension_;
  int degree_;
  std::vector<std::vector<int>> exponents_;
};

/// Legendre polynomial P_n(z) by the three-term recurrence (n+1) P_{n+1} = (2n+1) z P_n - n
/// P_{n-1}.
double legendre(int n, double z);

}  // namespace dem::surrogate
