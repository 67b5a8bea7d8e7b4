// A scene: what to build (packing, bonds, materials) and what to compute, read from versioned JSON.
// SPDX-License-Identifier: MIT
#pragma once
#include <map>
#include <optional>
#include <string>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/explicit/options.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"
#include "core/rve/builder.hpp"
#include "core/statics/static_solver.hpp"

namespace dem {

/// A two-phase or porous RVE in the scene's packing (scene key "inclusions").
struct RveScene {
  InclusionSpec spec;
  std::string material;  ///< name of the inclusion material (solid inclusions; "" for pores)
  RveRules rules;        ///< bonding.interface_rule and bonding.pore_rule (defaults: RveRules)
};

/// Published values to print next to a result (scene key "reference"): a case of a
/// "dempc-reference" file.
struct SceneReference {
  std::string file;  ///< path resolved against the scene
  std::string name;  ///< case name in that file
};

/// A material whose local parameters come from a calibration table (material keys
/// "calibration": file, "phase": name, default the material's name).
struct CalibrationReference {
  std::string file;   ///< path resolved against the scene
  std::string phase;  ///< phase name in the table
};

/// Contents of a scene file (format "dempc-scene", version 1; keys documented in data/README.md).
struct Scene {
  std::string source;                   ///< file it was read from (for messages)
  std::optional<PackingSpec> generate;  ///< packing to generate, or
  std::string packing_file;             ///< a saved packing (path resolved against the scene)
  /// How to read packing_file: packing.format, packing.cell, packing.scale (foreign files).
  PackingReadOptions packing_read;
  BondingOptions bonding;
  /// bonding.gap_ratio is in the file; else the default, or the gap of the scene's calibration
  /// tables (see calibrate/scene_calibration.hpp).
  bool is_gap_ratio_given = false;
  std::map<std::string, BondMaterial> materials;  ///< by name
  std::string matrix;                             ///< name of the material of the single phase
  StaticSolverOptions solver;
  SolverType solver_type =
      SolverType::static_equilibrium;  ///< solver.type (see choose_solver_path)
  ExplicitOptions explicit_solver;     ///< the explicit path's solver keys (types explicit, auto)
  /// Continuum moduli a material was calibrated to (optional material keys "E" [Pa], "nu" [-]);
  /// the Hashin-Shtrikman bounds use them, or measure the phase on the packing when absent.
  std::map<std::string, IsotropicModuli> moduli;
  /// Materials to take from calibration tables (their entry in `materials` has E* = NaN until the
  /// apps resolve it with the calibrate layer).
  std::map<std::string, CalibrationReference> calibrations;
  std::optional<RveScene> rve;              ///< inclusions or pores, if any
  std::optional<SceneReference> reference;  ///< published values to compare with, if any
};

/// Reads and validates a scene. Unknown keys, missing keys and out-of-range values are
/// InputErrors naming the key, the value and the allowed range.
Scene load_scene(const std::string& path);
/// The same from JSON text; relative packing paths resolve against `base_dir`.
Scene parse_scene(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace dem
