// Scene materials given as "calibration": FILE, resolved from their calibration tables.
// SPDX-License-Identifier: MIT
#pragma once
#include <functional>
#include <string>

#include "core/io/scene.hpp"

namespace dem::calibrate {

/// Receives one human-readable line (no trailing newline) per resolved material.
using NoteFn = std::function<void(const std::string&)>;

/// Replaces the scene's table-calibrated materials by the phases of those tables (local parameters
/// and target E, nu). The gap is the tables' (their phases must agree on it) unless the scene sets
/// bonding.gap_ratio itself: that value then wins and `note` says which phases it departs from.
/// @throws InputError for a missing table or phase, or tables calibrated at different gaps
/// without a bonding.gap_ratio in the scene.
void resolve_calibrated_materials(Scene& scene, const NoteFn& note);

}  // namespace dem::calibrate
