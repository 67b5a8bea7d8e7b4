// One calibrated phase: targets, the local parameters found, what they achieve, and provenance.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/network/bond_material.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"
#include "core/statics/static_solver.hpp"

namespace dem::calibrate {

/// The packing a phase was calibrated on.
struct PackingRecord {
  PackingSpec spec;          ///< generator input (for a packing file: the spec it records)
  std::string origin;        ///< "generated" (spec is the identity) or "file" / "memory"
  std::string file;          ///< packing file, for origin "file"
  std::string content_hash;  ///< FNV-1a 64 of the packing data, for origin "file" / "memory"
};

/// A row of a calibration table. Apparent values are the lab-test means of
/// dem::homogenize() (Homogenization::isotropic): E = mean of the three uniaxial E_i (tension
/// along i, lateral stresses zero), nu = mean of the six uniaxial nu_ij = -eps_j / eps_i in
/// those tests, G = mean of the three simple-shear G_ij.
struct PhaseCalibration {
  std::string name;
  double E_target = 0.0;   ///< [Pa]
  double nu_target = 0.0;  ///< [-]

  // Local (particle-scale) parameters found.
  BondMaterial material;                          ///< E* [Pa], K* [-], radius factor lambda [-]
  double gap_ratio = BondingOptions{}.gap_ratio;  ///< bonding gap / MEAN sphere radius [-]
  InterfaceRule interface_rule = InterfaceRule::matrix;
  /// The contact law: material.E_star and K_star are its modulus and k_n/k_s ratio
  /// (contact_law.hpp); gap_ratio is unused by laws other than flat_joint, which install by
  /// their own rule.
  ContactLaw law;

  // Achieved by the independent verification run (all six load cases) with those parameters.
  double E = 0.0, nu = 0.0, G = 0.0;  ///< [Pa], [-], [Pa]
  double E_error = 0.0;               ///< (E - E_target) / E_target [-]
  double nu_error = 0.0;              ///< nu - nu_target [-]
  double coordination = 0.0;          ///< 2 loaded bonds / loaded spheres [-]
  Matrix6d C = Matrix6d::Zero();  ///< verified stiffness, Voigt 11 22 33 23 13 12, eng. shear [Pa]
  bool is_converged = false;      ///< |nu_error| <= nu_tolerance and |E_error| <= E_tolerance
  double nu_tolerance = 1.0e-4;   ///< [-]
  double E_tolerance = 1.0e-4;    ///< relative [-]

  // How the gap was chosen and what could be reached.
  std::string gap_mode = "fixed";  ///< "fixed", "moved", "free" or "coordination"
  double gap_requested =
      BondingOptions{}.gap_ratio;       ///< the given gap (fixed, moved, free start) [-]
  double coordination_target = 0.0;     ///< for "coordination" [-]
  double modulus_ratio = 0.0;           ///< for "free": the E* / E_target imposed [-]
  /// K* bracket the reach below was measured over: the search's first bracket, widened to the
  /// box end the target lay beyond (batch: the surrogate's box) [-].
  double K_min = 1.0, K_max = 100.0;
  double gap_min = 0.05, gap_max = 1.0;  ///< gap range for "moved" and "free" [-]
  double reachable_nu_min = 0.0, reachable_nu_max = 0.0;  ///< nu at K_min, K_max, final gap [-]

  // Provenance.
  PackingRecord packing;
  double solver_tolerance =
      StaticSolverOptions{}.tolerance;  ///< StaticSolverOptions::tolerance of every run [-]
  int evaluations = 0;                  ///< DEM evaluations requested, verification included [-]
  int computed = 0;                     ///< of those, computed (cache misses) [-]
  int cache_hits = 0;                   ///< of those, read from the run cache [-]
  double wall_seconds = 0.0;            ///< wall time of the calibration, packing included [s]
  std::string code_version;             ///< DEM_VERSION of the program
  std::string date;                     ///< UTC, ISO 8601
};

}  // namespace dem::calibrate
