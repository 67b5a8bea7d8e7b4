// Calibration tables: many calibrated phases, merged by name and looked up by later commands.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "calibrate/phase_calibration.hpp"

namespace dem::calibrate {

/// The phases of one table file, in the order they were first added.
struct CalibrationTable {
  std::vector<PhaseCalibration> phases;
  /// The file carried a checksum (false: an older table, accepted; every write adds one).
  bool has_checksum = true;
};

/// Adds `phase`, replacing a phase of the same name in place (the others are kept).
void merge_phase(CalibrationTable& table, PhaseCalibration phase);

/// The phase called `name`.
/// @throws InputError naming the phase and listing the names the table holds.
const PhaseCalibration& find_phase(const CalibrationTable& table, const std::string& name);

/// True if the table holds a phase called `name`.
bool has_phase(const CalibrationTable& table, const std::string& name);

}  // namespace dem::calibrate
