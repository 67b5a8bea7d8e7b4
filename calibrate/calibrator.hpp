// Calibration of one phase: local bond parameters (E*, K*, gap) from target apparent E and nu.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "calibrate/evaluator.hpp"
#include "calibrate/phase_calibration.hpp"

namespace dem::calibrate {

/// How the bonding gap is chosen.
enum class GapMode {
  fixed,  ///< the given gap; moved (see CalibrationOptions::is_gap_move_allowed) only when the
          ///< target nu is out of reach there
  /// gap and K* both design variables. nu alone leaves a one-parameter family of answers; the
  /// rule that picks one: the given (default) gap when nu is reachable there with K* in
  /// [K_min, K_max], otherwise the gap nearest to it that reaches nu (for a nu above the
  /// reach, the largest such gap: the highest coordination). With modulus_ratio > 0 instead:
  /// the (K*, gap) where nu holds and E* = modulus_ratio * E_target.
  free,
  coordination,  ///< the gap whose network has the target coordination number, then K*
};

/// "fixed", "free" or "coordination".
std::string to_string(GapMode mode);

/// What a phase must reach.
struct CalibrationTarget {
  std::string name;
  double E = 0.0;   ///< apparent Young's modulus (lab-test mean) [Pa], > 0
  double nu = 0.0;  ///< apparent Poisson ratio (lab-test mean) [-], in (-1, 0.5)
};

struct CalibrationOptions {
  GapMode gap_mode = GapMode::fixed;
  double gap_ratio =
      BondingOptions{}.gap_ratio;  ///< fixed: the gap; free: the start (of the MEAN radius) [-]
  double coordination = 0.0;       ///< coordination mode: target Z [-]
  /// fixed mode: when nu is out of reach at gap_ratio, move the gap within [gap_min, gap_max]
  /// (bounded 1-D NLopt search) just far enough that the target lies gap_move_margin inside
  /// the reachable range; otherwise refuse.
  bool is_gap_move_allowed = true;
  /// free mode: E* / E_target to impose instead of the gap rule [-]; 0 = not imposed.
  double modulus_ratio = 0.0;
  /// free mode: accepted relative miss of modulus_ratio [-]. It selects one answer from the
  /// family that meets nu; the gap changes nu and E in steps (one pair joining the network),
  /// so it cannot be met as tightly as the targets.
  double modulus_ratio_tolerance = 1.0e-3;
  /// K* box [-]. K* < 1 (shear stiffer than normal, as PFC's kratio allows) reaches nu < 0;
  /// K* = 1e4 is a nearly central-force network and reaches the highest nu of a gap.
  double K_min = 0.2, K_max = 1.0e4;
  /// First bracket of the K* search, clamped to the box [-]: widened to the box end on the
  /// target's side only when the target lies beyond it. Targets inside it (every ceramic of
  /// nu in about [0.01, 0.28] at the default gap) are found by the same runs as with the
  /// former box [1, 100].
  double K_start_min = 1.0, K_start_max = 100.0;
  double gap_min = 0.05, gap_max = 1.0;  ///< gap range of moved / free / coordination gaps [-]
  /// A gap whose network has a lower coordination is refused [-]: as Z falls to 6 (the
  /// isostatic count of a central-force network, which K* = 1e4 nearly is) E vanishes and the
  /// solve is ill-conditioned. On the bundled 20k packing Z = 6.5 is reached at gap 0.040.
  double min_coordination = 6.5;
  double radius_factor = 1.0;  ///< lambda, kept fixed [-]
  InterfaceRule interface_rule = InterfaceRule::matrix;
  double nu_tolerance = 1.0e-4;  ///< accepted |nu - nu_target| of the verification run [-]
  double E_tolerance = 1.0e-4;   ///< accepted |E - E_target| / E_target [-]
  /// The searches stop at this fraction of the tolerances, leaving the rest as margin for the
  /// independent verification run [-].
  double search_fraction = 0.25;
  double gap_move_margin = 2.0e-3;  ///< [-], see is_gap_move_allowed
  int max_evaluations = 60;  ///< search runs per phase; the verification runs come on top [-]
};

/// E* of every search run [Pa]. nu does not depend on E* and E is proportional to it, so the
/// searches run at this one value (their cache entries then serve every phase and later
/// surrogates) and E* is set in closed form at the end.
constexpr double kTrialModulus = 1.0e9;

/// Checks a target and the options it is calibrated with.
/// @throws InputError naming the phase, the field, its value and the allowed range.
void check_calibration(const CalibrationTarget& target, const CalibrationOptions& options);

/// A table row for `target` holding what the options ask for (gap request and mode, ranges,
/// tolerances) and the solver tolerance: everything a calibration records besides its results.
PhaseCalibration phase_record(const CalibrationTarget& target, const CalibrationOptions& options,
                              const Evaluator& evaluator);

/// Records the verification run `v` (all six load cases) in `row`: its local parameters, what
/// they achieve, is_converged against the row's tolerances, the packing's provenance and the
/// date.
void record_verification(PhaseCalibration& row, const Evaluation& v, const Evaluator& evaluator);

/// Calibrates one phase on the evaluator's packing.
///
/// Order: (1) the gap: given (fixed, free), or from the coordination number
/// (gap_for_coordination); a gap of Z < min_coordination is refused; (2) reachability: nu at
/// K* = K_start_min and K_start_max, widened to K_min or K_max on the side the target lies
/// beyond, brackets what the gap can reach; a target outside is refused (quoting the whole
/// box's range and, with --keep-gap or a coordination, the gap that would reach it) or the gap
/// moved (fixed mode with moves allowed, free mode: the free-gap rule); (3) K* from nu by
/// StiffnessRatioSearch on LoadCases::normal runs at E* = kTrialModulus, from this
/// calibration's own runs only: the cache saves computing them, but what else it holds never
/// changes the answer, which is bitwise the same cold or warm (free mode with a modulus ratio:
/// first Broyden's method on (log K*, gap) for both conditions, then the K* search at the gap
/// found); (4) E* = E_target kTrialModulus / E_apparent from the last search run, no search;
/// (5) an independent run with all six load cases at the found (E*, K*, gap) measures E, nu
/// and G, and E* is rescaled once more if E misses its tolerance.
/// @param progress optional; one line per evaluation (number, K*, gap, nu, error, cache).
/// @throws InputError for bad targets or options, or a target out of reach (the message
/// gives the reachable range); NumericalError from the DEM runs. Nothing is returned (and so
/// nothing is written by callers) for a target out of reach.
/// A result that misses the tolerances after the evaluation budget is returned with
/// is_converged = false.
PhaseCalibration calibrate_phase(const CalibrationTarget& target, const CalibrationOptions& options,
                                 Evaluator& evaluator, const Progress& progress = {});

}  // namespace dem::calibrate
