// One RVE from end to end: network, periodic stiffness, fractions, Hashin-Shtrikman comparison at
// each fraction definition and, optionally, the free-boundary tests.
// SPDX-License-Identifier: MIT
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/elasticity/hashin_shtrikman.hpp"
#include "core/rve/builder.hpp"
#include "core/rve/fractions.hpp"
#include "core/rve/kept_network.hpp"
#include "core/rve/free_boundary.hpp"
#include "core/statics/homogenization.hpp"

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
  Homogenization periodic;  ///< PBC: full C, lab tests, projections
  std::optional<FreeBoundaryResult> free_boundary;
  /// The reference bound of the paper: HS- for stiff inclusions, HS+ for pores.
  bool reference_is_upper = false;
  /// Per definition, in FractionDefinition order (geometric, sphere_volume, bond_count).
  std::array<FractionComparison, 3> comparisons;
  // Network bookkeeping.
  std::size_t interface_bonds = 0, inclusion_bonds = 0, matrix_bonds = 0;
  std::size_t removed_bonds = 0, pore_spheres = 0, fragment_clusters = 0, fragment_spheres = 0;
  double seconds = 0.0;  ///< wall time of the whole analysis [s]
  /// Realisations averaged (analyse_rve_realisations); 1 for a single cell.
  std::size_t realisations = 1;
  /// Standard error of the mean of each entry of C over the realisations; 0 for one [Pa].
  Matrix6d C_standard_error = Matrix6d::Zero();
  /// The same for the cubic means C11, C12, C44 [Pa].
  Eigen::Vector3d cubic_standard_error = Eigen::Vector3d::Zero();
};

/// Builds the RVE on `packing` from its one-phase `base_bonds` (one network serves a sweep),
/// solves it and compares. `network`, if given, receives the RVE network (for VTK output).
/// `kept`, if given, solves on the kept network of the previous RVE when its bonds fit (see
/// KeptRveNetwork; results are bitwise the same).
/// @throws InputError / NumericalError from the builder and the solvers.
RveResult analyse_rve(const Packing& packing, const std::vector<Bond>& base_bonds,
                      const InclusionSpec& spec, const RvePhases& phases, const RveOptions& options,
                      RveNetwork* network = nullptr, KeptRveNetwork* kept = nullptr);

/// The k-th realisation of an RVE in the same packing (k = 0: the spec itself). Lattice layouts
/// shift the lattice to frac(offset + k alpha), alpha = (1/g, 1/g^2, 1/g^3) with g^4 = g + 1 (the
/// R3 low-discrepancy sequence, Roberts 2018), so the shifts cover the cell evenly; random
/// layouts take seed + k.
InclusionSpec realisation(const InclusionSpec& spec, std::size_t k);

/// The RVE averaged over `count` realisations in one packing (ensemble averaging: the
/// cell-to-cell scatter of a finite RVE falls as 1/sqrt(count)). C, the three fractions and the
/// free-boundary tests are the means; everything derived from them (lab tests, projections, HS
/// comparisons) is recomputed from the means; network counts (and `network`, if given, and the
/// free cube's sphere, bond and iteration counts) are those of realisation 0; the free cube's
/// `converged` holds only if every realisation converged, its residual is the worst; `seconds`
/// is the total. The standard errors are those of the mean.
/// @throws InputError if count is not in [1, 1000]; the errors of analyse_rve.
RveResult analyse_rve_realisations(const Packing& packing, const std::vector<Bond>& base_bonds,
                                   const InclusionSpec& spec, const RvePhases& phases,
                                   const RveOptions& options, std::size_t count,
                                   RveNetwork* network = nullptr, KeptRveNetwork* kept = nullptr);

/// Fills r.reference_is_upper and r.comparisons (HS bounds and Eq. 5-6 deviations at each
/// fraction definition) from r.fractions, r.periodic and r.free_boundary.
void compare_with_bounds(const RvePhases& phases, RveResult& r);

/// Continuum moduli of a one-phase material on this packing: lab-test E and nu of the
/// homogeneous network (normal load cases only), for phases whose target moduli are not given.
/// `solver` is the user's (its tolerance and iteration limit); its load cases are not used.
IsotropicModuli measured_phase_moduli(const Packing& packing, const std::vector<Bond>& base_bonds,
                                      const BondMaterial& material,
                                      const StaticSolverOptions& solver);

}  // namespace dem
