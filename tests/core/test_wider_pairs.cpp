// Bonds from the neighbour pairs of a wider search: bitwise the bonds of a search at each gap.
#include <catch2/catch.hpp>
#include <cstring>

#include "core/network/bond_network.hpp"
#include "core/packing/generator.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/statics/static_network.hpp"

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bonds(const std::vector<dem::Bond>& a, const std::vector<dem::Bond>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const dem::Bond &x = a[k], &y = b[k];
    if (!(x.i == y.i && x.j == y.j && x.image == y.image && same_bits(x.normal, y.normal) &&
          same_bits(x.shear, y.shear) && same_bits(x.bending, y.bending) &&
          same_bits(x.twisting, y.twisting))) {
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("Bonds filtered from a wider search are bitwise those of a search at each gap",
          "[core][network][bonds]") {
  dem::PackingSpec spec;
  spec.particles = 1200;
  spec.seed = 11;
  const dem::Packing p = dem::generate_packing(spec);
  const std::vector<int> phase(p.x.size(), 0);
  const std::vector<dem::BondMaterial> glass = {{1.0e11, 5.7, 1.0}};
  dem::ContactLaw yade;
  yade.name = dem::ContactLawName::yade_cohfrict;
  yade.interaction_detection_factor = 1.3;
  for (const dem::ContactLaw& law : {dem::ContactLaw{}, yade}) {
    dem::BondingOptions widest;
    widest.law = law;
    widest.gap_ratio = 0.8;
    const std::vector<dem::NeighbourPair> pairs =
        dem::find_neighbour_pairs(p.cell, p.x, p.radius, dem::bond_search_gap(p, widest));
    std::size_t previous = 0;
    for (double gap : {0.05, 0.2, 0.4, 0.63, 0.8}) {
      INFO("law " << static_cast<int>(law.name) << ", gap ratio " << gap);
      dem::BondingOptions options = widest;
      options.gap_ratio = gap;
      const std::vector<dem::Bond> direct = dem::build_bonds(p, phase, glass, options);
      CHECK(same_bonds(dem::build_bonds(p, phase, glass, options, pairs), direct));
      if (law.name == dem::ContactLawName::flat_joint) CHECK(direct.size() > previous);
      previous = direct.size();
      // A network built on the wider pairs is the fresh one too.
      dem::Sample sample;
      sample.packing = p;
      sample.phase = phase;
      sample.materials = glass;
      sample.bonding = options;
      CHECK(same_bonds(dem::StaticNetwork(sample, pairs).bonds(), direct));
    }
  }
}
