// JSON report and console summary of an explicit homogenization run.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "core/explicit/lab_test.hpp"

namespace dem::app {

/// The result document of an explicit run (format "dempc-result", version 1, as the static one):
/// lab tests, isotropic values, the cubic (Eq. 3) and orthotropic (Eq. 4) tensors, C when the
/// strain paths ran, and under "solver" the path ("explicit"), why, the time step and damping,
/// density scaling and every test with its steps, stop reason and final state.
nlohmann::json explicit_report(const ExplicitHomogenization& h, const ExplicitOptions& options,
                               const std::string& why);

/// A few lines for the console.
void print_explicit_summary(const ExplicitHomogenization& h, std::ostream& os);

}  // namespace dem::app
