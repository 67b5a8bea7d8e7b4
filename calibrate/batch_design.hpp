// Batch inverse design: local parameters of many phases from one packing's surrogate, each
// verified (and if need be refined) by DEM.
// SPDX-License-Identifier: MIT
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "calibrate/calibrator.hpp"
#include "calibrate/evaluator_pool.hpp"
#include "calibrate/phase_surrogate.hpp"
#include "calibrate/phase_targets_io.hpp"

namespace dem::calibrate {

struct BatchOptions {
  /// Gap choice, tolerances, lambda and interface rule as for calibrate_phase(). Its K* and gap
  /// box serves only phases the surrogate's box does not reach (calibrated by DEM there); the
  /// others use the surrogate's box (the surrogate is never used beyond what it was trained on).
  CalibrationOptions base;
  /// DEM runs per phase guided by the surrogate (secant steps on ln K*, E* in closed form)
  /// before calibrate_phase() takes over [-], >= 1.
  int max_dem_runs = 4;
};

/// Outcome of one phase.
struct BatchPhase {
  std::string name;
  std::optional<PhaseCalibration> calibration;  ///< the verified result, if one was produced
  /// "surrogate": the first DEM run at the surrogate's answer met the tolerances;
  /// "surrogate+secant": a later surrogate-guided run did; "calibrator": calibrate_phase() did.
  std::string method;
  double surrogate_K_star = 0.0;     ///< the surrogate's K* [-]
  double surrogate_gap_ratio = 0.0;  ///< the gap used, of the MEAN radius [-]; 0 if none
  double surrogate_E_star = 0.0;     ///< the surrogate's E* [Pa]
  double surrogate_nu_miss = 0.0;    ///< nu(first DEM run) - nu_target: the surrogate's error [-]
  int dem_runs = 0;                  ///< DEM evaluations of this phase [-]
  double seconds = 0.0;              ///< wall time of this phase [s]
  std::string error;                 ///< why there is no result (e.g. the reachable range)
};

/// Outcome of design_phases().
struct BatchRun {
  std::vector<BatchPhase> phases;  ///< in input order
  bool is_table_written = false;
  /// True if every phase produced a result within its tolerances.
  bool is_complete() const;
};

/// Designs every phase on the pool's packing, phases in parallel (one per pool job).
///
/// Per phase: (0) a target nu beyond the surrogate's reachable range over its whole box by more
/// than three times its largest cross-validation error (+ the tolerance) goes to
/// calibrate_phase() with base's box at once; (1) the gap: the phase's or the base gap, the gap
/// of its coordination number, or (free gap) the calibrator's rule on the surrogate (the given
/// gap if nu is reachable there, else the nearest gap that reaches nu with gap_move_margin;
/// calibrate_phase() over base's box if no gap of the surrogate's box does), or with a
/// modulus_ratio the surrogate's solution of nu and E*/E = modulus_ratio; (2) K* from the
/// surrogate's nu at that gap, E* = E_target / (E/E*)(K*, gap); (3) a DEM run with all six load
/// cases at those values; while it misses the tolerances, a secant step on ln K* (the
/// surrogate's slope first, then the DEM runs') and E* rescaled by E_target / E, up to
/// max_dem_runs runs; (4) otherwise calibrate_phase() at that gap. A phase refused (InputError)
/// or broken (NumericalError) is recorded and the others still run. When `table_path` is not
/// empty the phases within tolerance are merged into that table at the end (atomically). Under
/// mpirun the ranks share the phases (farm::map, their outcomes in batch_phase_to_json() form)
/// and rank 0 alone merges the table.
/// @throws InputError if the surrogate was built on another packing or for another lambda.
BatchRun design_phases(const std::vector<PhaseTarget>& phases, const BatchOptions& options,
                       const PhaseSurrogate& surrogate, EvaluatorPool& pool,
                       const std::string& table_path, const Progress& progress = {});

}  // namespace dem::calibrate
