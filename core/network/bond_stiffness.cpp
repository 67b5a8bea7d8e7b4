// New flat-joint stiffnesses for an existing bond list.
// SPDX-License-Identifier: MIT
#include "core/network/bond_stiffness.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace dem {

void restiffen_bonds(const std::vector<double>& radius, const std::vector<int>& phase,
                     const std::vector<BondMaterial>& materials, InterfaceRule rule,
                     std::vector<Bond>& bonds) {
  restiffen_bonds(radius, phase, materials, rule, ContactLaw{}, {}, bonds);
}

void restiffen_bonds(const std::vector<double>& radius, const std::vector<int>& phase,
                     const std::vector<BondMaterial>& materials, InterfaceRule rule,
                     const ContactLaw& law, const std::vector<double>& length,
                     std::vector<Bond>& bonds) {
  const bool is_flat_joint = law.name == ContactLawName::flat_joint;
  if (!is_flat_joint && length.size() != bonds.size()) {
    throw std::invalid_argument("restiffen_bonds: the contact law needs one length per bond");
  }
  if (phase.size() != radius.size()) {
    throw std::invalid_argument("restiffen_bonds: one phase per sphere is required");
  }
  for (std::size_t p = 0; p < phase.size(); ++p) {
    if (phase[p] < 0 || static_cast<std::size_t>(phase[p]) >= materials.size()) {
      throw InputError(
          "phase " + std::to_string(phase[p]) + " of sphere " + std::to_string(p) +
          " has no bond material (materials defined: " + std::to_string(materials.size()) + ")");
    }
  }
  if (needs_geometry(rule) && std::any_of(phase.begin(), phase.end(), [](int k) { return k; })) {
    throw InputError("bonding.interface_rule \"" + to_string(rule) +
                     "\" needs the inclusion geometry: give the scene \"inclusions\" (an RVE, "
                     "whose builder installs the rule) or use \"matrix\" or \"series\"");
  }
  const std::size_t spheres = phase.size();
  if (std::any_of(bonds.begin(), bonds.end(),
                  [&](const Bond& b) { return b.i >= spheres || b.j >= spheres; })) {
    throw std::invalid_argument("restiffen_bonds: a bond names a sphere beyond the packing");
  }
  const bool as_matrix = rule == InterfaceRule::matrix;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(bonds.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    Bond& b = bonds[k];
    const int pi = phase[b.i], pj = phase[b.j];
    const BondMaterial& mi = materials[as_matrix ? std::min(pi, pj) : pi];
    const BondMaterial& mj = materials[as_matrix ? std::min(pi, pj) : pj];
    const Bond stiff = is_flat_joint ? flat_joint_bond(radius[b.i], mi, radius[b.j], mj)
                                     : law_bond(law, radius[b.i], mi, radius[b.j], mj, length[k]);
    b.normal = stiff.normal;
    b.shear = stiff.shear;
    b.bending = stiff.bending;
    b.twisting = stiff.twisting;
  }
}

}  // namespace dem
