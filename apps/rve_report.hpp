// Reports of RVE results (JSON, CSV, console tables), used by `dempc homogenize` and `dempc sweep`.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "core/io/scene.hpp"
#include "core/rve/analysis.hpp"

namespace dem::app {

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
