// Inclusion (or pore) fractions of an RVE by geometry, by sphere volume (paper Eq. 7) and by bond
// count (paper Eq. 8).
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "core/packing/packing.hpp"
#include "core/rve/builder.hpp"

namespace dem {

/// The three fraction definitions of the paper (section 4.2.3); each result states all three.
struct PhaseFractions {
  /// Volume of the inclusion (or pore) spheres over the cell volume [-]: the continuum value,
  /// the one the Hashin-Shtrikman bounds and FEM/FFT solutions of the same cell refer to.
  double geometric = 0.0;
  /// Eq. 7: volume of the discrete elements in the inclusions over that of all elements [-].
  /// Pores: volume of the removed elements over that of all elements of the full packing.
  double sphere_volume = 0.0;
  /// Eq. 8: bonds inside the inclusions over all bonds, interface bonds counted as matrix [-].
  /// Pores: bonds deleted in building the RVE over the bonds of the full packing.
  double bond_count = 0.0;
};

/// Which definition a comparison uses.
enum class FractionDefinition { geometric, sphere_volume, bond_count };
/// Every definition, in the order of the enum (the order of RveResult::comparisons).
inline constexpr FractionDefinition kAllFractionDefinitions[] = {FractionDefinition::geometric,
                                                                 FractionDefinition::sphere_volume,
                                                                 FractionDefinition::bond_count};
std::string to_string(FractionDefinition definition);
/// The fraction of one definition.
double fraction_of(const PhaseFractions& fractions, FractionDefinition definition);

/// Fractions of an RVE built on `packing` (the full, un-removed packing).
PhaseFractions phase_fractions(const Packing& packing, const RveNetwork& rve);

}  // namespace dem
