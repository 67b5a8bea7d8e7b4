// Calibrating a list of phases and writing the table.
// SPDX-License-Identifier: MIT
#include "calibrate/calibration_run.hpp"

#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"

namespace dem::calibrate {

bool CalibrationRun::is_complete() const {
  if (!failures.empty()) return false;
  for (const PhaseCalibration& p : phases)
    if (!p.is_converged) return false;
  return true;
}

CalibrationRun calibrate_phases(const std::vector<PhaseTarget>& phases,
                                const CalibrationOptions& base, Evaluator& evaluator,
                                const std::string& table_path, const Progress& progress) {
  CalibrationRun run;
  std::vector<PhaseCalibration> to_write;
  for (const PhaseTarget& phase : phases) {
    try {
      run.phases.push_back(
          calibrate_phase(phase.target, options_for(phase, base), evaluator, progress));
      if (run.phases.back().is_converged) to_write.push_back(run.phases.back());
    } catch (const InputError& e) {
      run.failures.push_back({phase.target.name, e.what()});
    }
  }
  if (!table_path.empty() && !to_write.empty()) {
    merge_into_table_file(table_path, to_write);
    run.is_table_written = true;
  }
  return run;
}

}  // namespace dem::calibrate
