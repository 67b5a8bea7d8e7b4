// Reports of RVE results (JSON, CSV, console tables) and the shared set-up of RVE scenes, used by
// `dempc homogenize` and `dempc sweep`.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "core/rve/analysis.hpp"
#include "core/io/scene.hpp"

namespace dem::app {

/// A scene's packing with its one-phase bonds, and the phases of its RVE.
struct RveSetup {
  Packing packing;
  std::vector<Bond> base_bonds;
  RvePhases phases;
  RveOptions options;
  InclusionSpec spec;
  std::string phase_source;  ///< "scene" when the moduli were given, else "measured on packing"
};

/// Loads or generates the packing, installs its bonds once and sets up the phases (continuum
/// moduli from the scene, or measured on the packing).
/// @throws InputError if the scene has no "inclusions" key.
RveSetup rve_setup(const Scene& scene);

/// Replaces the scene's table-calibrated materials ("calibration": FILE) by the phases of those
/// tables (local parameters and target E, nu). @throws InputError for a missing table or phase,
/// or a table calibrated with another gap ratio than the scene's.
void resolve_calibrated_materials(Scene& scene);

/// The phases and options of `scene` on an existing set-up's packing (a sweep's next series).
void rve_phases_from_scene(const Scene& scene, RveSetup& setup);

/// JSON document of one RVE result (format "dempc-rve-result", version 1).
nlohmann::json rve_result_json(const RveResult& r, const RvePhases& phases);

/// CSV header and row: fraction definitions, E, nu, G, C11/C12/C44 (cubic means), HS bounds at the
/// geometric fraction, deviations, FBC values [SI].
std::string rve_csv_header();
std::string rve_csv_row(const std::string& series, const RveResult& r);

/// Prints one RVE: C [GPa], fractions, E/nu against HS at each definition.
void print_rve(const RveResult& r, const RvePhases& phases, std::ostream& os);

/// Prints the cubic C11, C12, C44 of the result next to HS- (or HS+) at the geometric fraction and
/// the published tensors of a reference case ("dempc-reference" file), with relative differences.
void print_reference_comparison(const RveResult& r, const SceneReference* reference,
                                std::ostream& os);

}  // namespace dem::app
