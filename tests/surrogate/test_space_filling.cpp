// Sobol' design: known leading points, stratification of every coordinate and of pairs.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <set>
#include <stdexcept>

#include "surrogate/space_filling.hpp"

using dem::surrogate::kSobolMaxDimension;
using dem::surrogate::sobol_points;

TEST_CASE("Sobol' points start with the published values", "[surrogate][design]") {
  const Eigen::MatrixXd p = sobol_points(8, 3);
  // Bratley-Fox / Joe-Kuo leading points of dimensions 1-3.
  const double expected[8][3] = {{0, 0, 0},           {0.5, 0.5, 0.5},       {0.75, 0.25, 0.25},
                                 {0.25, 0.75, 0.75},  {0.375, 0.375, 0.625}, {0.875, 0.875, 0.125},
                                 {0.625, 0.125, 0.875}, {0.125, 0.625, 0.375}};
  for (int i = 0; i < 8; ++i)
    for (int d = 0; d < 3; ++d) CHECK(p(i, d) == expected[i][d]);
}

TEST_CASE("Every 2^k prefix is stratified in each coordinate", "[surrogate][design]") {
  const int k = 7;
  const int n = 1 << k;
  const Eigen::MatrixXd p = sobol_points(n, kSobolMaxDimension);
  for (std::size_t d = 0; d < kSobolMaxDimension; ++d) {
    std::set<int> cells;
    for (int i = 0; i < n; ++i) {
      REQUIRE(p(i, d) >= 0.0);
      REQUIRE(p(i, d) < 1.0);
      cells.insert(static_cast<int>(p(i, d) * n));
    }
    CHECK(cells.size() == static_cast<std::size_t>(n));  // one point per 1/n interval
  }
}

TEST_CASE("The first two dimensions form a (0, m, 2)-net", "[surrogate][design]") {
  // Each box [a/2^j, (a+1)/2^j) x [b/2^(m-j), (b+1)/2^(m-j)) holds exactly one of 2^m points.
  const int m = 6;
  const int n = 1 << m;
  const Eigen::MatrixXd p = sobol_points(n, 2);
  for (int j = 0; j <= m; ++j) {
    std::set<std::pair<int, int>> boxes;
    for (int i = 0; i < n; ++i) {
      boxes.insert({static_cast<int>(p(i, 0) * (1 << j)), static_cast<int>(p(i, 1) * (1 << (m - j)))});
    }
    CHECK(boxes.size() == static_cast<std::size_t>(n));
  }
}

TEST_CASE("Skipping points continues the same sequence", "[surrogate][design]") {
  const Eigen::MatrixXd all = sobol_points(40, 4);
  const Eigen::MatrixXd tail = sobol_points(24, 4, 16);
  CHECK(tail == all.bottomRows(24));
}

TEST_CASE("Unsupported Sobol' dimensions are refused", "[surrogate][design]") {
  CHECK_THROWS_AS(sobol_points(4, 0), std::invalid_argument);
  CHECK_THROWS_AS(sobol_points(4, kSobolMaxDimension + 1), std::invalid_argument);
}
