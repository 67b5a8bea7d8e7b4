// Tests of the input box: transforms, scaling to [-1, 1], the inside test and OutOfDomain.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "surrogate/input_space.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dem::surrogate::InputSpace;
using dem::surrogate::OutOfDomain;
using dem::surrogate::Transform;

namespace {

InputSpace k_gap_space() {
  return InputSpace(
      {{"K_star", Transform::kLog, 1.0e-2, 1.0e2}, {"gap", Transform::kIdentity, 0.0, 0.2}});
}

}  // namespace

TEST_CASE("Inputs are scaled to [-1, 1] after their transform", "[surrogate][domain]") {
  const InputSpace space = k_gap_space();
  // log K: [ln 1e-2, ln 1e2] -> [-1, 1], so K = 1 (ln K = 0) is the centre and K = 10 is z = 0.5.
  const Eigen::VectorXd z = space.to_scaled(Eigen::Vector2d(10.0, 0.05));
  CHECK_THAT(z[0], WithinAbs(0.5, 1e-15));
  CHECK_THAT(z[1], WithinAbs(-0.5, 1e-15));
  CHECK(space.to_scaled(Eigen::Vector2d(1e-2, 0.2)) == Eigen::Vector2d(-1.0, 1.0));
  const Eigen::VectorXd x = space.from_scaled(Eigen::Vector2d(0.5, -0.5));
  CHECK_THAT(x[0], WithinRel(10.0, 1e-14));
  CHECK_THAT(x[1], WithinAbs(0.05, 1e-16));
  // The corners map back exactly, so an inverted point is always inside.
  CHECK(space.from_scaled(Eigen::Vector2d(-1.0, 1.0)) == Eigen::Vector2d(1e-2, 0.2));
  // dz/dx = 2 / (t(upper) - t(lower)) * t'(x): 2 / ln(1e4) / K for the log input.
  const Eigen::VectorXd dz = space.scaled_derivative(Eigen::Vector2d(10.0, 0.05));
  CHECK_THAT(dz[0], WithinRel(2.0 / std::log(1e4) / 10.0, 1e-14));
  CHECK_THAT(dz[1], WithinRel(10.0, 1e-14));
}

TEST_CASE("A point just outside the domain raises OutOfDomain naming input, value and bounds",
          "[surrogate][domain][errors]") {
  const InputSpace space = k_gap_space();
  const double width = 0.2;
  // Within the 1e-9 relative tolerance is inside; 1e-8 of the width beyond is not.
  CHECK(space.is_inside(Eigen::Vector2d(1.0, 0.2 + 1e-10 * width)));
  CHECK_NOTHROW(space.check_inside(Eigen::Vector2d(1.0, 0.2 + 1e-10 * width)));
  CHECK_FALSE(space.is_inside(Eigen::Vector2d(1.0, 0.2 + 1e-8 * width)));
  try {
    space.check_inside(Eigen::Vector2d(1.0, 0.25));
    FAIL("no exception");
  } catch (const OutOfDomain& e) {
    CHECK(e.input_index() == 1);
    CHECK(e.input_name() == "gap");
    CHECK(e.value() == 0.25);
    CHECK(e.lower() == 0.0);
    CHECK(e.upper() == 0.2);
    CHECK_THAT(std::string(e.what()), Contains("input 1 ('gap') = 0.25") && Contains("[0, 0.2"));
  }
  CHECK_THROWS_AS(space.check_inside(Eigen::Vector2d(1e-3, 0.1)), OutOfDomain);
  CHECK_THROWS_AS(space.check_inside(Eigen::Vector2d(0.0, 0.1)), OutOfDomain);   // log(0)
  CHECK_THROWS_AS(space.check_inside(Eigen::Vector2d(-1.0, 0.1)), OutOfDomain);  // log(<0)
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(space.check_inside(Eigen::Vector2d(1.0, nan)), OutOfDomain);
  CHECK_FALSE(space.is_inside(Eigen::Vector2d(1.0, nan)));
  CHECK_FALSE(space.is_inside(Eigen::Vector3d(1.0, 0.1, 0.0)));
  CHECK_THROWS_AS(space.check_inside(Eigen::Vector3d(1.0, 0.1, 0.0)), std::invalid_argument);
  // OutOfDomain is a std::domain_error, so generic handlers catch it.
  CHECK_THROWS_AS(space.to_scaled(Eigen::Vector2d(1.0, -0.1)), std::domain_error);
}

TEST_CASE("Input spaces refuse zero-width, inverted, non-finite and non-positive log domains",
          "[surrogate][domain][errors]") {
  using D = dem::surrogate::InputDimension;
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(InputSpace({}), std::invalid_argument);
  CHECK_THROWS_AS(InputSpace({D{"a", Transform::kIdentity, 1.0, 1.0}}), std::invalid_argument);
  CHECK_THROWS_AS(InputSpace({D{"a", Transform::kIdentity, 2.0, 1.0}}), std::invalid_argument);
  CHECK_THROWS_AS(InputSpace({D{"a", Transform::kIdentity, 0.0, inf}}), std::invalid_argument);
  CHECK_THROWS_AS(InputSpace({D{"a", Transform::kLog, 0.0, 1.0}}), std::invalid_argument);
  CHECK_THROWS_AS(InputSpace({D{"", Transform::kIdentity, 0.0, 1.0}}), std::invalid_argument);
  CHECK_THROWS_AS(
      InputSpace({D{"a", Transform::kIdentity, 0.0, 1.0}, D{"a", Transform::kIdentity, 0.0, 1.0}}),
      std::invalid_argument);
  Eigen::MatrixXd samples(3, 2);
  samples << 0.0, 5.0, 1.0, 5.0, 2.0, 5.0;  // second column constant: zero width
  CHECK_THROWS_WITH(
      InputSpace::bounding_box({"a", "b"}, {Transform::kIdentity, Transform::kIdentity}, samples),
      Contains("zero-width"));
  CHECK_THROWS_AS(dem::surrogate::transform_from_name("sqrt"), std::invalid_argument);
}
