// Tests of model evaluation: Jacobian in original units and refusal to extrapolate.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>

#include "sample_data.hpp"
#include "surrogate/least_squares_fit.hpp"

using Catch::Matchers::Contains;
using dem::surrogate::fit_polynomial;
using dem::surrogate::InputSpace;
using dem::surrogate::OutOfDomain;
using dem::surrogate::PolynomialModel;
using dem::surrogate::Transform;
using dem::surrogate::test::evaluate_rows;
using dem::surrogate::test::uniform_samples;

namespace {

// Degree-5 fit of smooth non-polynomial functions of three inputs, one of them log-scaled.
PolynomialModel smooth_model() {
  const InputSpace space({{"a", Transform::kLog, 0.01, 1.0},
                          {"b", Transform::kIdentity, -2.0, 2.0},
                          {"c", Transform::kIdentity, 0.0, 5.0}});
  const Eigen::MatrixXd x = uniform_samples(space, 120, 21);
  const Eigen::MatrixXd y = evaluate_rows(x, [](const Eigen::VectorXd& p) {
    return Eigen::Vector2d(std::sin(p[1]) * std::log(p[0]) + p[2] * p[2] / 10.0,
                           std::exp(0.1 * p[2]) * p[1] + std::sqrt(p[0]));
  });
  return fit_polynomial(space, {"f", "g"}, x, y, 5);
}

}  // namespace

TEST_CASE("Jacobian with respect to the original inputs matches central finite differences",
          "[surrogate][model]") {
  const PolynomialModel model = smooth_model();
  const Eigen::MatrixXd points = uniform_samples(model.inputs(), 6, 77);
  for (Eigen::Index s = 0; s < points.rows(); ++s) {
    // Keep the probe away from the bounds so x +- h stays inside.
    const Eigen::VectorXd x =
        model.inputs().from_scaled(0.9 * model.inputs().to_scaled(points.row(s).transpose()));
    const Eigen::MatrixXd jacobian = model.jacobian(x);
    REQUIRE(jacobian.rows() == 2);
    REQUIRE(jacobian.cols() == 3);
    for (Eigen::Index i = 0; i < 3; ++i) {
      // Step relative to the value for the log input, to the width otherwise; the central
      // difference error is O(h^2 f''') ~ 1e-9 of the scale here.
      const double h = i == 0 ? 1e-5 * x[0]
                              : 1e-5 * (model.inputs()[static_cast<std::size_t>(i)].upper -
                                        model.inputs()[static_cast<std::size_t>(i)].lower);
      Eigen::VectorXd plus = x, minus = x;
      plus[i] += h;
      minus[i] -= h;
      const Eigen::VectorXd fd = (model.value(plus) - model.value(minus)) / (2.0 * h);
      for (Eigen::Index k = 0; k < 2; ++k) {
        CHECK(std::abs(fd[k] - jacobian(k, i)) <= 1e-6 * (1.0 + std::abs(jacobian(k, i))));
      }
    }
    Eigen::VectorXd value;
    Eigen::MatrixXd both;
    model.evaluate(x, &value, &both);
    CHECK(value == model.value(x));
    CHECK(both == jacobian);
  }
}

TEST_CASE("Evaluating outside the training domain throws OutOfDomain",
          "[surrogate][model][errors]") {
  const PolynomialModel model = smooth_model();
  const Eigen::Vector3d inside(0.1, 0.5, 2.5);
  CHECK(model.is_inside(inside));
  CHECK_NOTHROW(model.value(inside));
  const Eigen::Vector3d outside(0.1, 0.5, 5.01);
  CHECK_FALSE(model.is_inside(outside));
  CHECK_THROWS_AS(model.value(outside), OutOfDomain);
  CHECK_THROWS_AS(model.jacobian(outside), OutOfDomain);
  CHECK_THROWS_WITH(model.value(Eigen::Vector3d(2.0, 0.5, 2.5)), Contains("input 0 ('a') = 2"));
  Eigen::MatrixXd batch(2, 3);
  batch << 0.1, 0.5, 2.5, 0.1, -2.5, 2.5;
  CHECK_THROWS_AS(model.values(batch), OutOfDomain);
  CHECK(model.values(batch.topRows(1)).row(0).transpose() == model.value(inside));
  CHECK_THROWS_AS(model.value(Eigen::Vector2d(0.1, 0.5)), std::invalid_argument);
  CHECK(model.output_index("g") == 1);
  CHECK_THROWS_AS(model.output_index("h"), std::invalid_argument);
}
