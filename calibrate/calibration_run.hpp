// Several phases calibrated in one go on one packing, the converged ones merged into a table.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "calibrate/calibrator.hpp"
#include "calibrate/phase_targets_io.hpp"

namespace dem::calibrate {

/// A phase that could not be calibrated.
struct PhaseFailure {
  std::string name;
  std::string error;  ///< the InputError message (e.g. the reachable nu range)
};

/// Outcome of calibrate_phases().
struct CalibrationRun {
  std::vector<PhaseCalibration> phases;  ///< every phase that produced a result
  std::vector<PhaseFailure> failures;    ///< phases refused (out of reach, bad options)
  bool is_table_written = false;
  /// True if every phase produced a result within its tolerances.
  bool is_complete() const;
};

/// Calibrates each phase with calibrate_phase() on the evaluator's packing, using
/// options_for(phase, base). A phase refused with an InputError is recorded in `failures` and
/// the others still run. When `table_path` is not empty, the phases within tolerance are merged
/// into that table file (merge_into_table_file) at the end; phases out of reach or outside
/// their tolerances are never written, and with none to write the file is not touched.
/// @throws NumericalError from the DEM runs (a broken network stops the whole run).
CalibrationRun calibrate_phases(const std::vector<PhaseTarget>& phases,
                                const CalibrationOptions& base, Evaluator& evaluator,
                                const std::string& table_path, const Progress& progress = {});

}  // namespace dem::calibrate
