// The bonded-particle network: which spheres are bonded and the flat-joint stiffness of each bond.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/network/bond_material.hpp"
#include "core/network/contact_law.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/packing/packing.hpp"

namespace dem {

/// Elastic flat-joint bond between sphere i and image `image` of sphere j. With R_b the interface
/// radius, A = pi R_b^2, I = pi R_b^4 / 4, J = 2 I and k_n, k_s the stiffnesses per area [Pa/m]:
/// normal force k_n A du_n, shear force k_s A du_s, bending moment k_n I dtheta_b,
/// twisting moment k_s J dtheta_t.
struct Bond {
  std::uint32_t i = 0, j = 0;
  Eigen::Vector3i image = Eigen::Vector3i::Zero();  ///< image shift of j [-]
  double normal = 0.0;                              ///< k_n A [N/m]
  double shear = 0.0;                               ///< k_s A [N/m]
  double bending = 0.0;                             ///< k_n I [N m]
  double twisting = 0.0;                            ///< k_s J [N m]
};

/// How bonds are installed and given their stiffness.
struct BondingOptions {
  /// A bond joins two spheres whose surface gap is <= gap_ratio * (mean sphere radius) [-].
  /// The paper's Table 3 uses the mean radius (0.4 of it); this is not the diameter.
  double gap_ratio = 0.4;
  /// How errors name the gap ratio: the scene key or command-line option the value came from.
  std::string gap_ratio_name = "gap ratio";
  /// For samples built with several phases directly; a scene's RVE keeps its rule in RveRules.
  InterfaceRule interface_rule = InterfaceRule::matrix;
  /// The contact law: its stiffness formulas and, for laws other than flat_joint, its own
  /// installation rule in place of gap_ratio (contact_law.hpp).
  ContactLaw law;
};

/// Flat-joint stiffness of a bond between radii r1 (material m1) and r2 (material m2) [m].
/// Each half-bond of length r_k has k_n,k = E*_k / r_k and k_s,k = k_n,k / K*_k per area, and the
/// halves act in series: 1/k_n = r1/E*_1 + r2/E*_2. For one material this is the flat-joint law
/// k_n = E*/(r1 + r2), k_s = k_n/K*. R_b = min(lambda_1, lambda_2) * min(r1, r2).
Bond flat_joint_bond(double r1, const BondMaterial& m1, double r2, const BondMaterial& m2);

/// Flat-joint stiffnesses from per-area moduli k_n, k_s [Pa/m] and the interface radius R_b [m]:
/// A = pi R_b^2, I = pi R_b^4 / 4, J = 2 I. Sphere indices and image are left zero.
Bond bond_from_moduli(double normal_per_area, double shear_per_area, double interface_radius);

/// Bonds of a packing: one for each neighbour pair with surface gap <= gap_ratio * mean radius
/// (flat_joint), or each pair the law's installation rule bonds (is_bonded, contact_law.hpp).
/// Sphere p belongs to phase `phase[p]` (0 = matrix) and phase k uses `materials[k]`; an
/// interface bond takes its stiffness per `options.interface_rule` (for `matrix`, the material of
/// the lower phase index).
/// @throws InputError for a negative or non-finite gap ratio, a phase without material, a
/// network with no bond at all ("<gap_ratio_name> = ... bonds nothing"), or the `split` rule on
/// more than one phase (it needs the inclusion geometry: build_rve_network in core/rve/builder.hpp
/// installs it).
std::vector<Bond> build_bonds(const Packing& packing, const std::vector<int>& phase,
                              const std::vector<BondMaterial>& materials,
                              const BondingOptions& options);

/// The surface gap build_bonds searches neighbour pairs within [m]: gap_ratio * mean radius for
/// flat_joint, the law's own search range otherwise (search_gap, contact_law.hpp).
/// @throws InputError for a negative or non-finite gap ratio or an invalid law.
double bond_search_gap(const Packing& packing, const BondingOptions& options);

/// build_bonds on neighbour pairs found once for a wider gap (find_neighbour_pairs at a search
/// gap >= bond_search_gap(packing, options)): pairs beyond the search gap are skipped. A pair's
/// gap does not depend on the search range, so the bonds are bitwise those of build_bonds; one
/// search then serves every smaller gap (a surrogate's design points).
/// @throws the errors of build_bonds.
std::vector<Bond> build_bonds(const Packing& packing, const std::vector<int>& phase,
                              const std::vector<BondMaterial>& materials,
                              const BondingOptions& options,
                              const std::vector<NeighbourPair>& wider_pairs);

/// The gaps build_bonds works with: the neighbour search range (bond_search_gap) and the
/// installation gap gap_ratio * mean radius [m]. Both depend on the whole packing (its mean and
/// extreme radii), so a part of it (a rank's spheres and their ghosts) takes them from the whole.
struct BondGaps {
  double search = 0.0;
  double max_gap = 0.0;
};

/// @throws the errors of bond_search_gap.
BondGaps bond_gaps(const Packing& packing, const BondingOptions& options);

/// The bonds build_bonds installs among the spheres of `part` (a subset of a packing, in the same
/// cell) from its neighbour pairs, with the gaps of the whole packing: bitwise the bonds of the
/// whole packing between these spheres. A part without bonds is no error.
/// @throws the errors of build_bonds other than "bonds nothing".
std::vector<Bond> build_bonds_of_part(const Packing& part, const std::vector<int>& phase,
                                      const std::vector<BondMaterial>& materials,
                                      const BondingOptions& options, const BondGaps& gaps,
                                      const std::vector<NeighbourPair>& pairs);

/// The InputError build_bonds throws for a network without bonds ("... bonds nothing").
InputError no_bonds_error(const BondingOptions& options, double max_gap);

/// Mean radius of the packing's spheres [m].
double mean_radius(const Packing& packing);

}  // namespace dem
