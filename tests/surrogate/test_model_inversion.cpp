// Tests of model inversion: round trips, fixed inputs and unreachable targets.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>

#include "sample_data.hpp"
#include "surrogate/least_squares_fit.hpp"
#include "surrogate/model_inversion.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dem::surrogate::fit_polynomial;
using dem::surrogate::InputSpace;
using dem::surrogate::InversionTarget;
using dem::surrogate::invert;
using dem::surrogate::OutOfDomain;
using dem::surrogate::PolynomialModel;
using dem::surrogate::reachable_range;
using dem::surrogate::Transform;
using dem::surrogate::test::evaluate_rows;
using dem::surrogate::test::uniform_samples;

namespace {

// Two outputs of (K, g), K log-scaled, exactly quadratic in (ln K, g), with
//   dE/ds = 2 + 5g > 0, dnu/dg = 0.8 > 0, dE/dg > 0 > dnu/ds (s = ln K),
// so the 2x2 Jacobian determinant is positive on the box and the inverse is unique.
Eigen::VectorXd stiffness_and_poisson(const Eigen::VectorXd& p) {
  const double s = std::log(p[0]), g = p[1];
  return Eigen::Vector2d(1.0 + 2.0 * s + 30.0 * g + 5.0 * s * g,
                         0.25 - 0.03 * s + 0.8 * g - 0.002 * s * s);
}

PolynomialModel stiffness_model() {
  const InputSpace space(
      {{"K_star", Transform::kLog, 1.0, 100.0}, {"gap", Transform::kIdentity, 0.01, 0.1}});
  const Eigen::MatrixXd x = uniform_samples(space, 30, 5);
  return fit_polynomial(space, {"E_star", "nu"}, x, evaluate_rows(x, stiffness_and_poisson), 2);
}

// A bump with its maximum 0.27 at the interior, off-grid point (0.37, 0.61) and its minimum 0.01
// at the corner (1, 0): a = 0.26 / (0.63^2 + 0.61^2) makes f(1, 0) = 0.01.
constexpr double kBumpCurvature = 0.26 / (0.63 * 0.63 + 0.61 * 0.61);
Eigen::VectorXd bump(const Eigen::VectorXd& p) {
  const double dx = p[0] - 0.37, dy = p[1] - 0.61;
  return Eigen::VectorXd::Constant(1, 0.27 - kBumpCurvature * (dx * dx + dy * dy));
}

PolynomialModel bump_model() {
  const InputSpace space(
      {{"x", Transform::kIdentity, 0.0, 1.0}, {"y", Transform::kIdentity, 0.0, 1.0}});
  const Eigen::MatrixXd x = uniform_samples(space, 20, 9);
  return fit_polynomial(space, {"nu"}, x, evaluate_rows(x, bump), 2);
}

}  // namespace

TEST_CASE("Inversion with both inputs free recovers the inputs from two outputs",
          "[surrogate][inversion]") {
  const PolynomialModel model = stiffness_model();
  const Eigen::Vector2d truth(7.3, 0.043);
  const Eigen::VectorXd y = model.value(truth);
  InversionTarget target;
  target.outputs = {0, 1};
  target.values = y;
  const auto result = invert(model, target);
  REQUIRE(result.converged);
  CHECK(result.reachable.empty());
  CHECK_THAT(result.inputs[0], WithinRel(truth[0], 1e-7));
  CHECK_THAT(result.inputs[1], WithinRel(truth[1], 1e-7));
  CHECK(result.scaled_residual <= 1.0);
  CHECK(std::abs(result.residual[0]) <= 1e-8 * std::abs(y[0]) * 10);
  CHECK(result.values.size() == 2);
}

TEST_CASE("Inversion with one input fixed recovers the other from one output",
          "[surrogate][inversion]") {
  const PolynomialModel model = stiffness_model();
  const Eigen::Vector2d truth(42.0, 0.07);
  InversionTarget target;
  target.outputs = {0};
  target.values = Eigen::VectorXd::Constant(1, model.value(truth)[0]);
  target.fixed_inputs = {{1, 0.07}};
  const auto result = invert(model, target);
  REQUIRE(result.converged);
  CHECK_THAT(result.inputs[0], WithinRel(42.0, 1e-7));
  CHECK(result.inputs[1] == 0.07);
  CHECK(result.starts == 1);  // the centre start already converges
}

TEST_CASE("An unreachable target is reported with the reachable range of the output",
          "[surrogate][inversion]") {
  const PolynomialModel model = bump_model();
  InversionTarget target;
  target.outputs = {0};
  target.values = Eigen::VectorXd::Constant(1, 0.45);
  const auto high = invert(model, target);
  CHECK_FALSE(high.converged);
  REQUIRE(high.reachable.size() == 1);
  const auto& range = high.reachable[0];
  CHECK(range.output == 0);
  CHECK_THAT(range.min, WithinAbs(0.01, 1e-12));
  CHECK_THAT(range.max, WithinAbs(0.27, 1e-12));
  CHECK_THAT(range.argmax[0], WithinAbs(0.37, 1e-5));  // interior, found by the refinement
  CHECK_THAT(range.argmax[1], WithinAbs(0.61, 1e-5));
  CHECK(range.argmin == Eigen::Vector2d(1.0, 0.0));
  // The best compromise is the maximum, with residual 0.27 - 0.45.
  CHECK_THAT(high.values[0], WithinAbs(0.27, 1e-10));
  CHECK_THAT(high.residual[0], WithinAbs(-0.18, 1e-10));

  target.values[0] = -0.1;
  const auto low = invert(model, target);
  CHECK_FALSE(low.converged);
  CHECK_THAT(low.values[0], WithinAbs(0.01, 1e-10));
  CHECK(low.inputs == Eigen::Vector2d(1.0, 0.0));

  // With y fixed at 0.2 the range over x is [f(1, 0.2), f(0.37, 0.2)].
  const auto slice = reachable_range(model, 0, {{1, 0.2}});
  CHECK_THAT(slice.max, WithinAbs(bump(Eigen::Vector2d(0.37, 0.2))[0], 1e-12));
  CHECK_THAT(slice.min, WithinAbs(bump(Eigen::Vector2d(1.0, 0.2))[0], 1e-12));
}

TEST_CASE("Inversion refuses bad targets and fixed inputs outside the domain",
          "[surrogate][inversion][errors]") {
  const PolynomialModel model = stiffness_model();
  InversionTarget target;
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);  // no outputs
  target.outputs = {0};
  target.values = Eigen::Vector2d(1.0, 2.0);
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);  // size mismatch
  target.outputs = {2};
  target.values = Eigen::VectorXd::Constant(1, 1.0);
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);  // no output 2
  target.outputs = {1, 1};
  target.values = Eigen::Vector2d(0.2, 0.2);
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);  // repeated
  target.outputs = {0};
  target.values = Eigen::VectorXd::Constant(1, std::nan(""));
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);
  target.values[0] = 5.0;
  target.fixed_inputs = {{1, 0.5}};
  CHECK_THROWS_AS(invert(model, target), OutOfDomain);
  target.fixed_inputs = {{3, 0.05}};
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);
  target.fixed_inputs = {{1, 0.05}, {1, 0.06}};
  CHECK_THROWS_AS(invert(model, target), std::invalid_argument);
}

TEST_CASE("A target just below an interior maximum is still reached", "[surrogate][inversion]") {
  // The level set f = 0.2699 is a circle of radius ~0.017 around the maximum, where the
  // gradient nearly vanishes: a regression test for damping that froze the inversion there.
  const PolynomialModel model = bump_model();
  InversionTarget target;
  target.outputs = {0};
  target.values = Eigen::VectorXd::Constant(1, 0.2699);
  const auto result = invert(model, target);
  CHECK(result.converged);
  CHECK_THAT(bump(result.inputs)[0], WithinAbs(0.2699, 1e-9));
}

TEST_CASE("Two targets of which one is out of reach report both ranges", "[surrogate][inversion]") {
  const PolynomialModel model = stiffness_model();
  InversionTarget target;
  target.outputs = {1, 0};
  target.values = Eigen::Vector2d(0.45, 10.0);  // nu <= 0.33 on the box
  const auto result = invert(model, target);
  CHECK_FALSE(result.converged);
  REQUIRE(result.reachable.size() == 2);
  CHECK(result.reachable[0].output == 1);
  CHECK(result.reachable[1].output == 0);
  // nu is largest at K = 1 (s = 0), g = 0.1: 0.25 + 0.08; E is smallest at K = 1, g = 0.01.
  CHECK_THAT(result.reachable[0].max, WithinAbs(0.33, 1e-12));
  CHECK_THAT(result.reachable[1].min, WithinAbs(1.3, 1e-12));
  CHECK(result.reachable[0].max < 0.45);
}
