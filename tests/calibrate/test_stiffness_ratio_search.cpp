// The nu(K*) root finder: exact on its model family, safeguarded elsewhere.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "calibrate/stiffness_ratio_search.hpp"

using Catch::Matchers::WithinAbs;
using dem::calibrate::StiffnessRatioSearch;

namespace {

// Evaluations needed to bring |nu(K) - target| <= tol, starting from the two ends.
int solve(const std::function<double(double)>& nu, double target, double tol, double* K_out,
          double prior = 0.09) {
  StiffnessRatioSearch search(target, 1.0, 100.0, prior);
  search.add(1.0, nu(1.0));
  search.add(100.0, nu(100.0));
  int evaluations = 2;
  for (int k = 0; k < 60; ++k) {
    const double K = search.propose();
    const double value = nu(K);
    ++evaluations;
    search.add(K, value);
    if (std::abs(value - target) <= tol) {
      *K_out = K;
      return evaluations;
    }
  }
  return -1;
}

}  // namespace

TEST_CASE("A Moebius function of u = K*^-3/4 is solved exactly from three samples",
          "[calibrate][search]") {
  // nu = (A + B u) / (1 + C u) is the model family: the fit through the two ends and the
  // first proposal reproduces it, so the second proposal is the root up to rounding.
  const double A = 0.284, B = -0.271, C = 0.091;
  auto nu = [&](double K) {
    const double u = std::pow(K, -0.75);
    return (A + B * u) / (1.0 + C * u);
  };
  double K = 0.0;
  const int n = solve(nu, 0.206, 1e-12, &K);
  REQUIRE(n > 0);
  CHECK(n <= 4);
  CHECK_THAT(nu(K), WithinAbs(0.206, 1e-12));
}

TEST_CASE("A curve outside the model family still converges fast", "[calibrate][search]") {
  // A smooth increasing function unlike the model (tanh of log K*): the safeguarded
  // interpolation reaches 1e-6 in a handful of evaluations for targets across the range.
  auto nu = [](double K) { return 0.02 + 0.26 * std::tanh(0.6 * std::log(K)); };
  for (double target : {0.05, 0.12, 0.206, 0.24, 0.27}) {
    double K = 0.0;
    const int n = solve(nu, target, 1e-6, &K);
    INFO("target " << target);
    REQUIRE(n > 0);
    CHECK(n <= 9);
    CHECK_THAT(nu(K), WithinAbs(target, 1e-6));
  }
}

TEST_CASE("A bad model never leaves the bracket", "[calibrate][search]") {
  // A step-like curve defeats the interpolation; the bisection safeguard keeps every proposal
  // inside the bracket, so the search still converges.
  auto nu = [](double K) {
    return K < 7.3 ? 0.1 + 0.001 * std::log(K) : 0.2 + 0.001 * std::log(K);
  };
  StiffnessRatioSearch search(0.15, 1.0, 100.0, 0.09);
  search.add(1.0, nu(1.0));
  search.add(100.0, nu(100.0));
  double lo = 1.0, hi = 100.0;
  for (int k = 0; k < 40; ++k) {
    const double K = search.propose();
    REQUIRE(K > lo);
    REQUIRE(K < hi);
    (nu(K) < 0.15 ? lo : hi) = K;
    search.add(K, nu(K));
  }
  CHECK(hi / lo < 1.0 + 1e-6);  // closed in on the jump at K* = 7.3
  CHECK_THAT(lo, WithinAbs(7.3, 1e-5));
}

TEST_CASE("Proposing without a bracket is a logic error", "[calibrate][search][errors]") {
  StiffnessRatioSearch search(0.3, 1.0, 100.0, 0.09);
  search.add(1.0, 0.01);
  search.add(100.0, 0.27);
  CHECK_FALSE(search.is_bracketed());
  CHECK_THROWS_AS(search.propose(), std::logic_error);
  CHECK_THROWS_AS(StiffnessRatioSearch(0.2, 5.0, 1.0, 0.0), std::invalid_argument);
}

TEST_CASE("The curvature prior interpolates in log gap and is flat outside",
          "[calibrate][search]") {
  CHECK_THAT(StiffnessRatioSearch::prior_curvature(0.4), WithinAbs(0.09, 1e-12));
  CHECK_THAT(StiffnessRatioSearch::prior_curvature(0.05), WithinAbs(0.68, 1e-12));
  CHECK_THAT(StiffnessRatioSearch::prior_curvature(2.0), WithinAbs(-0.13, 1e-12));
  const double mid = StiffnessRatioSearch::prior_curvature(0.2);
  CHECK(mid < 0.68);
  CHECK(mid > 0.09);
}
