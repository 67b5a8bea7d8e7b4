// Re-solving a kept bond network with new stiffnesses: bitwise the results of a fresh build.
#include <catch2/catch.hpp>
#include <cstring>
#include <stdexcept>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/bond_stiffness.hpp"
#include "core/packing/generator.hpp"
#include "core/rve/builder.hpp"
#include "core/rve/kept_network.hpp"
#include "core/statics/homogenization.hpp"
#include "core/statics/static_network.hpp"

namespace {

const dem::Packing& small_packing() {
  static const dem::Packing p = [] {
    dem::PackingSpec spec;
    spec.particles = 1500;
    spec.seed = 5;
    return dem::generate_packing(spec);
  }();
  return p;
}

dem::Sample one_phase(const dem::BondMaterial& m) {
  dem::Sample s;
  s.packing = small_packing();
  s.phase.assign(s.packing.x.size(), 0);
  s.materials = {m};
  s.phase_names = {"glass"};
  return s;
}

// Two phases: spheres in the lower half of the cell (fractional z < 0.5) are phase 1.
dem::Sample two_phase(const dem::BondMaterial& matrix, const dem::BondMaterial& inclusion,
                      dem::InterfaceRule rule) {
  dem::Sample s = one_phase(matrix);
  for (std::size_t p = 0; p < s.phase.size(); ++p)
    s.phase[p] = s.packing.cell.fractional(s.packing.x[p])[2] < 0.5 ? 1 : 0;
  s.materials = {matrix, inclusion};
  s.phase_names = {"glass", "alumina"};
  s.bonding.interface_rule = rule;
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Everything a solve returns, bit for bit: C, the iteration count, error estimates and fields.
void check_bitwise(const dem::Homogenization& a, const dem::Homogenization& b) {
  REQUIRE(a.solution.iterations == b.solution.iterations);
  REQUIRE(a.solution.cases == b.solution.cases);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      INFO("C(" << i << "," << j << ") = " << a.solution.C(i, j) << " vs " << b.solution.C(i, j));
      CHECK(same_bits(a.solution.C(i, j), b.solution.C(i, j)));
    }
  CHECK(same_bits(a.solution.estimated_error, b.solution.estimated_error));
  CHECK(same_bits(a.solution.relative_residual, b.solution.relative_residual));
  CHECK(same_bits(a.isotropic.E, b.isotropic.E));
  CHECK(same_bits(a.isotropic.nu, b.isotropic.nu));
  CHECK(a.loaded_bonds == b.loaded_bonds);
  bool fields_equal = a.solution.w.size() == b.solution.w.size();
  for (std::size_t r = 0; fields_equal && r < a.solution.w.size(); ++r)
    fields_equal = a.solution.w[r] == b.solution.w[r] && a.solution.theta[r] == b.solution.theta[r];
  CHECK(fields_equal);
}

const dem::BondMaterial kGlass{1.009e11, 5.69, 1.0};
const std::vector<dem::BondMaterial> kOthers = {
    {3.0e11, 2.0, 1.0}, {5.0e10, 11.0, 0.8}, {1.2e11, 1.05, 0.6}, {1.009e11, 5.69, 1.0}};

}  // namespace

TEST_CASE("restiffen_bonds gives bitwise the bonds build_bonds installs for the new materials",
          "[core][network][restiffen]") {
  for (dem::InterfaceRule rule : {dem::InterfaceRule::matrix, dem::InterfaceRule::series}) {
    const dem::Sample s = two_phase(kGlass, {4e11, 12.0, 0.9}, rule);
    std::vector<dem::Bond> bonds = dem::build_bonds(s.packing, s.phase, s.materials, s.bonding);
    const std::vector<dem::BondMaterial> next = {{7e10, 3.0, 0.7}, {2e11, 8.0, 1.0}};
    dem::restiffen_bonds(s.packing.radius, s.phase, next, rule, bonds);
    const std::vector<dem::Bond> fresh = dem::build_bonds(s.packing, s.phase, next, s.bonding);
    REQUIRE(bonds.size() == fresh.size());
    std::size_t differing = 0;
    for (std::size_t b = 0; b < bonds.size(); ++b) {
      const dem::Bond &x = bonds[b], &y = fresh[b];
      differing += !(x.i == y.i && x.j == y.j && x.image == y.image &&
                     same_bits(x.normal, y.normal) && same_bits(x.shear, y.shear) &&
                     same_bits(x.bending, y.bending) && same_bits(x.twisting, y.twisting));
    }
    CHECK(differing == 0);
  }
}

TEST_CASE("A restiffened one-phase network solves bitwise as a fresh build, in any order",
          "[core][static][restiffen][determinism]") {
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-6;
  dem::StaticNetwork network(one_phase(kGlass));
  const dem::Homogenization first = network.homogenize(solver);
  check_bitwise(first, dem::homogenize(one_phase(kGlass), solver));
  for (const dem::BondMaterial& m : kOthers) {
    INFO("E* = " << m.E_star << ", K* = " << m.K_star << ", lambda = " << m.radius_factor);
    network.restiffen(std::vector<dem::BondMaterial>{m});
    check_bitwise(network.homogenize(solver), dem::homogenize(one_phase(m), solver));
  }
  // The last material is the first again: nothing of the solves in between is kept.
  check_bitwise(network.homogenize(solver), first);
  // The stiffness really changes with the materials (the test could not pass by ignoring them).
  network.restiffen(std::vector<dem::BondMaterial>{kOthers[0]});
  CHECK(network.homogenize(solver).solution.C(0, 0) != first.solution.C(0, 0));
}

TEST_CASE("A restiffened multi-phase network solves bitwise as a fresh build",
          "[core][static][restiffen]") {
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-6;
  for (dem::InterfaceRule rule : {dem::InterfaceRule::matrix, dem::InterfaceRule::series}) {
    INFO("interface rule " << dem::to_string(rule));
    dem::StaticNetwork network(two_phase(kGlass, {4e11, 12.0, 1.0}, rule));
    const std::vector<std::vector<dem::BondMaterial>> sets = {
        {{7e10, 3.0, 1.0}, {2e11, 8.0, 1.0}}, {{3e11, 1.5, 0.8}, {3e10, 20.0, 0.5}}};
    for (const auto& materials : sets) {
      network.restiffen(materials);
      check_bitwise(network.homogenize(solver),
                    dem::homogenize(two_phase(materials[0], materials[1], rule), solver));
    }
  }
}

TEST_CASE("An RVE network restiffened with its builder's bonds solves bitwise as a fresh one",
          "[core][static][restiffen][rve]") {
  const dem::Packing& p = small_packing();
  dem::BondingOptions options;
  const std::vector<dem::Bond> base =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {kGlass}, options);
  dem::InclusionSpec spec;
  spec.fraction = 0.3;
  const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
  dem::RveRules rules;
  rules.interface = dem::InterfaceRule::split;
  const dem::BondMaterial alumina{4e11, 12.0, 1.0}, softer{6e10, 4.0, 1.0};
  const dem::RveNetwork a = dem::build_rve_network(p, base, inc, spec, {kGlass, alumina}, rules);
  const dem::RveNetwork b = dem::build_rve_network(p, base, inc, spec, {kGlass, softer}, rules);
  dem::Sample sample = one_phase(kGlass);
  sample.phase = a.phase;
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-6;
  dem::StaticNetwork network(sample, a.bonds);
  network.restiffen(b.bonds);
  check_bitwise(network.homogenize(solver), dem::homogenize(sample, b.bonds, solver));
}

TEST_CASE("Restiffening refuses another bond list and bad materials and leaves the network as is",
          "[core][static][restiffen][errors]") {
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-6;
  dem::StaticNetwork network(one_phase(kGlass));
  const dem::Homogenization before = network.homogenize(solver);
  std::vector<dem::Bond> shorter = network.bonds();
  shorter.pop_back();
  CHECK_THROWS_AS(network.restiffen(shorter), std::invalid_argument);
  std::vector<dem::Bond> rewired = network.bonds();
  std::swap(rewired.front(), rewired.back());  // same count, other spheres at those places
  CHECK_THROWS_AS(network.restiffen(rewired), std::invalid_argument);
  CHECK_THROWS_AS(network.restiffen(std::vector<dem::BondMaterial>{{-1.0, 2.0, 1.0}}),
                  dem::InputError);
  CHECK_THROWS_AS(network.restiffen(std::vector<dem::BondMaterial>{}), dem::InputError);
  check_bitwise(network.homogenize(solver), before);
}

TEST_CASE("Set-up and restiffening give the same solution for one and two threads",
          "[core][static][restiffen][determinism]") {
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-6;
  auto run = [&](int n) {
    omp_set_num_threads(n);
    dem::StaticNetwork network(two_phase(kGlass, {4e11, 12.0, 1.0}, dem::InterfaceRule::series));
    network.restiffen(std::vector<dem::BondMaterial>{{7e10, 3.0, 1.0}, {2e11, 8.0, 1.0}});
    return network.homogenize(solver);
  };
  const dem::Homogenization one = run(1), two = run(2);
  omp_set_num_threads(threads);
  check_bitwise(one, two);
#else
  SUCCEED("built without OpenMP: one thread only");
#endif
}

TEST_CASE("A kept RVE network restiffens for solid RVEs, rebuilds for pores, bitwise fresh",
          "[core][static][restiffen][rve]") {
  const dem::Packing& p = small_packing();
  const std::vector<dem::Bond> base =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {kGlass}, dem::BondingOptions{});
  const dem::BondMaterial alumina{4e11, 12.0, 1.0};
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-6;
  dem::KeptRveNetwork kept;
  // Solid fractions and rules keep every bond (restiffened); a pore fraction removes some
  // (rebuilt); the solid RVE after it restiffens the pore's network no more (rebuilt again).
  struct Case {
    dem::InclusionKind kind;
    double fraction;
    dem::InterfaceRule rule;
  };
  const Case cases[] = {{dem::InclusionKind::solid, 0.1, dem::InterfaceRule::majority},
                        {dem::InclusionKind::solid, 0.4, dem::InterfaceRule::series},
                        {dem::InclusionKind::pore, 0.2, dem::InterfaceRule::majority},
                        {dem::InclusionKind::solid, 0.2, dem::InterfaceRule::split}};
  double previous_C11 = 0.0;
  for (const Case& c : cases) {
    INFO("kind " << dem::to_string(c.kind) << ", fraction " << c.fraction);
    dem::InclusionSpec spec;
    spec.kind = c.kind;
    spec.fraction = c.fraction;
    dem::RveRules rules;
    rules.interface = c.rule;
    const bool pores = c.kind == dem::InclusionKind::pore;
    const std::vector<dem::BondMaterial> materials =
        pores ? std::vector<dem::BondMaterial>{kGlass}
              : std::vector<dem::BondMaterial>{kGlass, alumina};
    const dem::RveNetwork rve = dem::build_rve_network(
        p, base, dem::place_inclusions(p.cell, spec), spec, materials, rules);
    dem::Sample sample = one_phase(kGlass);
    sample.phase = rve.phase;
    const dem::Homogenization h = kept.homogenize(sample, rve.bonds, solver);
    check_bitwise(h, dem::homogenize(sample, rve.bonds, solver));
    CHECK(h.solution.C(0, 0) != previous_C11);  // each case is another network's stiffness
    previous_C11 = h.solution.C(0, 0);
  }
  CHECK(kept.builds() == 3);
}
