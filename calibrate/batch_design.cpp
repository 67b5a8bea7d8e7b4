// Batch inverse design: surrogate inversion, DEM verification, secant refinement, fallback.
// SPDX-License-Identifier: MIT
#include "calibrate/batch_design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "calibrate/batch_phase_io.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "calibrate/coordination_gap.hpp"
#include "calibrate/text_format.hpp"
#include "core/error.hpp"
#include "farm/rank_farm.hpp"
#include "surrogate/model_inversion.hpp"

namespace dem::calibrate {
namespace {


// What every phase of a batch shares.
struct Shared {
  const BatchOptions& options;
  const PhaseSurrogate& surrogate;
  const surrogate::OutputRange nu_range;  // over the whole box
  const double nu_margin;                 // 3 x the largest CV error of nu, + the tolerance
  const Progress& progress;
};

// Free gap with E*/E = modulus_ratio imposed: the (K*, gap) where nu and it both hold.
double modulus_ratio_gap(const PhaseSurrogate& s, double nu, double modulus_ratio) {
  surrogate::InversionTarget target;
  target.outputs = {0, 1};
  target.values = Eigen::Vector2d(nu, -std::log(modulus_ratio));
  const surrogate::InversionResult r = surrogate::invert(s.model(), target);
  return r.inputs[1];  // the best compromise if not exact: the K* search at this gap fixes nu
}

// Where nu lies against the surrogate's reach at `gap`: within it, or above (below) the nu
// of its K* = K_max (K_min) bound; and whether another gap's reach on that bound passes nu by
// `margin`.
struct ReachSide {
  bool is_high = false, is_low = false;
  double K = 0.0;     // the bound the target lies beyond
  double goal = 0.0;  // nu +- margin
  bool is_reachable() const { return !is_high && !is_low; }
  bool passes(const PhaseSurrogate& s, double gap) const {
    const double reach = s.predict(K, gap).nu;
    return is_high ? reach >= goal : reach <= goal;
  }
};

ReachSide reach_side(const PhaseSurrogate& s, double nu, double gap, double margin) {
  ReachSide r;
  r.is_high = nu > s.predict(s.K_max(), gap).nu;
  r.is_low = nu < s.predict(s.K_min(), gap).nu;
  r.K = r.is_high ? s.K_max() : s.K_min();
  r.goal = r.is_high ? nu + margin : nu - margin;
  return r;
}

// Free gap by the calibrator's rule, on the surrogate: the given gap if nu is reachable there,
// else the gap nearest to it whose reach on the K* bound the target lies beyond passes nu by
// `margin` (nu falls with the gap on both bounds, so bisection); none if the surrogate's box
// has no such gap.
std::optional<double> rule_gap(const PhaseSurrogate& s, double nu, double gap, double margin) {
  gap = std::clamp(gap, s.gap_min(), s.gap_max());
  const ReachSide side = reach_side(s, nu, gap, margin);
  if (side.is_reachable()) return gap;
  double near = gap, far = side.is_high ? s.gap_min() : s.gap_max();  // fails at near
  if (!side.passes(s, far)) return std::nullopt;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (near + far);
    (side.passes(s, mid) ? far : near) = mid;
  }
  return far;
}

// The same rule on a gap-node surrogate, among its nodes: the given gap if nu is reachable
// there, else the node nearest to it (above the reach: the largest smaller node; below: the
// smallest larger one) whose reach passes nu by `margin`. The given gap must be a node (the
// default gap is one): the reach is not known between nodes. None, with the reason, otherwise.
std::optional<double> rule_node(const PhaseSurrogate& s, double nu, double gap, double margin,
                                std::string& why) {
  const std::optional<std::size_t> at = s.node_model().find_node(gap);
  if (!at) {
    why = fmt("the gap ratio %.4g is not a node of the gap-node surrogate", gap);
    return std::nullopt;
  }
  const ReachSide side = reach_side(s, nu, gap, margin);
  if (side.is_reachable()) return gap;
  const std::vector<double> nodes = s.gap_nodes();
  if (side.is_high) {
    for (std::size_t i = *at; i-- > 0;) {
      if (side.passes(s, nodes[i])) return nodes[i];
    }
  } else {
    for (std::size_t i = *at + 1; i < nodes.size(); ++i) {
      if (side.passes(s, nodes[i])) return nodes[i];
    }
  }
  why = fmt("no gap node of the surrogate reaches nu = %.5g", nu);
  return std::nullopt;
}

BatchPhase design_one(const PhaseTarget& phase, const Shared& shared, Evaluator& evaluator) {
  const auto start = std::chrono::steady_clock::now();
  const EvaluatorStats before = evaluator.stats();
  const PhaseSurrogate& s = shared.surrogate;
  const CalibrationTarget& t = phase.target;
  CalibrationOptions o = options_for(phase, shared.options.base);
  o.radius_factor = s.radius_factor();
  const CalibrationOptions calibrator_box = o;  // for a phase beyond the surrogate's reach
  o.K_min = s.K_min();
  o.K_max = s.K_max();
  o.gap_min = s.gap_min();
  o.gap_max = s.gap_max();
  check_calibration(t, o);
  auto note = [&](const std::string& line) {
    if (shared.progress) shared.progress(t.name + ": " + line);
  };

  BatchPhase result;
  result.name = t.name;
  // The calibrator over its own box: the way for a phase the surrogate's box does not reach
  // (it refuses, quoting the reach of its box, what no box gap reaches either).
  auto calibrate_beyond = [&](const std::string& why) {
    note(why + "; calibrating with DEM over K* in " +
         fmt("[%g, %g], gap ratio in [%g, %g]", calibrator_box.K_min, calibrator_box.K_max,
             calibrator_box.gap_min, calibrator_box.gap_max));
    result.method = "calibrator";
    return calibrate_phase(t, calibrator_box, evaluator, shared.progress);
  };
  const bool is_beyond = t.nu < shared.nu_range.min - shared.nu_margin ||
                         t.nu > shared.nu_range.max + shared.nu_margin;
  const std::string beyond_text =
      fmt("the surrogate's box, K* in [%g, %g] and gap ratio in [%g, %g], gives nu in "
          "[%.4f, %.4f] (estimate, within %.1e)",
          o.K_min, o.K_max, o.gap_min, o.gap_max, shared.nu_range.min, shared.nu_range.max,
          shared.nu_margin);

  if (evaluator.options().law.name != ContactLawName::flat_joint && o.gap_mode != GapMode::fixed) {
    throw InputError("phase " + t.name + ": gap mode \"" + to_string(o.gap_mode) +
                     "\" needs the flat_joint law; law " +
                     dem::to_string(evaluator.options().law.name) +
                     " bonds by its own installation rule (use the fixed gap mode)");
  }
  double gap = o.gap_ratio;
  std::optional<PhaseCalibration> found;
  if (is_beyond) {
    found = calibrate_beyond(fmt("nu = %.5g is beyond the surrogate's reach: ", t.nu) +
                             beyond_text);
  } else if (o.gap_mode == GapMode::coordination) {
    gap = cached_gap_for_coordination(evaluator, o.coordination, o.gap_min, o.gap_max).gap_ratio;
  } else if (o.gap_mode == GapMode::free && o.modulus_ratio > 0.0 && s.has_gap_nodes()) {
    found = calibrate_beyond("a gap-node surrogate cannot impose E*/E by moving the gap");
  } else if (o.gap_mode == GapMode::free && o.modulus_ratio > 0.0) {
    gap = modulus_ratio_gap(s, t.nu, o.modulus_ratio);
  } else if (o.gap_mode == GapMode::free && s.has_gap_nodes()) {
    std::string why;
    const std::optional<double> g = rule_node(s, t.nu, o.gap_ratio, o.gap_move_margin, why);
    if (g) {
      gap = *g;
    } else {
      found = calibrate_beyond(why);
    }
  } else if (o.gap_mode == GapMode::free) {
    const std::optional<double> g = rule_gap(s, t.nu, o.gap_ratio, o.gap_move_margin);
    if (g) {
      gap = *g;
    } else {
      found = calibrate_beyond(fmt("no gap of the surrogate's box reaches nu = %.5g", t.nu));
    }
  }
  if (!found) result.surrogate_gap_ratio = gap;  // 0: the surrogate gave no answer
  PhaseCalibration row = phase_record(t, o, evaluator);

  // The calibrator at this gap: the way out when the surrogate's answer does not verify.
  auto fall_back = [&](const std::string& why) {
    note(why + "; calibrating with DEM at gap ratio " + fmt("%.4g", gap));
    CalibrationOptions at_gap = o;
    at_gap.gap_mode = GapMode::fixed;
    at_gap.gap_ratio = gap;
    PhaseCalibration c = calibrate_phase(t, at_gap, evaluator, shared.progress);
    c.gap_mode = row.gap_mode;
    c.coordination_target = row.coordination_target;
    c.modulus_ratio = row.modulus_ratio;
    result.method = "calibrator";
    return c;
  };

  if (found) {
    // Designed by the calibrator over its box.
  } else if (!s.is_inside(o.K_min, gap)) {
    found = fall_back(s.has_gap_nodes()
                          ? fmt("gap ratio %.4g is not a node of the gap-node surrogate", gap)
                          : fmt("gap ratio %.4g lies outside the surrogate's [%g, %g]", gap,
                                o.gap_min, o.gap_max));
  } else {
    const surrogate::InversionResult inverse = invert_nu(s, t.nu, gap);
    row.reachable_nu_min = s.predict(o.K_min, gap).nu;
    row.reachable_nu_max = s.predict(o.K_max, gap).nu;
    if (!inverse.converged) {
      found = fall_back(fmt("the surrogate puts nu = %.5g beyond [%.5f, %.5f] at this gap", t.nu,
                            row.reachable_nu_min, row.reachable_nu_max));
    } else {
      double lnK = std::log(inverse.inputs[0]);
      SurrogatePrediction prediction = s.predict(inverse.inputs[0], gap);
      double E_star = t.E / prediction.E_ratio;
      result.surrogate_K_star = inverse.inputs[0];
      result.surrogate_E_star = E_star;
      std::optional<Evaluation> previous;
      for (int run = 1; run <= shared.options.max_dem_runs; ++run) {
        EvaluationPoint p;
        p.material = {E_star, std::exp(lnK), o.radius_factor};
        p.gap_ratio = gap;
        p.interface_rule = o.interface_rule;
        p.cases = LoadCases::all;
        const Evaluation v = evaluator.evaluate(p);
        const double nu_miss = v.nu - t.nu, E_miss = (v.E - t.E) / t.E;
        if (run == 1) result.surrogate_nu_miss = nu_miss;
        note(fmt("DEM run %d: K* = %.6g, E* = %.6g GPa -> nu = %.6f (error %+.1e), E = %.6g GPa "
                 "(error %+.1e)%s",
                 run, p.material.K_star, E_star / 1e9, v.nu, nu_miss, v.E / 1e9, E_miss,
                 v.is_cache_hit ? " [cache hit]" : ""));
        if (std::abs(nu_miss) <= o.nu_tolerance && std::abs(E_miss) <= o.E_tolerance) {
          record_verification(row, v, evaluator);
          found = row;
          result.method = run == 1 ? "surrogate" : "surrogate+secant";
          break;
        }
        // Secant on ln K*: the DEM runs' slope once there are two, the surrogate's before.
        double slope = prediction.dnu_dlnK;
        if (previous && previous->point.material.K_star != p.material.K_star) {
          slope = (v.nu - previous->nu) /
                  (lnK - std::log(previous->point.material.K_star));
        }
        double lnK_next = lnK;
        if (std::abs(nu_miss) > 0.25 * o.nu_tolerance && slope != 0.0) {
          lnK_next = std::clamp(lnK - nu_miss / slope, std::log(o.K_min), std::log(o.K_max));
        }
        // E is proportional to E*; the change of K* moves E/E* as the surrogate says.
        const SurrogatePrediction next = s.predict(std::exp(lnK_next), gap);
        E_star *= (t.E / v.E) * next.E_ratio / prediction.E_ratio;
        previous = v;
        lnK = lnK_next;
        prediction = next;
      }
      if (!found) {
        found = fall_back(fmt("%d surrogate-guided DEM runs missed the tolerances",
                              shared.options.max_dem_runs));
      }
    }
  }
  const EvaluatorStats& after = evaluator.stats();
  found->evaluations = static_cast<int>(after.evaluations - before.evaluations);
  found->computed = static_cast<int>(after.computed - before.computed);
  found->cache_hits = static_cast<int>(after.cache_hits - before.cache_hits);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  found->wall_seconds = result.seconds;
  result.dem_runs = found->evaluations;
  note(fmt("%s by %s: E* = %.6g GPa, K* = %.6g, gap %.4g; E = %.6g GPa, nu = %.6f; %d DEM "
           "runs, %.2f s",
           found->is_converged ? "designed" : "NOT within tolerance", result.method.c_str(),
           found->material.E_star / 1e9, found->material.K_star, found->gap_ratio,
           found->E / 1e9, found->nu, result.dem_runs, result.seconds));
  result.calibration = std::move(found);
  return result;
}

}  // namespace

bool BatchRun::is_complete() const {
  for (const BatchPhase& p : phases) {
    if (!p.calibration || !p.calibration->is_converged) return false;
  }
  return true;
}

BatchRun design_phases(const std::vector<PhaseTarget>& phases, const BatchOptions& options,
                       const PhaseSurrogate& surrogate, EvaluatorPool& pool,
                       const std::string& table_path, const Progress& progress) {
  if (options.max_dem_runs < 1) {
    throw InputError("max_dem_runs must be >= 1, got " + std::to_string(options.max_dem_runs));
  }
  Evaluator& primary = pool.primary();
  if (surrogate.packing_identity() != primary.packing_source().identity()) {
    throw InputError("the surrogate was built on packing " + surrogate.packing_identity() +
                     ", not on this batch's packing " + primary.packing_source().identity() +
                     "; build one for this packing");
  }
  if (surrogate.law() != key_text(primary.options().law)) {
    throw InputError("the surrogate was built under " + surrogate.law() + ", not under this "
                     "batch's " + key_text(primary.options().law) + "; build one for this law");
  }
  const double cv_nu = surrogate.cv_max_error(0);
  const double cv_error = std::isfinite(cv_nu) ? cv_nu : 0.0;
  // Phases report from several threads: one line at a time.
  std::mutex lock;
  const Progress locked = [&](const std::string& line) {
    if (!progress) return;
    std::lock_guard<std::mutex> guard(lock);
    progress(line);
  };
  const Shared shared{options, surrogate, surrogate.nu_range(),
                      3.0 * cv_error + options.base.nu_tolerance, locked};

  // One phase, its refusal or breakdown recorded (the other phases still run).
  const auto design = [&](Evaluator& evaluator, std::size_t i) {
    BatchPhase phase;
    try {
      phase = design_one(phases[i], shared, evaluator);
    } catch (const InputError& e) {
      phase.name = phases[i].target.name;
      phase.error = e.what();
    } catch (const NumericalError& e) {
      phase.name = phases[i].target.name;
      phase.error = e.what();
    }
    if (!phase.error.empty()) locked(phase.name + ": FAILED: " + phase.error);
    return phase;
  };
  BatchRun run;
  run.phases.resize(phases.size());
  if (farm::size() == 1) {
    pool.for_each(phases.size(), [&](Evaluator& evaluator, std::size_t i) {
      run.phases[i] = design(evaluator, i);
    });
  } else {
    // A calibration is sequential: the ranks share the phases. Ranks other than 0 have no run
    // cache and compute every evaluation of their phases.
    const std::vector<std::string> done =
        farm::map(phases.size(), [&](const std::vector<std::size_t>& share) {
          std::vector<std::string> texts(share.size());
          pool.for_each(share.size(), [&](Evaluator& evaluator, std::size_t k) {
            texts[k] = batch_phase_to_json(design(evaluator, share[k]));
          });
          return texts;
        });
    for (std::size_t i = 0; i < done.size(); ++i) run.phases[i] = batch_phase_from_json(done[i]);
  }

  std::vector<PhaseCalibration> to_write;
  for (const BatchPhase& p : run.phases) {
    if (p.calibration && p.calibration->is_converged) to_write.push_back(*p.calibration);
  }
  if (!table_path.empty() && !to_write.empty()) {
    if (farm::is_writer()) merge_into_table_file(table_path, to_write);  // the single writer
    run.is_table_written = true;
  }
  return run;
}

}  // namespace dem::calibrate
