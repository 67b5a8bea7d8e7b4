// Tests of the total-degree Legendre basis: size, order, values and analytic gradients.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include "surrogate/polynomial_basis.hpp"

using Catch::Matchers::WithinAbs;
using dem::surrogate::legendre;
using dem::surrogate::PolynomialBasis;

TEST_CASE("Total-degree basis has C(d + p, d) terms ordered by degree", "[surrogate][basis]") {
  CHECK(PolynomialBasis::term_count(1, 4) == 5);
  CHECK(PolynomialBasis::term_count(2, 3) == 10);
  CHECK(PolynomialBasis::term_count(3, 5) == 56);
  CHECK(PolynomialBasis::term_count(4, 10) == 1001);
  const PolynomialBasis basis(2, 3);
  REQUIRE(basis.size() == 10);
  const std::vector<std::vector<int>> expected{{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1},
                                               {0, 2}, {3, 0}, {2, 1}, {1, 2}, {0, 3}};
  CHECK(basis.exponents() == expected);
  // Nested: the degree-2 basis is the first 6 terms of the degree-3 basis.
  const PolynomialBasis lower(2, 2);
  for (std::size_t j = 0; j < lower.size(); ++j) CHECK(lower.exponents()[j] == expected[j]);
}

TEST_CASE("Legendre polynomials match closed forms", "[surrogate][basis]") {
  // P_2 = (3z^2 - 1)/2, P_3 = (5z^3 - 3z)/2, P_n(1) = 1, P_n(-1) = (-1)^n.
  const double z = 0.3;
  CHECK_THAT(legendre(2, z), WithinAbs((3 * z * z - 1) / 2, 1e-15));
  CHECK_THAT(legendre(3, z), WithinAbs((5 * z * z * z - 3 * z) / 2, 1e-15));
  for (int n = 0; n <= 10; ++n) {
    CHECK_THAT(legendre(n, 1.0), WithinAbs(1.0, 1e-14));
    CHECK_THAT(legendre(n, -1.0), WithinAbs(n % 2 ? -1.0 : 1.0, 1e-14));
  }
}

TEST_CASE(
    "Basis values are products of Legendre polynomials and gradients match finite differences",
    "[surrogate][basis]") {
  const PolynomialBasis basis(3, 6);
  const Eigen::Vector3d z(0.31, -0.77, 0.05);
  Eigen::VectorXd phi;
  Eigen::MatrixXd gradient;
  basis.evaluate_with_gradient(z, &phi, &gradient);
  REQUIRE(phi.size() == static_cast<Eigen::Index>(basis.size()));
  CHECK((phi - basis.evaluate(z)).cwiseAbs().maxCoeff() == 0.0);
  for (std::size_t j = 0; j < basis.size(); ++j) {
    const auto& a = basis.exponents()[j];
    const double expected = legendre(a[0], z[0]) * legendre(a[1], z[1]) * legendre(a[2], z[2]);
    CHECK_THAT(phi[static_cast<Eigen::Index>(j)], WithinAbs(expected, 1e-14));
  }
  // Central differences, error O(h^2 * third derivative) ~ 1e-10 for these degrees.
  const double h = 1e-5;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    const Eigen::VectorXd fd = (basis.evaluate(z + e) - basis.evaluate(z - e)) / (2 * h);
    CHECK((fd - gradient.col(k)).cwiseAbs().maxCoeff() < 1e-8);
  }
}

TEST_CASE("Basis refuses a zero dimension or a degree out of range", "[surrogate][basis][errors]") {
  CHECK_THROWS_AS(PolynomialBasis(0, 2), std::invalid_argument);
  CHECK_THROWS_AS(PolynomialBasis(2, -1), std::invalid_argument);
  CHECK_THROWS_AS(PolynomialBasis(2, PolynomialBasis::kMaxDegree + 1), std::invalid_argument);
  CHECK_THROWS_AS(legendre(-1, 0.0), std::invalid_argument);
}
