// Inclusion fractions by geometry, sphere volume (Eq. 7) and bond count (Eq. 8) on a hand case.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/network/bond_network.hpp"
#include "core/rve/builder.hpp"
#include "core/rve/fractions.hpp"
#include "core/types.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinRel;

namespace {

// A 4x4x4 simple cubic lattice of spacing a (64 equal spheres, 192 face bonds) and one inclusion
// of radius 1.1 a centred on a sphere: it holds that sphere and its 6 face neighbours (at a), not
// the edge neighbours (at 1.414 a). Inside bonds: the 6 from the centre; the neighbours are not
// bonded to each other.
struct HandCase {
  double a = 1.0e-3;
  dem::Packing packing = dem::testing::simple_cubic(1.0e-3, 4);
  std::vector<dem::Bond> bonds;
  dem::Inclusions inclusion;
  HandCase() {
    dem::BondingOptions options;
    options.gap_ratio = 0.1;
    bonds = dem::build_bonds(packing, std::vector<int>(64, 0), {dem::BondMaterial{}}, options);
    inclusion.centre = {a * Eigen::Vector3d(1.5, 1.5, 1.5)};
    inclusion.radius = 1.1 * a;
  }
};

}  // namespace

TEST_CASE("Fractions of a solid inclusion on a lattice, counted by hand", "[core][fractions]") {
  HandCase c;
  REQUIRE(c.bonds.size() == 192);
  dem::InclusionSpec spec;
  const dem::RveNetwork rve = dem::build_rve_network(
      c.packing, c.bonds, c.inclusion, spec, {dem::BondMaterial{}, dem::BondMaterial{}}, {});
  const dem::PhaseFractions f = dem::phase_fractions(c.packing, rve);
  CHECK_THAT(f.geometric, WithinRel(4.0 / 3.0 * dem::kPi * std::pow(1.1, 3) / 64.0, 1e-12));
  CHECK_THAT(f.sphere_volume, WithinRel(7.0 / 64.0, 1e-12));
  CHECK_THAT(f.bond_count,
             WithinRel(6.0 / 192.0, 1e-12));  // the 24 interface bonds count as matrix
  std::size_t interface = 0;
  for (dem::BondClass k : rve.bond_class) interface += k == dem::BondClass::interface ? 1 : 0;
  CHECK(interface == 6 * 5);
  CHECK(dem::fraction_of(f, dem::FractionDefinition::bond_count) == f.bond_count);
}

TEST_CASE("Fractions of a pore on a lattice: removed spheres and deleted bonds",
          "[core][fractions]") {
  HandCase c;
  dem::InclusionSpec spec;
  spec.kind = dem::InclusionKind::pore;
  dem::RveRules rules;
  rules.pore = dem::PoreRule::centre;
  const dem::RveNetwork rve =
      dem::build_rve_network(c.packing, c.bonds, c.inclusion, spec, {dem::BondMaterial{}}, rules);
  const dem::PhaseFractions f = dem::phase_fractions(c.packing, rve);
  CHECK(rve.pore_spheres == 7);
  CHECK(rve.fragment_spheres == 0);
  // Deleted: the centre's 6 bonds and the other 5 of each neighbour.
  CHECK(rve.removed_bonds == 36);
  CHECK_THAT(f.sphere_volume, WithinRel(7.0 / 64.0, 1e-12));
  CHECK_THAT(f.bond_count, WithinRel(36.0 / 192.0, 1e-12));
}
