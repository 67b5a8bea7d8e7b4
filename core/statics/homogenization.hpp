// One elastic homogenization run: bonds, topology, static equilibrium, lab tests, with timings.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/sample.hpp"
#include "core/network/topology.hpp"
#include "core/packing/packing.hpp"
#include "core/statics/static_solver.hpp"

namespace dem {

/// Everything a run reports. Stresses tension positive, C in Voigt order with engineering shear.
struct Homogenization {
  StaticSolution solution;
  LabTests tests;                      ///< uniaxial (lateral stress free) and simple-shear tests
  IsotropicModuli isotropic;           ///< lab-test averages (paper's E, nu, G)
  IsotropicModuli voigt, reuss, hill;  ///< isotropic projections of C (full C only)
  Matrix6d cubic = Matrix6d::Zero();   ///< paper Eq. 3 from the lab averages
  Matrix6d orthotropic = Matrix6d::Zero();  ///< paper Eq. 4 from the nine lab values
  double zener = 0.0, anisotropy_index = 0.0, isotropy_distance = 0.0;
  std::size_t bonds = 0;         ///< bonds installed [-]
  std::size_t loaded_bonds = 0;  ///< bonds in the load-carrying network [-]
  double coordination = 0.0;     ///< 2 * loaded bonds / loaded spheres [-]
  NetworkTopology topology;
  double seconds_bonding = 0.0, seconds_setup = 0.0, seconds_solve = 0.0;  ///< wall [s]
};

/// Installs the bonds of `sample`, solves the static equilibrium under the requested load cases
/// and derives the lab tests. With LoadCases::normal only E and nu are set (no G, projections).
/// @throws InputError for bad materials or a gap that bonds nothing; NumericalError for a network
/// that does not span the cell.
Homogenization homogenize(const Sample& sample, const StaticSolverOptions& solver);

/// The same for a bond network the caller installed (an RVE whose interface rule needs the
/// inclusion geometry); sample.bonding is not used. To solve one network with several sets of
/// stiffnesses, keep a StaticNetwork (core/statics/static_network.hpp) and restiffen it.
Homogenization homogenize(const Sample& sample, const std::vector<Bond>& bonds,
                          const StaticSolverOptions& solver);

/// Fills the lab tests, isotropic values, projections and anisotropy measures of `h` from
/// h.solution.C and its case count (what homogenize() derives after the solve).
void derive_properties(Homogenization& h);

}  // namespace dem
