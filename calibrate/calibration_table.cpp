// Merging and lookup of calibrated phases.
// SPDX-License-Identifier: MIT
#include "calibrate/calibration_table.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace dem::calibrate {

void merge_phase(CalibrationTable& table, PhaseCalibration phase) {
  for (PhaseCalibration& p : table.phases) {
    if (p.name == phase.name) {
      p = std::move(phase);
      return;
    }
  }
  table.phases.push_back(std::move(phase));
}

bool has_phase(const CalibrationTable& table, const std::string& name) {
  return std::any_of(table.phases.begin(), table.phases.end(),
                     [&](const PhaseCalibration& p) { return p.name == name; });
}

const PhaseCalibration& find_phase(const CalibrationTable& table, const std::string& name) {
  for (const PhaseCalibration& p : table.phases)
    if (p.name == name) return p;
  std::string names;
  for (const PhaseCalibration& p : table.phases)
    names += (names.empty() ? "\"" : ", \"") + p.name + "\"";
  throw InputError("calibration table has no phase \"" + name +
                   "\" (it holds: " + (names.empty() ? std::string("none") : names) + ")");
}

}  // namespace dem::calibrate
