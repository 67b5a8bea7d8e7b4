// One RVE from end to end: network, periodic stiffness, fractions, Hashin-Shtrikman comparison at
// each fraction definition and, optionally, the free-boundary tests.
// SPDX-License-Identifier: MIT
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/free_boundary.hpp"
#include "core/hashin_shtrikman.hpp"
#include "core/homogenisation.hpp"
#include "core/phase_fractions.hpp"
#include "core/rve_builder.hpp"

namespace dem {

/// The two phases: local (bond) parameters and the continuum moduli they were calibrated to.
struct RvePhases {
  std::string matrix_name = "matrix", inclusion_name = "inclusion";
  BondMaterial matrix, inclusion;    ///< inclusion unused for pores
  IsotropicModuli matrix_moduli;     ///< [Pa]: the HS bounds' phase moduli
  IsotropicModuli inclusion_moduli;  ///< [Pa]; all 0 for pores
};

struct RveOptions {
  RveRules rules;
  StaticSolverOptions solver;
  bool free_boundary = false;  ///< also run the free-cube tension tests
  FreeBoundaryOptions free_boundary_options;
};

/// The HS bounds and the deviations of paper Eq. 5-6 at one fraction definition.
struct FractionComparison {
  double fraction = 0.0;          ///< [-]
  HashinShtrikmanBounds bounds;   ///< [Pa], [-]
  double E_deviation = 0.0;       ///< |E - E_ref| / E_ref of the periodic result [-]
  double nu_deviation = 0.0;      ///< [-]
  double E_deviation_fbc = 0.0;   ///< the same for the free-boundary result (if run) [-]
  double nu_deviation_fbc = 0.0;  ///< [-]
  /// The same for E and nu of the Hill isotropic projection of C instead of the lab tests: for a
  /// cubic cell with Zener ratio A != 1 the lab-test E (along the cube axes) and uniaxial nu are
  /// not the isotropic values the HS bounds describe (full C only, else 0) [-].
  double E_deviation_hill = 0.0;
  double nu_deviation_hill = 0.0;
};

/// Everything reported for one RVE.
struct RveResult {
  InclusionSpec spec;
  RveRules rules;
  double inclusion_radius = 0.0;  ///< [m]
  PhaseFractions fractions;
  Homogenisation periodic;  ///< PBC: full C, lab tests, projections
  std::optional<FreeBoundaryResult> free_boundary;
  /// The reference bound of the paper: HS- for stiff inclusions, HS+ for pores.
  bool reference_is_upper = false;
  /// Per definition, in FractionDefinition order (geometric, sphere_volume, bond_count).
  std::array<FractionComparison, 3> comparisons;
  // Network bookkeeping.
  std::size_t interface_bonds = 0, inclusion_bonds = 0, matrix_bonds = 0;
  std::size_t removed_bonds = 0, pore_spheres = 0, fragment_clusters = 0, fragment_spheres = 0;
  double seconds = 0.0;  ///< wall time of the whole analysis [s]
};

/// Builds the RVE on `packing` from its one-phase `base_bonds` (one network serves a sweep),
/// solves it and compares. `network`, if given, receives the RVE network (for VTK output).
/// @throws InputError / NumericalError from the builder and the solvers.
RveResult analyse_rve(const Packing& packing, const std::vector<Bond>& base_bonds,
                      const InclusionSpec& spec, const RvePhases& phases, const RveOptions& options,
                      RveNetwork* network = nullptr);

/// Continuum moduli of a one-phase material on this packing: lab-test E and nu of the
/// homogeneous network (normal load cases only), for phases whose target moduli are not given.
IsotropicModuli measured_phase_moduli(const Packing& packing, const std::vector<Bond>& base_bonds,
                                      const BondMaterial& material);

}  // namespace dem
