// Tiled layout, per-sphere kernels, SSOR preconditioning and warm starts of the static solver.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <set>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/solver_kernels.hpp"
#include "core/statics/static_solver.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinAbs;

namespace {

struct Network {
  dem::Packing packing;
  std::vector<dem::Bond> bonds;
  dem::NetworkTopology topology;
};

// A disordered FCC cell of `cells`^3 unit cells, bonded with gap ratio 0.4.
Network network(int cells, unsigned seed, double K = 5.0) {
  Network n;
  n.packing = dem::testing::jittered_fcc(1e-3, cells, 0.2, 0.3, seed);
  n.bonds = dem::build_bonds(n.packing, std::vector<int>(n.packing.x.size(), 0), {{60e9, K, 1.0}},
                             dem::BondingOptions{});
  n.topology = dem::analyse_topology(n.packing.x.size(), n.bonds);
  return n;
}

dem::BondOperator make_operator(const Network& n) {
  return dem::BondOperator(n.packing.cell, n.packing.x, n.packing.radius, n.bonds, n.topology);
}

std::vector<double> random_vector(std::size_t size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(size);
  for (double& x : v) x = 1e-6 * u(rng);
  return v;
}

double max_abs(const dem::Matrix6d& m) { return m.cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("Tiles of one colour never share a bond and the numbering is a permutation",
          "[core][static][solver]") {
  // 6^3 FCC cells: several tiles per colour, so the parallel sweep really runs tiles side by side.
  const Network n = network(6, 21);
  const dem::BondOperator op = make_operator(n);
  const dem::detail::OperatorLayout& L = op.layout();
  REQUIRE(op.colour_count() == 8);
  REQUIRE(L.tile_count() >= 16);
  std::vector<std::uint32_t> tile_of(op.sphere_count()), colour_of_tile(L.tile_count());
  for (int c = 0; c < 8; ++c)
    for (std::uint32_t t = L.colour_first[c]; t < L.colour_first[c + 1]; ++t) {
      colour_of_tile[t] = c;
      for (std::uint32_t s = L.tile_first[t]; s < L.tile_first[t + 1]; ++s) tile_of[s] = t;
    }
  for (std::size_t s = 0; s < op.sphere_count(); ++s) {
    for (std::uint32_t k = L.first[s]; k < L.first[s + 1]; ++k) {
      const std::uint32_t o = L.half[k].other;
      CHECK((k < L.upper[s]) == (o < s));
      // Same tile, or a tile of another colour.
      CHECK((tile_of[o] == tile_of[s] || colour_of_tile[tile_of[o]] != colour_of_tile[tile_of[s]]));
    }
  }
  std::set<std::uint32_t> originals;
  for (std::size_t s = 0; s < op.sphere_count(); ++s) {
    originals.insert(op.sphere_of(s));
    CHECK(n.topology.component[op.sphere_of(s)] == op.component_of(s));
  }
  CHECK(originals.size() == op.sphere_count());

  // branch(b) follows the operator order of bond_forces and love_weber_stress.
  std::vector<Eigen::Vector3d> unit(op.bond_count(), Eigen::Vector3d::UnitX());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double scale = 0.0;
  for (std::size_t b = 0; b < op.bond_count(); ++b) {
    sum += op.branch(b);
    scale += op.branch(b).norm();
  }
  const Eigen::Matrix3d sigma = op.love_weber_stress(unit) * op.volume();
  CHECK((sigma.row(0).transpose() - sum).norm() <= 1e-14 * scale);
  CHECK(op.bond_count() == n.bonds.size());

  // input_bond(b) names each input bond once, with bond b's branch vector (negated if reversed).
  std::set<std::uint32_t> inputs;
  std::size_t reversed = 0;
  for (std::size_t b = 0; b < op.bond_count(); ++b) {
    const dem::BondOperator::InputBond input = op.input_bond(b);
    const dem::Bond& bond = n.bonds.at(input.index);
    const Eigen::Vector3d l =
        n.packing.cell.branch(n.packing.x[bond.i], n.packing.x[bond.j], bond.image);
    CHECK((op.branch(b) - (input.reversed ? -l : l)).norm() <= 1e-14 * l.norm());
    inputs.insert(input.index);
    reversed += input.reversed;
  }
  CHECK(inputs.size() == op.bond_count());
  CHECK(reversed > 0);
}

TEST_CASE("The per-sphere product is symmetric and agrees across kernel variants",
          "[core][static][solver]") {
  const Network n = network(4, 5);
  const dem::BondOperator op = make_operator(n);
  const std::size_t entries = 36 * op.sphere_count();
  const std::vector<double> a = random_vector(entries, 1), b = random_vector(entries, 2);
  std::vector<double> ka(entries), kb(entries);
  op.apply<6>(a.data(), ka.data());
  op.apply<6>(b.data(), kb.data());
  double ab = 0.0, ba = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < entries; ++k) {
    ab += a[k] * kb[k];
    ba += b[k] * ka[k];
    scale += std::abs(a[k] * kb[k]);
  }
  CHECK(std::abs(ab - ba) <= 1e-13 * scale);

  // apply<1> per column equals apply<6>.
  for (int r = 0; r < 6; ++r) {
    std::vector<double> col(6 * op.sphere_count()), kcol(6 * op.sphere_count());
    for (std::size_t k = 0; k < col.size(); ++k) col[k] = a[6 * k + r];
    op.apply<1>(col.data(), kcol.data());
    for (std::size_t k = 0; k < col.size(); ++k)
      CHECK_THAT(kcol[k], WithinAbs(ka[6 * k + r], 1e-12 * std::abs(ka[6 * k + r]) + 1e-30));
  }

  // Every instruction-set variant computes the same product up to rounding, for 6 and 3 cases.
  {
    const auto* generic3 = dem::detail::sweep_kernels_for<3>("generic");
    REQUIRE(generic3 != nullptr);
    const std::size_t entries3 = 18 * op.sphere_count();
    std::vector<double> in3(a.begin(), a.begin() + entries3), reference3(entries3);
    generic3->apply(op.layout(), 0, op.sphere_count(), 1.0, false, in3.data(), reference3.data());
    double norm3 = 0.0;
    for (double v : reference3) norm3 = std::max(norm3, std::abs(v));
    for (const char* isa : {"avx2", "avx512"}) {
      const auto* k = dem::detail::sweep_kernels_for<3>(isa);
      if (!k) continue;
      INFO(isa << ", 3 cases");
      std::vector<double> out(entries3);
      k->apply(op.layout(), 0, op.sphere_count(), 1.0, false, in3.data(), out.data());
      double diff = 0.0;
      for (std::size_t i = 0; i < entries3; ++i)
        diff = std::max(diff, std::abs(out[i] - reference3[i]));
      CHECK(diff <= 1e-13 * norm3);
    }
  }
  const auto* generic = dem::detail::sweep_kernels_for<6>("generic");
  REQUIRE(generic != nullptr);
  std::vector<double> reference(entries);
  const dem::detail::OperatorLayout& L = op.layout();
  generic->apply(L, 0, op.sphere_count(), 1.0, false, a.data(), reference.data());
  double norm = 0.0;
  for (double v : reference) norm = std::max(norm, std::abs(v));
  for (const char* isa : {"avx2", "avx512"}) {
    const auto* k = dem::detail::sweep_kernels_for<6>(isa);
    if (!k) continue;
    INFO(isa);
    std::vector<double> out(entries);
    k->apply(L, 0, op.sphere_count(), 1.0, false, a.data(), out.data());
    double diff = 0.0;
    for (std::size_t i = 0; i < entries; ++i)
      diff = std::max(diff, std::abs(out[i] - reference[i]));
    CHECK(diff <= 1e-13 * norm);
  }
}

TEST_CASE("SSOR and block-Jacobi conjugate gradients converge to the same stiffness",
          "[core][static][solver]") {
  const Network n = network(4, 9);
  const dem::BondOperator op = make_operator(n);
  dem::StaticSolverOptions options;
  options.tolerance = 1e-13;
  options.preconditioner = dem::Preconditioner::ssor;
  const dem::StaticSolution ssor = dem::solve_static(op, options);
  options.preconditioner = dem::Preconditioner::block_jacobi;
  const dem::StaticSolution jacobi = dem::solve_static(op, options);
  options.preconditioner = dem::Preconditioner::ssor;
  options.relaxation = 1.0;  // symmetric Gauss-Seidel (the default over-relaxes)
  const dem::StaticSolution gauss_seidel = dem::solve_static(op, options);
  CHECK(ssor.converged);
  CHECK(jacobi.converged);
  CHECK(gauss_seidel.converged);
  // SGS needs well under half the block-Jacobi iterations on disordered networks.
  CHECK(2 * ssor.iterations < jacobi.iterations);
  CHECK(max_abs(ssor.C - jacobi.C) <= 1e-10 * max_abs(jacobi.C));
  CHECK(max_abs(gauss_seidel.C - jacobi.C) <= 1e-10 * max_abs(jacobi.C));
  CHECK(ssor.relative_residual < 1e-6);
  options.relaxation = 1.3;
  options.cases = dem::LoadCases::normal;
  const dem::StaticSolution normal = dem::solve_static(op, options);
  CHECK(normal.converged);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      CHECK_THAT(normal.C(i, j), WithinAbs(jacobi.C(i, j), 1e-10 * max_abs(jacobi.C)));
  // The fields' error is linear in the solver error (C's is quadratic), hence the looser bound.
  for (int k = 0; k < 6; ++k) {
    double diff = 0.0, size = 0.0;
    for (std::size_t s = 0; s < op.sphere_count(); ++s) {
      diff = std::max(diff, (ssor.w[k][s] - jacobi.w[k][s]).norm());
      size = std::max(size, jacobi.w[k][s].norm());
    }
    CHECK(diff <= 1e-5 * size);
  }
}

TEST_CASE("The SSOR solve is bitwise identical for one and two threads on a tiled cell",
          "[core][static][determinism]") {
#ifdef _OPENMP
  const Network n = network(6, 3);
  const dem::BondOperator op = make_operator(n);
  REQUIRE(op.layout().colour_first[1] - op.layout().colour_first[0] >= 2);
  const int before = omp_get_max_threads();
  dem::StaticSolverOptions options;
  options.tolerance = 1e-8;
  omp_set_num_threads(1);
  const dem::StaticSolution one = dem::solve_static(op, options);
  omp_set_num_threads(2);
  const dem::StaticSolution two = dem::solve_static(op, options);
  omp_set_num_threads(before);
  CHECK(one.iterations == two.iterations);
  CHECK(one.estimated_error == two.estimated_error);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) CHECK(one.C(i, j) == two.C(i, j));
  bool fields_equal = true;
  for (int k = 0; k < 6; ++k)
    for (std::size_t s = 0; s < op.sphere_count(); ++s)
      fields_equal =
          fields_equal && one.w[k][s] == two.w[k][s] && one.theta[k][s] == two.theta[k][s];
  CHECK(fields_equal);
#else
  SUCCEED("built without OpenMP: one thread only");
#endif
}

TEST_CASE("A warm start from a neighbouring stiffness ratio saves iterations",
          "[core][static][solver]") {
  const Network a = network(5, 13, 5.0), b = network(5, 13, 5.5);
  const dem::BondOperator op_a = make_operator(a), op_b = make_operator(b);
  dem::StaticSolverOptions options;
  options.tolerance = 1e-8;
  const dem::StaticSolution first = dem::solve_static(op_a, options);
  const dem::StaticSolution cold = dem::solve_static(op_b, options);
  options.initial_guess = &first;
  const dem::StaticSolution warm = dem::solve_static(op_b, options);
  CHECK(warm.converged);
  CHECK(warm.iterations < cold.iterations);
  CHECK(max_abs(warm.C - cold.C) <= 1e-7 * max_abs(cold.C));
  options.preconditioner = dem::Preconditioner::block_jacobi;
  const dem::StaticSolution warm_jacobi = dem::solve_static(op_b, options);
  CHECK(max_abs(warm_jacobi.C - cold.C) <= 1e-7 * max_abs(cold.C));
}

TEST_CASE("The estimated error bounds the true error of C", "[core][static][solver]") {
  const Network n = network(5, 17);
  const dem::BondOperator op = make_operator(n);
  dem::StaticSolverOptions options;
  options.tolerance = 1e-14;
  const dem::StaticSolution reference = dem::solve_static(op, options);
  for (double tolerance : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
    options.tolerance = tolerance;
    const dem::StaticSolution s = dem::solve_static(op, options);
    INFO("tolerance " << tolerance << ", " << s.iterations << " iterations");
    CHECK(s.converged);
    CHECK(max_abs(s.C - reference.C) <= tolerance * max_abs(reference.C));
  }
}

TEST_CASE("Bad solver options are rejected", "[core][static][errors]") {
  const Network n = network(2, 1);
  const dem::BondOperator op = make_operator(n);
  dem::StaticSolverOptions options;
  options.relaxation = 2.0;
  CHECK_THROWS_AS(dem::solve_static(op, options), std::invalid_argument);
  options.relaxation = 0.0;
  CHECK_THROWS_AS(dem::solve_static(op, options), std::invalid_argument);
  options.relaxation = 1.0;
  dem::StaticSolution wrong;
  wrong.cases = 6;
  wrong.w.assign(6, std::vector<Eigen::Vector3d>(op.sphere_count() + 1, Eigen::Vector3d::Zero()));
  wrong.theta = wrong.w;
  options.initial_guess = &wrong;
  CHECK_THROWS_AS(dem::solve_static(op, options), std::invalid_argument);
  options.initial_guess = nullptr;
  options.cases = dem::LoadCases::normal;
  const dem::StaticSolution six = dem::solve_static(op, dem::StaticSolverOptions{});
  options.initial_guess = &six;  // 6 cases for a 3-case solve
  CHECK_THROWS_AS(dem::solve_static(op, options), std::invalid_argument);

  // A sphere bonded only to its own images has a singular block: SSOR refuses, automatic falls
  // back to block Jacobi.
  const dem::Packing one = dem::testing::simple_cubic(1e-3, 1);
  dem::BondingOptions bonding;
  bonding.gap_ratio = 0.1;
  const auto bonds = dem::build_bonds(one, {0}, {{5e9, 3.0, 1.0}}, bonding);
  const auto topology = dem::analyse_topology(1, bonds);
  const dem::BondOperator single(one.cell, one.x, one.radius, bonds, topology);
  dem::StaticSolverOptions strict;
  strict.preconditioner = dem::Preconditioner::ssor;
  CHECK_THROWS_AS(dem::solve_static(single, strict), std::invalid_argument);
  CHECK_NOTHROW(dem::solve_static(single, dem::StaticSolverOptions{}));
}
