// Closed-form lattice stiffnesses, invariances and determinism of the static solver.
#include <catch2/catch.hpp>
#include <cmath>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/elasticity/elastic_tensor.hpp"
#include "core/elasticity/voigt.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/static_solver.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

struct Solved {
  std::vector<dem::Bond> bonds;
  dem::NetworkTopology topology;
  dem::StaticSolution solution;
};

Solved solve(const dem::Packing& p, const dem::BondMaterial& m, double gap_ratio,
             double tolerance = 1e-12) {
  Solved s;
  dem::BondingOptions options;
  options.gap_ratio = gap_ratio;
  s.bonds = dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {m}, options);
  s.topology = dem::analyse_topology(p.x.size(), s.bonds);
  const dem::BondOperator op(p.cell, p.x, p.radius, s.bonds, s.topology);
  dem::StaticSolverOptions so;
  so.tolerance = tolerance;
  s.solution = dem::solve_static(op, so);
  return s;
}

void check_matrix(const dem::Matrix6d& actual, const dem::Matrix6d& expected, double rel) {
  const double scale = expected.cwiseAbs().maxCoeff();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      INFO("C(" << i << "," << j << ") = " << actual(i, j) << ", expected " << expected(i, j));
      CHECK_THAT(actual(i, j), WithinAbs(expected(i, j), rel * scale));
    }
}

}  // namespace

TEST_CASE("Simple cubic lattice has the closed-form stiffness", "[core][static][physics]") {
  // One sphere of radius R = a/2 per cubic cell, bonded to its six face neighbours (three bonds
  // per sphere, length L = a). By symmetry nothing relaxes, so with k_n A = E* pi R^2 / (2R):
  //   C11 = k_n A L^2 / V = k_n A / a,  C12 = 0,  C44 = k_s A L^2 / (2V) = k_s A / (2a).
  const double a = 2.0e-3, E = 10.0e9, K = 2.5;
  const dem::Packing p = dem::testing::simple_cubic(a, 2);
  const Solved s = solve(p, {E, K, 1.0}, 0.1);
  REQUIRE(s.bonds.size() == 3 * p.x.size());
  const double R = 0.5 * a, normal = E * dem::kPi * R * R / (2.0 * R), shear = normal / K;
  dem::Matrix6d expected = dem::Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    expected(i, i) = normal / a;
    expected(i + 3, i + 3) = shear / (2.0 * a);
  }
  check_matrix(s.solution.C, expected, 1e-10);
}

TEST_CASE("A one-sphere cell bonded to its own images matches the larger lattice",
          "[core][static][physics]") {
  const double a = 1.0e-3;
  const Solved one = solve(dem::testing::simple_cubic(a, 1), {5e9, 3.0, 1.0}, 0.1);
  const Solved many = solve(dem::testing::simple_cubic(a, 3), {5e9, 3.0, 1.0}, 0.1);
  REQUIRE(one.bonds.size() == 3);
  check_matrix(one.solution.C, many.solution.C, 1e-12);
}

TEST_CASE("FCC lattice with nearest-neighbour bonds has the closed-form stiffness",
          "[core][static][physics]") {
  // Cubic cell a with 4 spheres, R = a/(2 sqrt 2), 12 neighbours at L = 2R = a/sqrt 2, so 6
  // bonds per sphere with volume a^3/4 each. Every sphere is a centre of inversion and the bond
  // directions have cubic symmetry, so the affine field is the equilibrium (no fluctuation, no
  // rotation). With f = k_n A (n.eps.n) n L + k_s A (eps n - (n.eps.n) n) L per bond and
  // sigma = (1/V) sum f (x) l, the sums over the six directions (1,+-1,0)/sqrt2, ...
  // (sum n_x^4 = 1, sum n_x^2 n_y^2 = 1/2, sum n_x^2 = 2) give, with L^2/V_sphere = 2/a:
  //   C11 = 2 (k_n A + k_s A)/a,  C12 = (k_n A - k_s A)/a,  C44 = (k_n A + k_s A)/a.
  const double a = 1.0e-3, E = 70.0e9, K = 4.0;
  const dem::Packing p = dem::testing::fcc(a, 2);
  const Solved s = solve(p, {E, K, 1.0}, 0.1);
  REQUIRE(s.bonds.size() == 6 * p.x.size());
  const double R = a / (2.0 * std::sqrt(2.0));
  const double normal = E * dem::kPi * R * R / (2.0 * R), shear = normal / K;
  dem::Matrix6d expected = dem::Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) expected(i, j) = (normal - shear) / a;
    expected(i, i) = 2.0 * (normal + shear) / a;
    expected(i + 3, i + 3) = (normal + shear) / a;
  }
  check_matrix(s.solution.C, expected, 1e-10);
}

TEST_CASE("Rigid translation and rotation of the periodic assembly load no bond",
          "[core][static][invariance]") {
  // Macro displacement gradient skew(omega) with every sphere rotated by omega: each contact
  // point moves rigidly, so every bond force and moment, every sphere force and the stress vanish.
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 2, 0.15, 0.2, 7);
  const dem::BondingOptions options;
  const auto bonds =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {{80e9, 5.0, 1.0}}, options);
  const auto topo = dem::analyse_topology(p.x.size(), bonds);
  const dem::BondOperator op(p.cell, p.x, p.radius, bonds, topo);
  const Eigen::Vector3d omega(2e-3, -1e-3, 3e-3), shift(1e-6, 2e-6, -3e-6);
  Eigen::Matrix3d G;
  G << 0, -omega.z(), omega.y(), omega.z(), 0, -omega.x(), -omega.y(), omega.x(), 0;
  const std::size_t n = op.sphere_count();
  std::vector<Eigen::Vector3d> f, m;
  op.bond_forces(G, std::vector<Eigen::Vector3d>(n, shift), std::vector<Eigen::Vector3d>(n, omega),
                 f, m);
  // Scale: the force a strain of |omega| would give through the stiffest bond.
  double f_scale = 0.0, m_scale = 0.0;
  for (const auto& b : bonds) {
    f_scale = std::max(f_scale, b.normal * 1e-3 * omega.norm());
    m_scale = std::max(m_scale, b.bending * omega.norm());
  }
  for (std::size_t b = 0; b < f.size(); ++b) {
    CHECK(f[b].norm() <= 1e-12 * f_scale);
    CHECK(m[b].norm() <= 1e-12 * m_scale);
  }
  CHECK(op.love_weber_stress(f).norm() <= 1e-12 * 80e9 * omega.norm());

  // The same state through the solver's operator: K q + (macro gradient) = 0 on every sphere.
  std::vector<double> q(6 * n, 0.0), kq(6 * n), macro(6 * n);
  for (std::size_t s = 0; s < n; ++s)
    for (int d = 0; d < 3; ++d) {
      q[6 * s + d] = shift[d];
      q[6 * s + 3 + d] = omega[d];
    }
  op.apply<1>(q.data(), kq.data());
  op.apply_macro<1>(&G, macro.data());
  for (std::size_t k = 0; k < 6 * n; ++k) CHECK(std::abs(kq[k] + macro[k]) <= 1e-12 * f_scale);
}

TEST_CASE("Stiffness scales exactly with E* and Poisson's ratio does not depend on it",
          "[core][static][scaling]") {
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 2, 0.2, 0.3, 11);
  const Solved a = solve(p, {50e9, 6.0, 1.0}, 0.4, 1e-10);
  const Solved b = solve(p, {50e9 * 3.7, 6.0, 1.0}, 0.4, 1e-10);
  check_matrix(b.solution.C, 3.7 * a.solution.C, 1e-12);
  const dem::IsotropicModuli ia = dem::lab_average(dem::lab_tests(a.solution.C));
  const dem::IsotropicModuli ib = dem::lab_average(dem::lab_tests(b.solution.C));
  CHECK_THAT(ib.nu, WithinAbs(ia.nu, 1e-12));
}

TEST_CASE("Stiffness of a disordered network is symmetric and equals the Love-Weber stress",
          "[core][static][physics]") {
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 2, 0.25, 0.3, 5);
  const Solved s = solve(p, {30e9, 3.0, 1.0}, 0.4, 1e-15);
  CHECK(s.solution.converged);
  CHECK(s.solution.asymmetry < 1e-12);
  CHECK(s.solution.relative_residual < 1e-6);
  // Love-Weber stress of the solved fields, independently summed over bond forces. Its error is
  // linear in the solver error (C's is quadratic), hence the looser 1e-6: the residual's size.
  const dem::BondOperator op(p.cell, p.x, p.radius, s.bonds, s.topology);
  for (int k = 0; k < 6; ++k) {
    std::vector<Eigen::Vector3d> f, m;
    op.bond_forces(dem::voigt_unit_strain(k), s.solution.w[k], s.solution.theta[k], f, m);
    const Eigen::Matrix3d sigma = op.love_weber_stress(f);
    CHECK((sigma - sigma.transpose()).norm() <= 1e-6 * sigma.norm());
    const double voigt[6] = {sigma(0, 0), sigma(1, 1), sigma(2, 2),
                             sigma(1, 2), sigma(0, 2), sigma(0, 1)};
    for (int i = 0; i < 6; ++i) {
      CHECK_THAT(voigt[i], WithinAbs(s.solution.C(i, k), 1e-6 * s.solution.C(0, 0)));
    }
  }
}

TEST_CASE("Static solution is identical for one and two threads", "[core][static][determinism]") {
#ifdef _OPENMP
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 3, 0.2, 0.3, 3);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const Solved one = solve(p, {60e9, 5.0, 1.0}, 0.4, 1e-8);
  omp_set_num_threads(2);
  const Solved two = solve(p, {60e9, 5.0, 1.0}, 0.4, 1e-8);
  omp_set_num_threads(before);
  CHECK(one.solution.iterations == two.solution.iterations);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) CHECK(one.solution.C(i, j) == two.solution.C(i, j));
#else
  SUCCEED("built without OpenMP: one thread only");
#endif
}
