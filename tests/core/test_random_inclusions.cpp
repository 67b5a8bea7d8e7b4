// Random sequential addition: the cell list and the excluded-voxel map change no decision, and
// infeasible layouts are refused quickly.
// SPDX-License-Identifier: MIT
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <random>

#include "core/error.hpp"
#include "core/rve/inclusion_geometry.hpp"
#include "core/rve/random_inclusions.hpp"

namespace {

// The placer as it was before the cell list: every try against every kept centre's 27 images.
std::vector<Eigen::Vector3d> brute_force_rsa(const dem::Cell& cell, std::size_t count,
                                             double min_distance, std::uint64_t seed,
                                             std::size_t max_attempts) {
  std::vector<Eigen::Vector3d> centre;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t attempt = 0; centre.size() < count && attempt < max_attempts; ++attempt) {
    const Eigen::Vector3d x = cell.h() * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    bool free = true;
    for (const Eigen::Vector3d& c : centre) {
      const Eigen::Vector3d s = cell.fractional(x - c);
      const Eigen::Vector3d base = c + cell.h() * s.array().round().matrix();
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          for (int k = -1; k <= 1; ++k) {
            const Eigen::Vector3d image = base + cell.h() * Eigen::Vector3d(i, j, k);
            if ((image - x).norm() < min_distance) free = false;
          }
      if (!free) break;
    }
    if (free) centre.push_back(x);
  }
  return centre;
}

void check_same_as_brute_force(const dem::Cell& cell, std::size_t count, double fraction,
                               double gap, std::uint64_t seed, std::size_t budget) {
  const double R = dem::radius_from_fraction(fraction, count, cell.volume());
  const double d = (2.0 + gap) * R;
  const std::vector<Eigen::Vector3d> expected = brute_force_rsa(cell, count, d, seed, budget);
  const dem::RsaResult got = dem::random_sequential_addition(cell, count, d, seed, budget, budget);
  INFO("count " << count << " fraction " << fraction << " gap " << gap << " seed " << seed);
  REQUIRE(got.centre.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CHECK((got.centre[i].array() == expected[i].array()).all());  // bitwise, not within a tolerance
  }
}

}  // namespace

TEST_CASE("Random sequential addition keeps exactly the centres of the all-pairs test",
          "[core][rve][regression]") {
  const dem::Cell cube = dem::Cell::cube(2.0e-3);
  for (std::uint64_t seed : {1, 2, 7}) {
    check_same_as_brute_force(cube, 10, 0.2, 0.05, seed, 2000000);
    check_same_as_brute_force(cube, 60, 0.30, 0.05, seed, 400000);  // near jamming: many refusals
    check_same_as_brute_force(cube, 200, 0.10, 0.5, seed, 200000);
    check_same_as_brute_force(cube, 3, 0.05, 0.0, seed, 1000);  // fewer than 3 bins per edge
  }
  // A box and a sheared cell: the voxel map is off in the sheared one, the cell list on.
  Eigen::Matrix3d box = Eigen::Vector3d(1.0, 2.0, 0.5).asDiagonal();
  check_same_as_brute_force(dem::Cell(box), 40, 0.25, 0.1, 3, 400000);
  Eigen::Matrix3d sheared = Eigen::Matrix3d::Identity();
  sheared(0, 1) = 0.3;
  sheared(1, 2) = -0.2;
  check_same_as_brute_force(dem::Cell(sheared), 40, 0.25, 0.1, 4, 400000);
}

TEST_CASE("Random inclusions beyond random close packing are refused before any try",
          "[core][rve][errors]") {
  // f (1 + g/2)^3 = 0.38 * 1.5^3 = 1.28 > 0.64.
  CHECK_THAT(dem::effective_fraction(0.38, 1.0), Catch::Matchers::WithinRel(0.38 * 3.375, 1e-15));
  dem::InclusionSpec spec;
  spec.layout = dem::InclusionLayout::random;
  spec.fraction = 0.38;
  spec.count = 1000;
  spec.min_gap = 1.0;
  CHECK_THROWS_WITH(dem::place_inclusions(dem::Cell::cube(1.0), spec),
                    Catch::Matchers::Contains("random close packing") &&
                        Catch::Matchers::Contains("inclusions.min_gap"));
}

TEST_CASE("An infeasible random layout between jamming and close packing fails with its counts",
          "[core][rve][errors]") {
  // f_eff = 0.38 * 1.025^3 = 0.409, above RSA jamming (0.384): the 200000 count tries are spent,
  // fast (the 1000-sphere case took over 2 minutes before the cell list).
  dem::InclusionSpec spec;
  spec.layout = dem::InclusionLayout::random;
  spec.fraction = 0.38;
  spec.count = 50;
  spec.min_gap = 0.05;
  CHECK_THROWS_WITH(dem::place_inclusions(dem::Cell::cube(1.0), spec, {}),
                    Catch::Matchers::Contains("placed only") &&
                        Catch::Matchers::Contains("inclusions.count"));
}

TEST_CASE("Random sequential addition stops after a run of misses, keeping what it placed",
          "[core][rve][errors]") {
  // Above RSA jamming (f_eff = 0.409 > 0.384): the placement jams and a run of misses ends it
  // long before the total budget; the centres kept up to then are the all-pairs placer's.
  const dem::Cell cube = dem::Cell::cube(1.0);
  const std::size_t count = 50;
  const double d = 2.05 * dem::radius_from_fraction(0.38, count, cube.volume());
  const std::size_t misses = 20000;
  const dem::RsaResult got = dem::random_sequential_addition(cube, count, d, 3, 200000 * count,
                                                             misses);
  REQUIRE(got.centre.size() < count);
  CHECK(got.longest_miss_run == misses);
  CHECK(got.attempts < 200000 * count);
  const std::vector<Eigen::Vector3d> expected =
      brute_force_rsa(cube, got.centre.size(), d, 3, got.attempts);
  REQUIRE(expected.size() == got.centre.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CHECK((got.centre[i].array() == expected[i].array()).all());
  }
}
