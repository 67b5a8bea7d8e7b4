// Contact laws as a choice: how a law's own parameters become per-bond stiffnesses and which
// pairs it bonds. The solvers see only the Bond list, so every law runs on the same engines.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "core/network/bond_material.hpp"

namespace dem {

struct Bond;
struct Packing;

/// The laws dempc models (README "Contact laws").
enum class ContactLawName {
  flat_joint,             ///< PFC flat joint, elastic part: dempc's own law (bond_network.hpp)
  yade_cohfrict,          ///< Yade CohFrictMat + Ip2_CohFrictMat_CohFrictMat_CohFrictPhys
  lammps_bpm_rotational,  ///< LAMMPS bond_style bpm/rotational
};

/// The law of a sample and its parameters common to all phases. Per phase, BondMaterial carries
/// the law's modulus and its stiffness ratio k_n / k_s, whatever the law calls them:
///   flat_joint:            E_star = E* [Pa],     K_star = K* [-]
///   yade_cohfrict:         E_star = young [Pa],  K_star = 1 / poisson (Yade's poisson is ks/kn)
///   lammps_bpm_rotational: E_star = Kr [N/m] (normalize: [N]), K_star = Kr / Ks [-]
/// so the calibrator's K* search and its closed-form modulus serve every law.
struct ContactLaw {
  ContactLawName name = ContactLawName::flat_joint;
  // yade_cohfrict (defaults: Yade 2023.02a's CohFrictMat and Ig2_Sphere_Sphere_ScGeom6D)
  double alpha_kr = 2.0;   ///< alphaKr: kr = alphaKr ks Ra Rb [-]
  double alpha_ktw = 2.0;  ///< alphaKtw: ktw = alphaKtw ks Ra Rb [-]
  /// interactionDetectionFactor f: a bond where centre distance <= f (Ra + Rb) [-].
  double interaction_detection_factor = 1.0;
  /// ScGeom6D's avoidGranularRatcheting: true (Yade's default) runs Yade's non-symmetric
  /// kinematics (core/statics/ratcheting_solver.hpp), false the symmetric mid-gap one.
  /// Default false: what dempc modelled before (scenes that omit the key keep their meaning).
  bool avoid_granular_ratcheting = false;
  // lammps_bpm_rotational
  double Kb_per_Kr = 0.0;  ///< Kb / Kr [m^2] ([m] with normalize): bending stiffness Kb [N m/rad]
  double Kt_per_Ks = 0.0;  ///< Kt / Ks [m^2] ([m] with normalize): twisting stiffness Kt [N m/rad]
  bool normalize = false;  ///< bond_style ... normalize yes: forces Kr (r - r0)/r0, Ks .../r0
  double r_min = 0.0;      ///< create_bonds many ... rmin: bond where rmin <= distance [m]
  double r_max = 0.0;      ///< ... and distance <= rmax [m]
};

/// "flat_joint", "yade_cohfrict", "lammps_bpm_rotational".
std::string to_string(ContactLawName name);
/// @throws InputError naming `field` and the allowed names.
ContactLawName contact_law_name_from_string(const std::string& name, const std::string& field);

/// @throws InputError naming `field` (e.g. "law.alphaKr") and the allowed range: alphas >= 0,
/// f >= 1, Kb/Kr and Kt/Ks >= 0, 0 <= rmin < rmax.
void validate(const ContactLaw& law, const std::string& field);

/// Compact text of every parameter (exact numbers), for run-cache keys.
std::string key_text(const ContactLaw& law);

/// Stiffness of a bond between radii r1, r2 [m] of materials m1, m2 at centre distance
/// `length` [m] under `law` (sphere indices and image left zero). flat_joint: flat_joint_bond.
/// yade_cohfrict (Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, checked on Yade 2023.02a):
///   kn = 2 Ea Ra Eb Rb / (Ea Ra + Eb Rb), ks = 2 Ea Ra va Eb Rb vb / (Ea Ra va + Eb Rb vb)
///   (v = poisson; ks = poisson kn for one material), kr = alphaKr ks Ra Rb,
///   ktw = alphaKtw ks Ra Rb.
/// lammps_bpm_rotational: normal Kr, shear Ks (normalize: Kr / r0, Ks / r0, r0 = length),
///   bending Kb = Kb_per_Kr Kr, twisting Kt = Kt_per_Ks Ks (not normalised, as LAMMPS); two
///   materials act in series (LAMMPS has one bond type per pair: dempc's own choice).
Bond law_bond(const ContactLaw& law, double r1, const BondMaterial& m1, double r2,
              const BondMaterial& m2, double length);

/// Where the law's shear force acts, linearised about the unloaded bond (README "Contact laws").
/// flat_joint, yade_cohfrict: mid-gap. lammps_bpm_rotational: the bond midpoint, as in LAMMPS'
/// BondBPMRotational::elastic_forces: the shear force Ks r gamma of the bond's rotation against
/// particle 2's frame plus 0.5 Ks r theta of the relative bending rotation, with torques
/// 0.5 r x F_s on both particles, i.e. du_s = (u_1 - u_2)_s + (r/2) x (theta_1 + theta_2).
ContactPoint contact_point(const ContactLaw& law);

/// LAMMPS' `bond_coeff` stiffnesses of one lammps_bpm_rotational phase: Kr = E_star,
/// Ks = Kr / K_star [N/m, normalize: N], Kt = Kt_per_Ks Ks, Kb = Kb_per_Kr Kr [N m/rad].
struct LammpsBondCoeff {
  double Kr = 0.0, Ks = 0.0, Kt = 0.0, Kb = 0.0;
};
LammpsBondCoeff lammps_bond_coeff(const ContactLaw& law, const BondMaterial& material);

/// The law's installation rule on one neighbour pair of radii r1, r2 at centre distance
/// `length` [m]; flat_joint: surface gap <= `flat_joint_max_gap` [m].
bool is_bonded(const ContactLaw& law, double r1, double r2, double length,
               double flat_joint_max_gap);

/// Largest surface gap the law may bond on spheres of radii in [r_small, r_large] [m]: the
/// neighbour search radius before is_bonded() filters.
double search_gap(const ContactLaw& law, double r_small, double r_large,
                  double flat_joint_max_gap);

/// Centre distance of each bond (its image applied) [m].
std::vector<double> bond_lengths(const Packing& packing, const std::vector<Bond>& bonds);

}  // namespace dem
