// Free-boundary (FBC) tension tests: closed form on a lattice, and a random cube against PBC.
#include <catch2/catch.hpp>

#include "core/network/bond_network.hpp"
#include "core/packing/generator.hpp"
#include "core/rve/free_boundary.hpp"
#include "core/statics/homogenization.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("Free simple cubic cube in tension: E = k_n A / a and nu = 0", "[core][fbc][physics]") {
  // n^3 spheres of radius a/2 on a simple cubic lattice, bonded to their face neighbours. Cut out
  // of the periodic cell, each of the n^2 chains along x has n - 1 bonds in series between the
  // platen layers: F = n^2 k_n A delta / (n - 1), eps = delta / ((n - 1) a), face area (n a)^2,
  // so E = k_n A / a, the periodic C11; the axial bonds carry no lateral coupling: nu = 0.
  const double a = 1.0e-3;
  const int n = 5;
  const dem::Packing p = dem::testing::simple_cubic(a, n);
  dem::BondingOptions options;
  options.gap_ratio = 0.1;
  const dem::BondMaterial m{20e9, 2.5, 1.0};
  const std::vector<dem::Bond> bonds =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {m}, options);
  dem::FreeBoundaryOptions fo;
  fo.layer_thickness = 0.5;  // one lattice plane per platen
  fo.tolerance = 1e-10;
  const dem::FreeBoundaryResult r = dem::free_boundary_tests(p, bonds, fo);
  CHECK(r.converged);
  CHECK(r.cut_bonds == 3u * n * n);
  CHECK(r.spheres == static_cast<std::size_t>(n * n * n));
  const double expected = bonds[0].normal / a;
  for (int d = 0; d < 3; ++d) {
    CHECK_THAT(r.tests.E[d], WithinRel(expected, 1e-8));
    for (int e = 0; e < 3; ++e)
      if (e != d) CHECK_THAT(r.tests.nu(d, e), WithinAbs(0.0, 1e-8));
  }
}

TEST_CASE("Free random cube is a little softer than the periodic cell", "[core][fbc][physics]") {
  // Free faces lose bonds: E_FBC < E_PBC by a surface fraction of order r / a (here ~10 %).
  dem::PackingSpec spec;
  spec.particles = 1500;
  spec.seed = 2;
  const dem::Packing p = dem::generate_packing(spec);
  const dem::BondMaterial m{1e11, 5.7, 1.0};
  const std::vector<dem::Bond> bonds =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {m}, dem::BondingOptions{});
  const dem::FreeBoundaryResult r = dem::free_boundary_tests(p, bonds);
  dem::Sample sample;
  sample.packing = p;
  sample.phase.assign(p.x.size(), 0);
  sample.materials = {m};
  dem::StaticSolverOptions so;
  so.cases = dem::LoadCases::normal;
  const dem::Homogenization h = dem::homogenize(sample, bonds, so);
  CHECK(r.converged);
  CHECK(r.isotropic.E < h.isotropic.E);
  CHECK(r.isotropic.E > 0.75 * h.isotropic.E);
  CHECK_THAT(r.isotropic.nu, WithinAbs(h.isotropic.nu, 0.03));
}
