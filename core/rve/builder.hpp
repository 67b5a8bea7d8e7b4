// Two-phase and porous RVEs on a periodic packing: inclusion sites, phases, pores and fragments.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cell.hpp"
#include "core/network/bond_material.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"
#include "core/rve/inclusion_geometry.hpp"

namespace dem {

/// How a pore cuts the bond network.
enum class PoreRule {
  /// Spheres whose centre lies in a pore are removed with all their bonds (the paper's building
  /// procedure). Every bond that crosses the pore surface goes, so the pore acts about half a bond
  /// length too large all round: too soft by O(r / R_pore) ~ N^(-1/3).
  centre,
  /// A bond is removed when its contact point (mid-gap on the centre line) lies in a pore; a
  /// sphere goes only when it has no bond left. Unbiased to first order in the bond length.
  contact,
  /// A bond keeps the fraction s of its centre-to-centre segment that lies in the matrix: all four
  /// stiffnesses are scaled by s (a bond stands for the material along its segment); bonds with
  /// s = 0 are removed, and spheres left without bonds.
  segment,
  /// `segment` over the bond's cross-section: the bond is a bundle of parallel fibres (the disk of
  /// radius R_b), each keeps the fraction of its length that lies in the matrix; k_n, k_s scale by
  /// the matrix volume fraction of the bond's cylinder, bending and twisting by its second moment.
  fibre,
};

/// Every pore rule, in the order of the enum (to iterate, e.g. `--all-rules`).
inline constexpr PoreRule kAllPoreRules[] = {PoreRule::centre, PoreRule::contact, PoreRule::segment,
                                             PoreRule::fibre};

std::string to_string(PoreRule rule);
/// @throws InputError naming `field` for an unknown name.
PoreRule pore_rule_from_string(const std::string& name, const std::string& field);

/// Which phases a bond joins.
enum class BondClass : std::uint8_t {
  matrix = 0,     ///< both spheres in the matrix
  inclusion = 1,  ///< both spheres in an inclusion
  interface = 2,  ///< one sphere in each
};

/// An RVE's bond network and its bookkeeping. Spheres are those of the base packing (same
/// indices); removed spheres simply keep no bond, so one packing serves a whole sweep.
struct RveNetwork {
  Inclusions inclusions;
  InclusionSpec spec;
  /// Per sphere: 0 matrix, 1 inclusion; by centre, or by the larger part of the sphere's volume
  /// under InterfaceRule::majority.
  std::vector<int> phase;
  std::vector<char> removed;           ///< per sphere: 1 if removed (pore or fragment)
  std::vector<Bond> bonds;             ///< the installed bonds, stiffness per rule
  std::vector<BondClass> bond_class;   ///< per installed bond (by sphere centres)
  std::size_t base_bonds = 0;          ///< bonds of the full packing before any removal [-]
  std::size_t removed_bonds = 0;       ///< base bonds deleted by pores and fragments [-]
  std::size_t pore_spheres = 0;        ///< spheres removed by the pores [-]
  std::size_t fragment_clusters = 0;   ///< clusters cut loose by the pores and removed [-]
  std::size_t fragment_spheres = 0;    ///< spheres in them [-]
  double removed_sphere_volume = 0.0;  ///< volume of all removed spheres [m^3]
};

/// How an RVE's bonds get their stiffness.
/// The defaults are the most accurate rules measured against the continuum (FFT) tensors of the
/// FCC cells (50 % alumina, 30 % pores) at the geometric fraction; see data/reference/README.md.
struct RveRules {
  InterfaceRule interface = InterfaceRule::majority;  ///< solid inclusions
  PoreRule pore = PoreRule::fibre;                    ///< pores
};

/// Builds an RVE network on a packing from its base bonds (build_bonds on the one-phase packing:
/// only i, j and image are used). Phase by sphere centre (by majority volume under
/// InterfaceRule::majority). Solid inclusions: materials[0] is the
/// matrix, materials[1] the inclusion; bonds inside one phase take its flat-joint law, interface
/// bonds follow `rules.interface` (`split` uses the segment geometry). Pores: materials[0] only;
/// bonds and spheres are removed per `rules.pore`, then every cluster that no longer spans the
/// cell in three directions is removed and counted (spheres of the base packing that never had a
/// bond are rattlers, not fragments, and are not counted).
/// @throws InputError if a material is missing, or the pores leave no spanning network.
RveNetwork build_rve_network(const Packing& packing, const std::vector<Bond>& base_bonds,
                             const Inclusions& inclusions, const InclusionSpec& spec,
                             const std::vector<BondMaterial>& materials, const RveRules& rules);

}  // namespace dem
