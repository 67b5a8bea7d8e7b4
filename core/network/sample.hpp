// A bonded-particle sample: what the engines take as input.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "core/network/bond_material.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"

namespace dem {

/// A bonded-particle sample: packing, phase of each sphere, bond material per phase.
struct Sample {
  Packing packing;
  std::vector<int> phase;                ///< per sphere; 0 = matrix
  std::vector<BondMaterial> materials;   ///< per phase
  std::vector<std::string> phase_names;  ///< per phase, for reports
  BondingOptions bonding;
};

}  // namespace dem
