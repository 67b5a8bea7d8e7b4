// One DEM evaluation of a one-phase bonded sample: its local parameters and apparent moduli.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <string>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/network/bond_material.hpp"
#include "core/network/bond_network.hpp"
#include "core/statics/static_solver.hpp"

namespace dem::calibrate {

/// Local parameters of one evaluation: every sphere of the packing is of one bond material.
struct EvaluationPoint {
  BondMaterial material;  ///< E* [Pa], K* [-], radius factor lambda [-]
  /// Bonding gap as a fraction of the MEAN sphere radius (BondingOptions::gap_ratio) [-].
  double gap_ratio = BondingOptions{}.gap_ratio;
  InterfaceRule interface_rule = InterfaceRule::matrix;  ///< irrelevant for one phase, keyed
  LoadCases cases = LoadCases::normal;                   ///< normal: E and nu only; all: + G
};

/// Result of one evaluation, as homogenize() reports it and the run cache stores it.
struct Evaluation {
  EvaluationPoint point;
  /// Stiffness in Voigt order 11 22 33 23 13 12, engineering shear [Pa]; only the normal 3x3
  /// block for LoadCases::normal.
  Matrix6d C = Matrix6d::Zero();
  double E = 0.0;             ///< mean of the three uniaxial (lateral-stress-free) E_i [Pa]
  double nu = 0.0;            ///< mean of the six uniaxial nu_ij = -eps_lat / eps_ax [-]
  double G = 0.0;             ///< mean of the three simple-shear G_ij [Pa]; 0 for LoadCases::normal
  double coordination = 0.0;  ///< 2 loaded bonds / loaded spheres [-]
  std::size_t bonds = 0;      ///< bonds installed [-]
  std::size_t loaded_bonds = 0;  ///< bonds of the load-carrying network [-]
  int iterations = 0;            ///< conjugate-gradient iterations [-]
  bool is_converged = false;     ///< solver met its tolerance
  double estimated_error = 0.0;  ///< solver's estimate of the relative error of C [-]
  double seconds = 0.0;          ///< wall time of the computation when it was made [s]
  bool is_cache_hit = false;     ///< read from the run cache (not stored)
};

/// Version of the stored JSON form below; a cache entry of another version is recomputed.
constexpr int kEvaluationFormat = 1;

/// Compact JSON text of an evaluation (numbers round-trip exactly).
std::string evaluation_to_json(const Evaluation& evaluation);

/// Parses evaluation_to_json() text.
/// @throws InputError naming the key if a field is missing, unknown, not finite or out of range.
Evaluation evaluation_from_json(const std::string& text);

/// "normal" or "all".
std::string to_string(LoadCases cases);

}  // namespace dem::calibrate
