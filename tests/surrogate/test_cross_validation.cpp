// Tests of degree selection by k-fold and leave-one-out cross-validation.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "sample_data.hpp"
#include "surrogate/cross_validation.hpp"
#include "surrogate/least_squares_fit.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;
using dem::surrogate::CrossValidationMethod;
using dem::surrogate::CrossValidationOptions;
using dem::surrogate::fit_with_cross_validation;
using dem::surrogate::fold_assignment;
using dem::surrogate::InputSpace;
using dem::surrogate::Transform;
using dem::surrogate::test::Random;
using dem::surrogate::test::uniform_samples;

namespace {

constexpr double kNoise = 0.02;  // standard deviation of the noise on the quadratic [-]

InputSpace box() {
  return InputSpace(
      {{"x", Transform::kIdentity, 0.0, 2.0}, {"y", Transform::kIdentity, -1.0, 1.0}});
}

// Output 0: a degree-2 polynomial plus seeded Gaussian noise. Output 1: an exact cubic.
Eigen::MatrixXd noisy_outputs(const Eigen::MatrixXd& x, std::uint64_t seed) {
  Random random(seed);
  Eigen::MatrixXd y(x.rows(), 2);
  for (Eigen::Index s = 0; s < x.rows(); ++s) {
    const double a = x(s, 0), b = x(s, 1);
    y(s, 0) = 1.0 + 0.5 * a - 0.8 * b + 0.6 * a * a + 0.4 * a * b - 0.7 * b * b +
              kNoise * random.normal();
    y(s, 1) = 2.0 - a * a * b + 0.5 * b * b * b;
  }
  return y;
}

}  // namespace

TEST_CASE("Fold assignment is deterministic for a seed and balanced", "[surrogate][cv]") {
  const std::vector<int> a = fold_assignment(23, 5, 42), b = fold_assignment(23, 5, 42);
  CHECK(a == b);
  CHECK(a != fold_assignment(23, 5, 43));
  std::vector<int> count(5, 0);
  for (int f : a) ++count[static_cast<std::size_t>(f)];
  for (int c : count) CHECK((c == 4 || c == 5));  // 23 = 3*5 + 2*4
  CHECK_THROWS_AS(fold_assignment(10, 1, 0), std::invalid_argument);
  CHECK_THROWS_AS(fold_assignment(3, 4, 0), std::invalid_argument);
}

TEST_CASE(
    "k-fold cross-validation picks degree 2 for noisy quadratic data and 3 for an exact cubic",
    "[surrogate][cv][fit]") {
  const InputSpace space = box();
  const Eigen::MatrixXd x = uniform_samples(space, 150, 7);
  const Eigen::MatrixXd y = noisy_outputs(x, 8);
  CrossValidationOptions options;
  options.max_degree = 6;
  const auto model = fit_with_cross_validation(space, {"noisy", "cubic"}, x, y, options);
  const auto& report = model.report();
  REQUIRE(report.outputs.size() == 2);
  CHECK(model.degrees() == std::vector<int>{2, 3});
  CHECK(report.method == CrossValidationMethod::kKFold);
  CHECK(report.folds == 5);
  CHECK(report.sample_count == 150);
  CHECK(report.degrees_tried == std::vector<int>{1, 2, 3, 4, 5, 6});
  CHECK(report.cv_rms_by_degree.rows() == 6);
  // The CV error of the right degree estimates the noise; the fit error is a little below it.
  const auto& noisy = report.outputs[0];
  CHECK(noisy.term_count == 6);
  CHECK(noisy.cv_rms > 0.7 * kNoise);
  CHECK(noisy.cv_rms < 1.3 * kNoise);
  CHECK(noisy.training_rms < noisy.cv_rms);
  CHECK(noisy.cv_max_abs_error >= noisy.cv_rms);
  CHECK(noisy.cv_rms == report.cv_rms_by_degree(1, 0));
  // Degree 1 misses the curvature by far more than the noise.
  CHECK(report.cv_rms_by_degree(0, 0) > 5 * kNoise);
  const auto& cubic = report.outputs[1];
  CHECK(cubic.term_count == 10);
  CHECK(cubic.cv_rms < 1e-12);
  // The noisy output's coefficients above degree 2 are zero (nested bases).
  CHECK(model.coefficients().col(0).tail(4).isZero(0.0));
}

TEST_CASE("Leave-one-out cross-validation picks degree 2 and equals explicit refits",
          "[surrogate][cv][fit]") {
  const InputSpace space = box();
  const Eigen::MatrixXd x = uniform_samples(space, 60, 17);
  const Eigen::MatrixXd y = noisy_outputs(x, 18).leftCols(1);
  CrossValidationOptions options;
  options.method = CrossValidationMethod::kLeaveOneOut;
  options.max_degree = 4;
  const auto model = fit_with_cross_validation(space, {"noisy"}, x, y, options);
  CHECK(model.degrees() == std::vector<int>{2});
  CHECK(model.report().folds == 60);

  // Closed-form LOO (e_s / (1 - h_ss)) against 60 explicit fits without sample s, degree 2.
  double sum = 0.0, worst = 0.0;
  for (Eigen::Index s = 0; s < x.rows(); ++s) {
    Eigen::MatrixXd xs(x.rows() - 1, 2), ys(x.rows() - 1, 1);
    xs << x.topRows(s), x.bottomRows(x.rows() - s - 1);
    ys << y.topRows(s), y.bottomRows(x.rows() - s - 1);
    const auto fit = dem::surrogate::fit_polynomial(space, {"noisy"}, xs, ys, 2);
    const double e = fit.value(x.row(s).transpose())[0] - y(s, 0);
    sum += e * e;
    worst = std::max(worst, std::abs(e));
  }
  CHECK_THAT(model.report().outputs[0].cv_rms, WithinRel(std::sqrt(sum / 60.0), 1e-9));
  CHECK_THAT(model.report().outputs[0].cv_max_abs_error, WithinRel(worst, 1e-9));
}

TEST_CASE("Cross-validation stops at the highest degree the folds can determine",
          "[surrogate][cv]") {
  const InputSpace space = box();
  const Eigen::MatrixXd x = uniform_samples(space, 20, 3);
  const Eigen::MatrixXd y = noisy_outputs(x, 4).rightCols(1);
  CrossValidationOptions options;
  options.max_degree = 8;
  // Training folds hold 16 samples: degree 4 (15 terms) fits, degree 5 (21 terms) does not.
  const auto model = fit_with_cross_validation(space, {"cubic"}, x, y, options);
  CHECK(model.report().degrees_tried == std::vector<int>{1, 2, 3, 4});
  CHECK(model.degrees() == std::vector<int>{3});
}

TEST_CASE("Cross-validation refuses bad options and too few samples", "[surrogate][cv][errors]") {
  const InputSpace space = box();
  const Eigen::MatrixXd x = uniform_samples(space, 10, 3);
  const Eigen::MatrixXd y = noisy_outputs(x, 4);
  CrossValidationOptions options;
  options.method = CrossValidationMethod::kNone;
  CHECK_THROWS_AS(fit_with_cross_validation(space, {"a", "b"}, x, y, options),
                  std::invalid_argument);
  options = {};
  options.folds = 1;
  CHECK_THROWS_AS(fit_with_cross_validation(space, {"a", "b"}, x, y, options),
                  std::invalid_argument);
  options = {};
  options.min_degree = 3;
  options.max_degree = 2;
  CHECK_THROWS_AS(fit_with_cross_validation(space, {"a", "b"}, x, y, options),
                  std::invalid_argument);
  options = {};
  options.min_degree = 3;  // 10 terms, training folds of 8 samples
  CHECK_THROWS_WITH(fit_with_cross_validation(space, {"a", "b"}, x, y, options),
                    Contains("cannot cross-validate a degree-3"));
  Eigen::MatrixXd bad = y;
  bad(0, 1) = std::nan("");
  CHECK_THROWS_AS(fit_with_cross_validation(space, {"a", "b"}, x, bad), std::invalid_argument);
}
