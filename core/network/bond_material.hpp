// Local (particle-scale) parameters of the elastic flat-joint bond and how two phases combine.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace dem {

/// Local parameters of one bond material (the elastic part of PFC's flat-joint model).
struct BondMaterial {
  double E_star = 1.0e9;       ///< local modulus E* [Pa]: normal stiffness per area k_n = E*/L
  double K_star = 2.5;         ///< stiffness ratio K* = k_n / k_s [-]
  double radius_factor = 1.0;  ///< lambda: interface radius R_b = lambda * min(R_1, R_2) [-]
};

/// Lever arms of a bond's contact point from the two centres [m]; a_i + a_j = centre distance.
struct ContactLevers {
  double i = 0.0, j = 0.0;
};

/// Where a bond's shear force acts (and so its lever arms), which a contact law decides.
enum class ContactPoint {
  /// Mid-gap: a_i = r_i + g/2, a_j = r_j + g/2, g = length - r_i - r_j the surface gap (flat
  /// joint; Yade's ScGeom6D contact point).
  mid_gap,
  /// Bond midpoint: a_i = a_j = length / 2, whatever the radii (LAMMPS bond_style bpm/rotational).
  bond_midpoint,
};

/// The contact levers of a bond of centre distance `length` between radii r_i and r_j [m].
inline ContactLevers contact_levers(double length, double r_i, double r_j,
                                    ContactPoint point = ContactPoint::mid_gap) {
  if (point == ContactPoint::bond_midpoint) return {0.5 * length, 0.5 * length};
  const double half_gap = 0.5 * (length - r_i - r_j);
  return {r_i + half_gap, r_j + half_gap};
}

/// How a bond between spheres of two different phases gets its stiffness.
enum class InterfaceRule {
  matrix,  ///< the paper's rule: an interface bond is a bond of the lower phase index (the matrix)
  series,  ///< two half-bonds in series: 1/k = R_1/(E*_1) + R_2/(E*_2) per unit area (likewise k_s)
  /// The bond is cut where its centre-to-centre segment crosses an inclusion surface and the parts
  /// act in series, each with the compliance of the phase it lies in per unit length:
  /// 1/k = (R_1 + R_2) (s_m / E*_m + s_i / E*_i), s the fractions of the segment in each phase.
  /// Needs the inclusion geometry: only the RVE builder (core/rve/builder.hpp) installs it.
  split,
  /// `series` with each sphere in the phase that holds the larger part of its own volume (the
  /// exact lens volume of the sphere inside the inclusions) instead of the phase at its centre:
  /// a sphere is a grain of one material, the one it mostly consists of. Against the centre rule
  /// this moves the grain boundary by the curvature of the inclusion surface (a sphere centred on
  /// a convex surface lies less than half inside). Needs the inclusion geometry.
  majority,
};

/// Every interface rule, in the order of the enum (to iterate, e.g. `--all-rules`).
inline constexpr InterfaceRule kAllInterfaceRules[] = {
    InterfaceRule::matrix, InterfaceRule::series, InterfaceRule::split, InterfaceRule::majority};

/// True for the rules that need the inclusion geometry (`split`, `majority`).
bool needs_geometry(InterfaceRule rule);

/// Name used in scene files and results ("matrix", "series", "split", "majority").
std::string to_string(InterfaceRule rule);
/// @throws InputError naming `field` for an unknown name.
InterfaceRule interface_rule_from_string(const std::string& name, const std::string& field);

/// @throws InputError naming `field` (e.g. "materials.glass") when a parameter is out of range:
/// E* > 0 and finite, K* > 0 and finite, lambda in (0, 1].
void validate(const BondMaterial& material, const std::string& field);

}  // namespace dem
