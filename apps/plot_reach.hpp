// The reachability map of a phase surrogate: nu over (K*, gap) with nu and Z contours.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "calibrate/phase_surrogate.hpp"

namespace dem::app {

/// Writes `<stem>.dat` (the surrogate's nu, Z and E/E* on a 97 x 77 grid over its box, log-
/// spaced in K*), `<stem>.gp` and, through gnuplot, `svg_path` (stem = svg_path without
/// ".svg"): nu as colour over log10 K* and the gap ratio (of the mean radius), nu contours every
/// 0.05 (solid, labelled) and coordination contours every 1 (dashed).
/// @throws InputError if svg_path does not end in ".svg", or gnuplot is missing or fails (the
/// data and script are then left for the user to run).
void write_reach_plot(const calibrate::PhaseSurrogate& surrogate, const std::string& svg_path);

}  // namespace dem::app
