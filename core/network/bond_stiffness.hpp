// Stiffness assignment apart from bond geometry: new materials on an existing bond list.
// SPDX-License-Identifier: MIT
#pragma once
#include <vector>

#include "core/network/bond_material.hpp"
#include "core/network/bond_network.hpp"

namespace dem {

/// Gives every bond of `bonds` (from build_bonds on a packing of these sphere radii [m] and
/// phases; any materials) the
/// flat-joint stiffness of `materials` (flat_joint_bond) by the interface rule `rule` as
/// build_bonds applies it: for `matrix` the material of the lower phase index, otherwise each
/// end's own. Sphere indices and images are kept, so the result is bitwise the list build_bonds
/// returns for these materials, without the neighbour search. Runs in parallel; each bond is
/// independent, so the result does not depend on the thread count.
/// @throws std::invalid_argument if `phase` does not have one entry per sphere or a bond names a
/// sphere beyond the packing; InputError for a phase without material or the `split`/`majority`
/// rule on more than one phase (as build_bonds).
void restiffen_bonds(const std::vector<double>& radius, const std::vector<int>& phase,
                     const std::vector<BondMaterial>& materials, InterfaceRule rule,
                     std::vector<Bond>& bonds);

/// The same under any contact law (law_bond in contact_law.hpp); `length` holds each bond's
/// centre distance [m] (bond_lengths), needed by laws other than flat_joint (may be empty for
/// flat_joint, which is then bitwise the overload above).
/// @throws std::invalid_argument if a law other than flat_joint gets no length per bond.
void restiffen_bonds(const std::vector<double>& radius, const std::vector<int>& phase,
                     const std::vector<BondMaterial>& materials, InterfaceRule rule,
                     const ContactLaw& law, const std::vector<double>& length,
                     std::vector<Bond>& bonds);

}  // namespace dem
