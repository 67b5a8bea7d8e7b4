// Hashin-Shtrikman bounds (paper Table 4), the paper's 50 % numbers, and deviations (Eq. 5-6).
#include <catch2/catch.hpp>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/elasticity/hashin_shtrikman.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Table 4, written out literally with the matrix (m) and inclusion (i) moduli.
double K_lower(double Km, double Gm, double Ki, double f) {
  return Km + f / (1.0 / (Ki - Km) + 3.0 * (1.0 - f) / (3.0 * Km + 4.0 * Gm));
}
double G_lower(double Km, double Gm, double Gi, double f) {
  return Gm + f / (1.0 / (Gi - Gm) +
                   6.0 * (Km + 2.0 * Gm) * (1.0 - f) / (5.0 * Gm * (3.0 * Km + 4.0 * Gm)));
}
double K_upper(double Km, double Ki, double Gi, double f) {
  return Ki + (1.0 - f) / (1.0 / (Km - Ki) + 3.0 * f / (3.0 * Ki + 4.0 * Gi));
}
double G_upper(double Gm, double Ki, double Gi, double f) {
  return Gi + (1.0 - f) / (1.0 / (Gm - Gi) +
                           6.0 * (Ki + 2.0 * Gi) * f / (5.0 * Gi * (3.0 * Ki + 4.0 * Gi)));
}

const dem::IsotropicModuli kGlass = dem::isotropic_moduli(78e9, 0.206);
const dem::IsotropicModuli kAlumina = dem::isotropic_moduli(340e9, 0.24);

}  // namespace

TEST_CASE("HS bounds follow the Table 4 formulas for glass and alumina", "[core][hs]") {
  for (double f : {0.05, 0.2, 0.35, 0.5, 0.57, 0.9}) {
    INFO("f = " << f);
    const dem::HashinShtrikmanBounds b = dem::hashin_shtrikman_bounds(kGlass, kAlumina, f);
    CHECK_THAT(b.lower.K, WithinRel(K_lower(kGlass.K, kGlass.G, kAlumina.K, f), 1e-12));
    CHECK_THAT(b.lower.G, WithinRel(G_lower(kGlass.K, kGlass.G, kAlumina.G, f), 1e-12));
    CHECK_THAT(b.upper.K, WithinRel(K_upper(kGlass.K, kAlumina.K, kAlumina.G, f), 1e-12));
    CHECK_THAT(b.upper.G, WithinRel(G_upper(kGlass.G, kAlumina.K, kAlumina.G, f), 1e-12));
    const double E = 9.0 * b.lower.K * b.lower.G / (3.0 * b.lower.K + b.lower.G);
    CHECK_THAT(b.lower.E, WithinRel(E, 1e-12));
    CHECK(b.lower.E < b.upper.E);
  }
}

TEST_CASE("HS- at 50 % alumina gives the paper's isotropic tensor (Fig. 19)", "[core][hs]") {
  const dem::HashinShtrikmanBounds b = dem::hashin_shtrikman_bounds(kGlass, kAlumina, 0.5);
  const dem::Matrix6d C = dem::isotropic_tensor(b.lower.E, b.lower.nu) / 1e9;
  CHECK_THAT(C(0, 0), WithinAbs(169.5, 0.05));
  CHECK_THAT(C(0, 1), WithinAbs(46.9, 0.05));
  CHECK_THAT(C(3, 3), WithinAbs(61.3, 0.05));
}

TEST_CASE("HS bounds at the end points and for equal phases", "[core][hs]") {
  const dem::HashinShtrikmanBounds zero = dem::hashin_shtrikman_bounds(kGlass, kAlumina, 0.0);
  const dem::HashinShtrikmanBounds one = dem::hashin_shtrikman_bounds(kGlass, kAlumina, 1.0);
  CHECK_THAT(zero.lower.E, WithinRel(78e9, 1e-12));
  CHECK_THAT(zero.upper.E, WithinRel(78e9, 1e-12));
  CHECK_THAT(one.lower.E, WithinRel(340e9, 1e-12));
  CHECK_THAT(one.upper.nu, WithinRel(0.24, 1e-12));
  const dem::HashinShtrikmanBounds same = dem::hashin_shtrikman_bounds(kGlass, kGlass, 0.3);
  CHECK_THAT(same.lower.nu, WithinRel(0.206, 1e-12));
  CHECK_THROWS_AS(dem::hashin_shtrikman(kGlass, kAlumina, 1.5), std::invalid_argument);
}

TEST_CASE("HS bounds for pores: HS- vanishes, HS+ has the matrix as reference", "[core][hs]") {
  // K_i = G_i = 0 in Table 4's matrix-referenced formula: K = 4 K_m G_m (1-f) / (4 G_m + 3 K_m f).
  const double f = 0.3;
  const dem::HashinShtrikmanBounds b = dem::hashin_shtrikman_bounds(kGlass, {}, f);
  CHECK(b.lower.E == 0.0);
  CHECK(b.lower.K == 0.0);
  const double K = 4.0 * kGlass.K * kGlass.G * (1.0 - f) / (4.0 * kGlass.G + 3.0 * kGlass.K * f);
  CHECK_THAT(b.upper.K, WithinRel(K, 1e-12));
  CHECK_THAT(b.upper.G, WithinRel(G_lower(kGlass.K, kGlass.G, 0.0, f), 1e-12));
  CHECK_THAT(b.upper.E / 1e9, WithinAbs(41.99, 0.01));
}

TEST_CASE("Relative deviations and their summary (Eq. 5-6, Tables 5-6)", "[core][hs]") {
  CHECK_THAT(dem::relative_deviation(101.0, 100.0), WithinRel(0.01, 1e-12));
  CHECK_THAT(dem::relative_deviation(99.0, 100.0), WithinRel(0.01, 1e-12));
  const dem::DeviationSummary s = dem::summarise({0.01, 0.0, 0.02});
  CHECK(s.min == 0.0);
  CHECK(s.max == 0.02);
  CHECK_THAT(s.mean, WithinRel(0.01, 1e-12));
  CHECK(s.count == 3);
  CHECK(dem::summarise({}).count == 0);
}
