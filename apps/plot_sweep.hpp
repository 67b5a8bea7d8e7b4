// Gnuplot scripts (and their data) for E and nu against the inclusion fraction: HS bounds, DEM
// PBC and FBC points, like the paper's Figs 11, 12, 16 and 17.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "core/rve/analysis.hpp"

namespace dem::app {

/// Writes `<dir>/<stem>.dat` (HS curves), `<dir>/<stem>_points.dat` (DEM points at all three
/// fraction definitions, FBC if run) and `<dir>/<stem>.gp`, then runs gnuplot on it when it is
/// installed, giving `<stem>_E.svg` and `<stem>_nu.svg`. Moduli in GPa on the plots.
/// @returns the SVG paths produced (empty if gnuplot is missing or failed: the script stays).
std::vector<std::string> write_sweep_plots(const std::string& dir, const std::string& stem,
                                           const std::string& title,
                                           const std::vector<RveResult>& results,
                                           const RvePhases& phases);

/// True if a `gnuplot` executable is on the PATH.
bool have_gnuplot();

}  // namespace dem::app
