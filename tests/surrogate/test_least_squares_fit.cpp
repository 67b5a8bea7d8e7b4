// Tests of fixed-degree least-squares fits: exact recovery of polynomials and refusal of bad data.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "sample_data.hpp"
#include "surrogate/least_squares_fit.hpp"
#include "surrogate/polynomial_basis.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dem::surrogate::fit_polynomial;
using dem::surrogate::InputSpace;
using dem::surrogate::legendre;
using dem::surrogate::Transform;
using dem::surrogate::test::evaluate_rows;
using dem::surrogate::test::uniform_samples;

namespace {

// Cubic in two variables written with monomials on a box that is not [-1, 1]^2.
double cubic(double x, double y) {
  return 1.0 + 2.0 * x - 3.0 * y + 0.5 * x * x - x * y + 0.25 * y * y + 0.1 * x * x * x -
         0.2 * x * x * y + 0.3 * x * y * y - 0.05 * y * y * y;
}

}  // namespace

TEST_CASE("Fit recovers the Legendre coefficients of a known degree-3 polynomial in 2-D",
          "[surrogate][fit]") {
  // On [-1, 1]^2 with identity transforms z = x, so f = sum_j c_j phi_j(x) is in the model's
  // span and least squares must return c to round-off.
  const InputSpace space(
      {{"x", Transform::kIdentity, -1.0, 1.0}, {"y", Transform::kIdentity, -1.0, 1.0}});
  const dem::surrogate::PolynomialBasis basis(2, 3);
  Eigen::VectorXd c(10);
  c << 0.7, -1.2, 0.4, 2.0, -0.3, 0.9, -0.6, 0.25, 1.5, -0.8;
  const Eigen::MatrixXd x = uniform_samples(space, 40, 11);
  const Eigen::MatrixXd y = evaluate_rows(x, [&](const Eigen::VectorXd& p) {
    return Eigen::VectorXd::Constant(1, basis.evaluate(p).dot(c));
  });
  const auto model = fit_polynomial(space, {"f"}, x, y, 3);
  REQUIRE(model.coefficients().rows() == 10);
  CHECK((model.coefficients().col(0) - c).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(model.report().outputs[0].training_rms < 1e-13);
  CHECK(model.report().outputs[0].term_count == 10);
  CHECK(model.report().sample_count == 40);
  CHECK(std::isnan(model.report().outputs[0].cv_rms));
}

TEST_CASE("Fit of two outputs reproduces monomial cubics on a shifted box", "[surrogate][fit]") {
  const InputSpace space(
      {{"x", Transform::kIdentity, 2.0, 5.0}, {"y", Transform::kIdentity, -1.0, 3.0}});
  const auto truth = [](const Eigen::VectorXd& p) {
    return Eigen::Vector2d(cubic(p[0], p[1]), 4.0 - p[0] * p[1] * p[1]);
  };
  const Eigen::MatrixXd x = uniform_samples(space, 30, 3);
  const auto model = fit_polynomial(space, {"f", "g"}, x, evaluate_rows(x, truth), 3);
  const Eigen::MatrixXd test_points = uniform_samples(space, 20, 99);
  for (Eigen::Index s = 0; s < test_points.rows(); ++s) {
    const Eigen::VectorXd p = test_points.row(s).transpose();
    const Eigen::VectorXd expected = truth(p);
    const Eigen::VectorXd got = model.value(p);
    CHECK_THAT(got[0], WithinAbs(expected[0], 1e-10 * (1.0 + std::abs(expected[0]))));
    CHECK_THAT(got[1], WithinAbs(expected[1], 1e-10 * (1.0 + std::abs(expected[1]))));
  }
}

TEST_CASE("Fit with a log transform recovers f = a + b ln x exactly at degree 1",
          "[surrogate][fit]") {
  const double a = 3.0, b = 2.0;
  const InputSpace space({{"x", Transform::kLog, 1e-3, 10.0}});
  const Eigen::MatrixXd x = uniform_samples(space, 8, 5);
  const Eigen::MatrixXd y = x.array().log() * b + a;
  const auto model = fit_polynomial(space, {"f"}, x, y, 1);
  for (double xi : {1e-3, 2.7e-3, 0.05, 1.0, 7.5, 10.0}) {
    const Eigen::VectorXd p = Eigen::VectorXd::Constant(1, xi);
    CHECK_THAT(model.value(p)[0], WithinRel(a + b * std::log(xi), 1e-13));
    // df/dx = b / x: the Jacobian is with respect to x itself, not ln x.
    CHECK_THAT(model.jacobian(p)(0, 0), WithinRel(b / xi, 1e-12));
  }
}

TEST_CASE("Fit refuses too few samples, NaN/inf data, samples outside the domain and bad sizes",
          "[surrogate][fit][errors]") {
  const InputSpace space(
      {{"x", Transform::kIdentity, 0.0, 1.0}, {"y", Transform::kIdentity, 0.0, 1.0}});
  Eigen::MatrixXd x = uniform_samples(space, 12, 1);
  Eigen::MatrixXd y = x.rowwise().sum();

  // Degree 4 in 2-D has 15 terms > 12 samples.
  CHECK_THROWS_WITH(fit_polynomial(space, {"f"}, x, y, 4),
                    Contains("12 samples are fewer than the 15"));
  CHECK_THROWS_AS(fit_polynomial(space, {"f"}, x, y, -1), std::invalid_argument);
  CHECK_THROWS_AS(fit_polynomial(space, {"f"}, x, y, 99), std::invalid_argument);
  CHECK_THROWS_AS(fit_polynomial(space, {"f", "g"}, x, y, 1), std::invalid_argument);
  CHECK_THROWS_AS(fit_polynomial(space, {"f"}, x.topRows(5), y, 1), std::invalid_argument);
  CHECK_THROWS_AS(fit_polynomial(space, {"f"}, Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 1), 0),
                  std::invalid_argument);

  Eigen::MatrixXd bad_x = x;
  bad_x(3, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(fit_polynomial(space, {"f"}, bad_x, y, 1), Contains("sample 3, input 1"));
  Eigen::MatrixXd bad_y = y;
  bad_y(7, 0) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(fit_polynomial(space, {"f"}, x, bad_y, 1), Contains("sample 7, output 0"));
  bad_x = x;
  bad_x(2, 0) = 1.5;
  CHECK_THROWS_WITH(fit_polynomial(space, {"f"}, bad_x, y, 1),
                    Contains("outside the training domain"));

  // Samples on the diagonal x = y cannot separate x from y: rank-deficient design.
  Eigen::MatrixXd aligned(12, 2);
  for (int s = 0; s < 12; ++s) aligned.row(s) = Eigen::RowVector2d::Constant(s / 11.0);
  CHECK_THROWS_WITH(fit_polynomial(space, {"f"}, aligned, y, 1), Contains("rank-deficient"));
}
