// JSON reports of homogenization results, and small output helpers shared by the subcommands.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "core/statics/homogenization.hpp"

namespace dem::app {

/// The result document of one run (format "dempc-result", version 1): stiffness.voigt [Pa],
/// lab tests, isotropic values and projections, network counts, solver report and timings.
nlohmann::json homogenization_report(const Homogenization& h);

/// A 6x6 matrix as nested arrays.
nlohmann::json matrix_json(const Matrix6d& C);

/// Writes `doc` to `path` atomically, or to stdout when path is empty or "-".
void emit_json(const nlohmann::json& doc, const std::string& path);

/// Peak resident memory of this process so far [bytes].
double peak_memory_bytes();

}  // namespace dem::app
