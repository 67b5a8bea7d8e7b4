// Geometric, sphere-volume and bond-count fractions of an RVE.
// SPDX-License-Identifier: MIT
#include "core/rve/fractions.hpp"

#include "core/types.hpp"

namespace dem {

std::string to_string(FractionDefinition definition) {
  switch (definition) {
    case FractionDefinition::geometric:
      return "geometric";
    case FractionDefinition::sphere_volume:
      return "sphere_volume";
    case FractionDefinition::bond_count:
      return "bond_count";
  }
  return "unknown";
}

double fraction_of(const PhaseFractions& fractions, FractionDefinition definition) {
  switch (definition) {
    case FractionDefinition::geometric:
      return fractions.geometric;
    case FractionDefinition::sphere_volume:
      return fractions.sphere_volume;
    case FractionDefinition::bond_count:
      return fractions.bond_count;
  }
  return 0.0;
}

PhaseFractions phase_fractions(const Packing& packing, const RveNetwork& rve) {
  PhaseFractions f;
  f.geometric = geometric_fraction(packing.cell, rve.inclusions);
  double total = 0.0, inclusion = 0.0;
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    const double r = packing.radius[p];
    const double v = r * r * r;  // the common factor 4 pi / 3 cancels
    total += v;
    if (rve.phase[p] == 1) inclusion += v;
  }
  if (rve.spec.kind == InclusionKind::pore) {
    f.sphere_volume = total > 0.0 ? rve.removed_sphere_volume / (4.0 / 3.0 * kPi * total) : 0.0;
    f.bond_count = rve.base_bonds > 0 ? static_cast<double>(rve.removed_bonds) /
                                            static_cast<double>(rve.base_bonds)
                                      : 0.0;
  } else {
    f.sphere_volume = total > 0.0 ? inclusion / total : 0.0;
    std::size_t inside = 0;
    for (BondClass c : rve.bond_class) inside += c == BondClass::inclusion ? 1 : 0;
    f.bond_count = rve.bond_class.empty()
                       ? 0.0
                       : static_cast<double>(inside) / static_cast<double>(rve.bond_class.size());
  }
  return f;
}

}  // namespace dem
