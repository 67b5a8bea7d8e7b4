// Phase calibration: gap choice, reachability, K* from nu, E* in closed form, verification.
// SPDX-License-Identifier: MIT
#include "calibrate/calibrator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <optional>
#include <sstream>
#include <tuple>

#include "calibrate/coordination_gap.hpp"
#include "calibrate/fnv_hash.hpp"
#include "calibrate/stiffness_ratio_search.hpp"
#include "calibrate/text_format.hpp"
#include "core/error.hpp"
#include "core/timing.hpp"

namespace dem::calibrate {
namespace {

// The evaluation budget of a phase ran out.
struct BudgetExhausted {};

struct Context {
  const CalibrationTarget& target;
  const CalibrationOptions& options;
  Evaluator& evaluator;
  const Progress& progress;
  int evaluations = 0;
  double tol_nu = 0.0;  // search tolerances
  double tol_E = 0.0;

  void note(const std::string& line) const {
    if (progress) progress(target.name + ": " + line);
  }

  Evaluation probe(double K_star, double gap, LoadCases cases = LoadCases::normal,
                   double E_star = kTrialModulus) {
    // A point asked for twice (an optimiser revisiting it) is neither rerun nor counted.
    const auto id = std::make_tuple(K_star, gap, cases == LoadCases::all, E_star);
    if (const auto seen = memo.find(id); seen != memo.end()) return seen->second;
    // The verification runs (all six cases) are outside the search budget.
    if (cases == LoadCases::normal && evaluations >= options.max_evaluations) {
      throw BudgetExhausted{};
    }
    EvaluationPoint p;
    p.material = {E_star, K_star, options.radius_factor};
    p.gap_ratio = gap;
    p.interface_rule = options.interface_rule;
    p.cases = cases;
    const Evaluation e = evaluator.evaluate(p);
    ++evaluations;
    const std::string cache = !evaluator.has_cache() ? fmt("[%.2f s, no cache]", e.seconds)
                              : e.is_cache_hit       ? std::string("[cache hit]")
                                                     : fmt("[cache miss, %.2f s]", e.seconds);
    if (cases == LoadCases::normal) {
      note(fmt("eval %d: K* = %.6g, gap %.4g -> nu = %.6f (error %+.2e), E/E* = %.5f %s",
               evaluations, K_star, gap, e.nu, e.nu - target.nu, e.E / E_star, cache.c_str()));
    } else {
      note(
          fmt("eval %d (verification, 6 cases): E* = %.6g GPa, K* = %.6g, gap %.4g -> "
              "E = %.6g GPa (error %+.2e), nu = %.6f (error %+.2e), G = %.6g GPa %s",
              evaluations, E_star / 1e9, K_star, gap, e.E / 1e9, (e.E - target.E) / target.E, e.nu,
              e.nu - target.nu, e.G / 1e9, cache.c_str()));
    }
    memo.emplace(id, e);
    return e;
  }

  std::map<std::tuple<double, double, bool, double>, Evaluation> memo;
};

// Outcome of the K* search at one gap.
struct GapSearch {
  double gap = 0.0;
  double K_lo = 0.0, K_hi = 0.0;      // the bracket probed: the first one, widened to the box
  double nu_min = 0.0, nu_max = 0.0;  // at K_lo, K_hi
  bool is_reachable = false;
  bool is_found = false;
  Evaluation best;                  // the normal run nearest the target
  std::vector<Evaluation> samples;  // every run at this gap with K* in range
};

std::string range_text(const GapSearch& s) {
  return fmt("K* in [%g, %g] at gap ratio %.4g (of the mean radius) gives nu in [%.5f, %.5f]",
             s.K_lo, s.K_hi, s.gap, s.nu_min, s.nu_max);
}

// The reach of the whole box: nu is lowest at (K_min, gap_max) and highest at (K_max,
// gap_min) (nu rises with K* at every gap, and falls with the gap at both K* ends on the
// bundled and the test packings: fewer bonds per sphere couple the lateral strain more).
std::string box_range_text(Context& c) {
  const CalibrationOptions& o = c.options;
  const double lo = c.probe(o.K_min, o.gap_max).nu, hi = c.probe(o.K_max, o.gap_min).nu;
  return fmt(
      "over the whole box, K* in [%g, %g] and gap ratio in [%g, %g], nu spans "
      "[%.5f, %.5f]",
      o.K_min, o.K_max, o.gap_min, o.gap_max, lo, hi);
}

// A gap whose network is near isostatic is refused, naming the smallest gap that is not.
void require_rigid_network(Context& c, const Evaluation& e) {
  const CalibrationOptions& o = c.options;
  if (e.coordination >= o.min_coordination) return;
  std::string edge;
  try {
    const CoordinationGap g =
        cached_gap_for_coordination(c.evaluator, o.min_coordination, 0.0, o.gap_max);
    edge = fmt("; gap ratios from %.4g (Z = %.4f) up are allowed on this packing", g.gap_ratio,
               g.coordination);
  } catch (const InputError&) {
  }
  throw InputError(fmt(
      "phase %s: gap ratio %.4g gives coordination Z = %.4f < %g on this "
      "packing: the network is near isostatic (Z -> 6), its E vanishes and the "
      "solve is ill-conditioned%s",
      c.target.name.c_str(), e.point.gap_ratio, e.coordination, o.min_coordination, edge.c_str()));
}

GapSearch search_at_gap(Context& c, double gap) {
  const CalibrationOptions& o = c.options;
  const double target = c.target.nu;
  GapSearch s;
  s.gap = gap;
  // The first bracket; a box end only on the side the target lies beyond.
  const double K_lo = std::clamp(o.K_start_min, o.K_min, o.K_max);
  const double K_hi = std::clamp(o.K_start_max, K_lo, o.K_max);
  Evaluation lo = c.probe(K_lo, gap);
  require_rigid_network(c, lo);
  Evaluation hi = c.probe(K_hi, gap);
  if (target < lo.nu - c.tol_nu && K_lo > o.K_min) lo = c.probe(o.K_min, gap);
  if (target > hi.nu + c.tol_nu && K_hi < o.K_max) hi = c.probe(o.K_max, gap);
  s.K_lo = lo.point.material.K_star;
  s.K_hi = hi.point.material.K_star;
  s.nu_min = lo.nu;
  s.nu_max = hi.nu;
  s.is_reachable = target >= s.nu_min - c.tol_nu && target <= s.nu_max + c.tol_nu;
  if (!s.is_reachable) return s;

  StiffnessRatioSearch search(target, o.K_min, o.K_max, StiffnessRatioSearch::prior_curvature(gap));
  double best_error = INFINITY;
  auto consider = [&](const Evaluation& e) {
    search.add(e.point.material.K_star, e.nu);
    const double K = e.point.material.K_star;
    if (K < o.K_min || K > o.K_max) return;
    s.samples.push_back(e);
    if (std::abs(e.nu - target) < best_error) {
      best_error = std::abs(e.nu - target);
      s.best = e;
    }
  };
  consider(lo);
  consider(hi);
  // This phase's own earlier runs at this gap are samples too. Runs the cache happens to hold
  // (other phases, earlier calibrations) are not: they would make the answer depend on the
  // cache's contents, and the same command must give the same K* cold or warm.
  for (const auto& [id, e] : c.memo) {
    if (std::get<1>(id) == gap && !std::get<2>(id)) consider(e);
  }
  while (best_error > c.tol_nu) {
    if (!search.is_bracketed()) break;  // only when the target sits within tol of an end
    consider(c.probe(search.propose(), gap));
  }
  s.is_found = best_error <= c.tol_nu;
  return s;
}

// The reach the record states: nu over the K* bracket the search measured at its gap.
void record_reach(PhaseCalibration& r, const GapSearch& s) {
  r.K_min = s.K_lo;
  r.K_max = s.K_hi;
  r.reachable_nu_min = s.nu_min;
  r.reachable_nu_max = s.nu_max;
}

// Runs NLopt, turning exceptions thrown by the objective back into themselves (NLopt would
// report them only as a forced stop).
struct NloptGuard {
  std::exception_ptr error;
  template <class F>
  double call(nlopt::opt& opt, F&& f) {
    if (error) return HUGE_VAL;
    try {
      return f();
    } catch (...) {
      error = std::current_exception();
      opt.force_stop();
      return HUGE_VAL;
    }
  }
  void optimise(nlopt::opt& opt, std::vector<double>& x) {
    double value = 0.0;
    try {
      opt.optimize(x, value);
    } catch (const nlopt::forced_stop&) {
    } catch (const nlopt::roundoff_limited&) {
    }
    if (error) std::rethrow_exception(error);
  }
};

// Target out of reach at the given gap: the smallest move of the gap that brings it
// gap_move_margin inside the reachable range (for a nu above it, the largest gap that reaches
// nu). On the K* bound the target lies beyond, nu is monotonic in the gap over most of the
// range (at K* = 1e4 on the bundled 20k packing it falls from 0.400 at gap 0.05 to 0.251 at
// 1.0; at K* = 0.2 from -0.304 to -0.420), so this is a bounded 1-D problem: BOBYQA on
// ((nu(K_bound, gap) - goal)/h)^2, h = margin/2, stopping once within h.
double move_gap(Context& c, const GapSearch& given) {
  const CalibrationOptions& o = c.options;
  const bool is_high = c.target.nu > given.nu_max;
  const double K_bound = is_high ? o.K_max : o.K_min;
  const double goal = is_high ? c.target.nu + o.gap_move_margin : c.target.nu - o.gap_move_margin;
  const double half = 0.5 * o.gap_move_margin;
  c.note(fmt("nu = %.5f is out of reach (%s); moving the gap within [%g, %g]", c.target.nu,
             range_text(given).c_str(), o.gap_min, o.gap_max));
  double best_gap = given.gap, best_miss = INFINITY;
  double extreme_gap = given.gap, extreme_nu = is_high ? given.nu_max : given.nu_min;
  nlopt::opt opt(nlopt::LN_BOBYQA, 1);
  NloptGuard guard;
  opt.set_lower_bounds(std::vector<double>{o.gap_min});
  opt.set_upper_bounds(std::vector<double>{o.gap_max});
  struct Data {
    NloptGuard* guard;
    nlopt::opt* opt;
    std::function<double(double)> f;
  };
  std::function<double(double)> f = [&](double gap) {
    const Evaluation e = c.probe(K_bound, gap);
    const double miss = std::abs(e.nu - goal);
    if (miss < best_miss) {
      best_miss = miss;
      best_gap = gap;
    }
    if (is_high ? e.nu > extreme_nu : e.nu < extreme_nu) {
      extreme_nu = e.nu;
      extreme_gap = gap;
    }
    return std::pow((e.nu - goal) / half, 2);
  };
  Data data{&guard, &opt, f};
  opt.set_min_objective(
      [](unsigned, const double* x, double*, void* d) -> double {
        Data& data = *static_cast<Data*>(d);
        return data.guard->call(*data.opt, [&]() { return data.f(x[0]); });
      },
      &data);
  opt.set_stopval(1.0);
  opt.set_xtol_abs(1e-4);
  opt.set_initial_step(std::vector<double>{0.1 * (o.gap_max - o.gap_min)});
  opt.set_maxeval(20);
  std::vector<double> x{std::clamp(given.gap, o.gap_min, o.gap_max)};
  try {
    guard.optimise(opt, x);
  } catch (const BudgetExhausted&) {
  }
  if (best_miss <= half) return best_gap;
  const bool is_inside =
      is_high ? extreme_nu >= c.target.nu + c.tol_nu : extreme_nu <= c.target.nu - c.tol_nu;
  if (is_inside) return extreme_gap;
  throw InputError(
      fmt("phase %s: target nu = %.5g is out of reach: %s; moving the gap within "
          "[%g, %g] reaches at best nu = %.5f (at gap ratio %.4g, K* = %g); %s",
          c.target.name.c_str(), c.target.nu, range_text(given).c_str(), o.gap_min, o.gap_max,
          extreme_nu, extreme_gap, K_bound, box_range_text(c).c_str()));
}

// Free mode: the square system F(t, g) = 0 in t = log K*, g = gap, with
//   F1 = nu - nu_target,  F2 = log(ratio E/E*)   (E*/E_target = ratio once E* is scaled),
// solved by Broyden's method: the Jacobian starts from two samples of the fixed-gap search
// (dF/dt) and one run at a shifted gap (dF/dg), then each step J dx = -F is followed by the
// rank-one secant update. It stops once |F1| <= nu_tolerance and |F2| <= half the modulus
// ratio tolerance; calibrate_phase() then fits K* exactly at that gap, which is continuous in
// K* (the gap is not: each pair that joins moves nu and E by a step, 5e-5 and 5e-4 on a
// 1500-sphere cell, so no gap meets 2.5e-5 in both). Why not NLopt here: this is a root, not a
// minimum; BOBYQA on (F1/tol)^2 + (F2/tol)^2 used the whole budget of 60 runs on a
// 1500-sphere cell, the secant steps need about 5.
Evaluation free_search(Context& c, const GapSearch& start) {
  const CalibrationOptions& o = c.options;
  const double t_min = std::log(o.K_min), t_max = std::log(o.K_max);
  auto residual = [&](const Evaluation& e) {
    return Eigen::Vector2d(e.nu - c.target.nu,
                           std::log(o.modulus_ratio * e.E / e.point.material.E_star));
  };
  auto at = [&](double t, double g) { return c.probe(std::exp(t), g); };

  Evaluation current = start.best;
  Eigen::Vector2d x(std::log(current.point.material.K_star), start.gap);
  Eigen::Vector2d F = residual(current);
  Eigen::Matrix2d J;
  // dF/dt from the fixed-gap sample nearest in log K*, else one extra run.
  const Evaluation* other = nullptr;
  for (const Evaluation& e : start.samples) {
    const double dt = std::abs(std::log(e.point.material.K_star) - x[0]);
    if (dt > 1e-3 && dt < 1.0 &&
        (!other || dt < std::abs(std::log(other->point.material.K_star) - x[0]))) {
      other = &e;
    }
  }
  const Evaluation shifted_t = other ? *other : at(std::min(x[0] + 0.05, t_max - 0.05), x[1]);
  J.col(0) = (residual(shifted_t) - F) / (std::log(shifted_t.point.material.K_star) - x[0]);
  // dF/dg: towards the side the modulus condition needs (more bonds stiffen the network).
  double dg = F[1] < 0.0 ? 0.05 : -0.05;
  if (x[1] + dg > o.gap_max || x[1] + dg < o.gap_min) dg = -dg;
  const Evaluation shifted_g = at(x[0], x[1] + dg);
  J.col(1) = (residual(shifted_g) - F) / dg;
  c.note(fmt("free gap: Newton-Broyden on nu = %.5g and E* = %g E from K* = %.5g, gap %.4g",
             c.target.nu, o.modulus_ratio, std::exp(x[0]), x[1]));
  auto is_done = [&](const Eigen::Vector2d& R) {
    return std::abs(R[0]) <= o.nu_tolerance && std::abs(R[1]) <= 0.5 * o.modulus_ratio_tolerance;
  };
  // Residual in units of the stopping tolerances.
  auto size = [&](const Eigen::Vector2d& R) {
    return std::hypot(R[0] / o.nu_tolerance, R[1] / (0.5 * o.modulus_ratio_tolerance));
  };
  int stalled = 0;
  while (!is_done(F) && stalled < 3) {
    if (!(std::abs(J.determinant()) > 0.0)) break;
    Eigen::Vector2d dx = -J.fullPivLu().solve(F);
    // Trust limits: the model is only locally linear.
    const double scale = std::max({1.0, std::abs(dx[0]) / 1.0, std::abs(dx[1]) / 0.2});
    dx /= scale;
    Eigen::Vector2d next = x + dx;
    next[0] = std::clamp(next[0], t_min, t_max);
    next[1] = std::clamp(next[1], o.gap_min, o.gap_max);
    dx = next - x;
    if (dx.norm() < 1e-12) break;  // pinned against a bound
    const Evaluation e = at(next[0], next[1]);
    const Eigen::Vector2d F_next = residual(e);
    // Broyden's rank-one secant update, in variables scaled to comparable effect (gap x 5).
    const Eigen::Vector2d w(1.0, 25.0);
    J += ((F_next - F) - J * dx) * (w.asDiagonal() * dx).transpose() / dx.dot(w.asDiagonal() * dx);
    if (size(F_next) < size(F)) {
      current = e;
      x = next;
      F = F_next;
      stalled = 0;
    } else {
      ++stalled;
    }
  }
  if (!is_done(F) && size(F) > 10.0) {  // far from both conditions: nothing in the box meets them
    throw InputError(
        fmt("phase %s: no (K*, gap) in [%g, %g] x [%g, %g] gives nu = %.5g with E* = %g E: the "
            "closest found, K* = %.5g at gap %.4g, gives nu = %.5f and E*/E = %.4f",
            c.target.name.c_str(), o.K_min, o.K_max, o.gap_min, o.gap_max, c.target.nu,
            o.modulus_ratio, current.point.material.K_star, current.point.gap_ratio, current.nu,
            current.point.material.E_star / current.E));
  }
  return current;
}

}  // namespace

void check_calibration(const CalibrationTarget& t, const CalibrationOptions& o) {
  auto fail = [&](const std::string& what) {
    throw InputError("phase " + (t.name.empty() ? std::string("(unnamed)") : t.name) + ": " + what);
  };
  if (t.name.empty()) fail("name must not be empty");
  if (!(t.E > 0.0) || !std::isfinite(t.E)) fail(fmt("E must be a modulus > 0 Pa, got %g", t.E));
  if (!(t.nu > -1.0 && t.nu < 0.5)) fail(fmt("nu must be in (-1, 0.5), got %g", t.nu));
  if (!(o.K_min > 0.0 && o.K_max > o.K_min && std::isfinite(o.K_max))) {
    fail(fmt("K* range [%g, %g] must satisfy 0 < K_min < K_max", o.K_min, o.K_max));
  }
  if (!(o.gap_min > 0.0 && o.gap_max > o.gap_min && std::isfinite(o.gap_max))) {
    fail(fmt("gap range [%g, %g] must satisfy 0 < gap_min < gap_max", o.gap_min, o.gap_max));
  }
  if (!(o.gap_ratio > 0.0) || !std::isfinite(o.gap_ratio)) {
    fail(fmt("gap ratio must be > 0 (of the mean radius), got %g", o.gap_ratio));
  }
  if (o.gap_mode == GapMode::coordination &&
      !(o.coordination > 0.0 && std::isfinite(o.coordination))) {
    fail(fmt("coordination number must be > 0, got %g", o.coordination));
  }
  if (o.gap_mode == GapMode::free && !(o.modulus_ratio >= 0.0 && std::isfinite(o.modulus_ratio))) {
    fail(fmt("modulus ratio E*/E must be > 0 (or 0: not imposed), got %g", o.modulus_ratio));
  }
  if (!(o.min_coordination >= 0.0) || !(o.K_start_min > 0.0) || !(o.K_start_max > o.K_start_min)) {
    fail("the minimum coordination must be >= 0 and the first K* bracket 0 < min < max");
  }
  if (!(o.nu_tolerance > 0.0) || !(o.E_tolerance > 0.0) || !(o.search_fraction > 0.0) ||
      !(o.search_fraction <= 1.0) || !(o.gap_move_margin > 0.0) ||
      !(o.modulus_ratio_tolerance > 0.0)) {
    fail("tolerances, margin and search fraction must be > 0 (search fraction <= 1)");
  }
  if (!(o.radius_factor > 0.0 && o.radius_factor <= 1.0)) {
    fail(fmt("radius factor must be in (0, 1], got %g", o.radius_factor));
  }
  if (o.max_evaluations < 4) fail("max_evaluations must be >= 4");
}

PhaseCalibration phase_record(const CalibrationTarget& target, const CalibrationOptions& options,
                              const Evaluator& evaluator) {
  PhaseCalibration r;
  r.name = target.name;
  r.E_target = target.E;
  r.nu_target = target.nu;
  r.gap_requested = options.gap_ratio;
  r.gap_mode = to_string(options.gap_mode);
  r.coordination_target = options.gap_mode == GapMode::coordination ? options.coordination : 0.0;
  // 0 for "free": the free-gap rule chose the gap, no E*/E was imposed.
  r.modulus_ratio = options.gap_mode == GapMode::free ? options.modulus_ratio : 0.0;
  r.K_min = options.K_min;
  r.K_max = options.K_max;
  r.gap_min = options.gap_min;
  r.gap_max = options.gap_max;
  r.nu_tolerance = options.nu_tolerance;
  r.E_tolerance = options.E_tolerance;
  r.interface_rule = options.interface_rule;
  r.solver_tolerance = evaluator.options().solver_tolerance;
  r.code_version = DEM_VERSION;
  return r;
}

void record_verification(PhaseCalibration& r, const Evaluation& v, const Evaluator& evaluator) {
  r.material = v.point.material;
  r.gap_ratio = v.point.gap_ratio;
  r.E = v.E;
  r.nu = v.nu;
  r.G = v.G;
  r.E_error = (v.E - r.E_target) / r.E_target;
  r.nu_error = v.nu - r.nu_target;
  r.coordination = v.coordination;
  r.C = v.C;
  r.is_converged = std::abs(r.nu_error) <= r.nu_tolerance && std::abs(r.E_error) <= r.E_tolerance;
  r.law = evaluator.options().law;
  const PackingSource& source = evaluator.packing_source();
  r.packing.spec = source.spec();
  r.packing.origin = source.origin() == PackingOrigin::file     ? "file"
                     : source.origin() == PackingOrigin::memory ? "memory"
                                                                : "generated";
  if (r.packing.origin != "generated") {
    r.packing.file = source.path();
    r.packing.content_hash = source.content_hash();
  }
  r.date = utc_now();
}

std::string to_string(GapMode mode) {
  switch (mode) {
    case GapMode::fixed:
      return "fixed";
    case GapMode::free:
      return "free";
    case GapMode::coordination:
      return "coordination";
  }
  return "unknown";
}

PhaseCalibration calibrate_phase(const CalibrationTarget& target, const CalibrationOptions& options,
                                 Evaluator& evaluator, const Progress& progress) {
  check_calibration(target, options);
  // Other laws install by their own rule (interactionDetectionFactor, rmin/rmax): no gap to move.
  const bool is_flat_joint = evaluator.options().law.name == ContactLawName::flat_joint;
  if (!is_flat_joint && options.gap_mode != GapMode::fixed) {
    throw InputError("phase " + target.name + ": gap mode \"" + to_string(options.gap_mode) +
                     "\" needs the flat_joint law; law " +
                     dem::to_string(evaluator.options().law.name) +
                     " bonds by its own installation rule (use the fixed gap mode)");
  }
  const auto start = std::chrono::steady_clock::now();
  const EvaluatorStats before = evaluator.stats();
  Context c{target, options, evaluator, progress, 0, 0.0, 0.0, {}};
  c.tol_nu = options.search_fraction * options.nu_tolerance;
  c.tol_E = options.search_fraction * options.E_tolerance;
  PhaseCalibration r = phase_record(target, options, evaluator);

  std::optional<Evaluation> found;  // the normal run whose K* and gap are the answer
  auto refuse = [&](const GapSearch& s) {
    throw InputError(fmt("phase %s: target nu = %.5g is out of reach: %s", target.name.c_str(),
                         target.nu, range_text(s).c_str()));
  };
  try {
    if (options.gap_mode == GapMode::free && options.modulus_ratio > 0.0) {
      // Start on the nu curve of the given gap (moved first if the target is out of reach).
      GapSearch s =
          search_at_gap(c, std::clamp(options.gap_ratio, options.gap_min, options.gap_max));
      if (!s.is_reachable) s = search_at_gap(c, move_gap(c, s));
      if (!s.is_reachable) refuse(s);
      const Evaluation close = free_search(c, s);
      // nu exactly, at the gap found (continuous in K*); it also brackets the range there.
      GapSearch final_search = search_at_gap(c, close.point.gap_ratio);
      if (!final_search.is_found) refuse(final_search);
      found = final_search.best;
      record_reach(r, final_search);
      const double ratio = found->point.material.E_star / found->E;  // E*/E_target after scaling
      if (std::abs(ratio / options.modulus_ratio - 1.0) > options.modulus_ratio_tolerance) {
        c.note(
            fmt("E*/E = %.5f misses the requested %g by more than %g (the gap moves nu and E "
                "in steps on this cell)",
                ratio, options.modulus_ratio, options.modulus_ratio_tolerance));
      }
    } else {
      double gap = options.gap_ratio;
      if (options.gap_mode == GapMode::coordination) {
        const CoordinationGap g = cached_gap_for_coordination(evaluator, options.coordination,
                                                              options.gap_min, options.gap_max);
        c.note(fmt("coordination number %.4f at gap ratio %.6g (target %.4f)", g.coordination,
                   g.gap_ratio, options.coordination));
        gap = g.gap_ratio;
      }
      if (options.gap_mode == GapMode::free) {
        gap = std::clamp(options.gap_ratio, options.gap_min, options.gap_max);
      }
      GapSearch s = search_at_gap(c, gap);
      if (!s.is_reachable) {
        if (!is_flat_joint) {  // the other laws install bonds by their own rule: no gap to move
          throw InputError(fmt("phase %s: target nu = %.5g is out of reach: %s",
                               target.name.c_str(), target.nu, range_text(s).c_str()));
        }
        const bool is_move_allowed =
            options.gap_mode == GapMode::free ||
            (options.gap_mode == GapMode::fixed && options.is_gap_move_allowed);
        // The gap that would reach it (move_gap refuses, quoting the whole box, if none does).
        const double moved = move_gap(c, s);
        if (!is_move_allowed) {
          throw InputError(
              fmt("phase %s: target nu = %.5g is out of reach: %s; it is reachable "
                  "at gap ratio %.4g (%s)",
                  target.name.c_str(), target.nu, range_text(s).c_str(), moved,
                  box_range_text(c).c_str()));
        }
        s = search_at_gap(c, moved);
        if (options.gap_mode == GapMode::fixed) r.gap_mode = "moved";
        if (!s.is_reachable) refuse(s);  // only if nu is not monotonic in the gap near the bound
      }
      record_reach(r, s);
      found = s.best;
      if (!s.is_found) c.note("K* search used up the evaluation budget");
    }
  } catch (const BudgetExhausted&) {
    c.note("evaluation budget used up during the search");
  }
  if (!found) {
    throw NumericalError("phase " + target.name + ": the search made no usable evaluation");
  }
  // E* in closed form: E is proportional to E*, so E* = E_target E*_run / E_run.
  const double K_star = found->point.material.K_star;
  const double gap = found->point.gap_ratio;
  double E_star = target.E * found->point.material.E_star / found->E;
  Evaluation v;
  for (int attempt = 0; attempt < 3; ++attempt) {  // at least one verification run
    v = c.probe(K_star, gap, LoadCases::all, E_star);
    if (std::abs(v.E - target.E) <= c.tol_E * target.E) break;
    E_star *= target.E / v.E;  // the normal block of the search and the full solve differ slightly
  }

  record_verification(r, v, evaluator);
  const EvaluatorStats& after = evaluator.stats();
  r.evaluations = c.evaluations;
  r.computed = static_cast<int>(after.computed - before.computed);
  r.cache_hits = static_cast<int>(after.cache_hits - before.cache_hits);
  r.wall_seconds = seconds_since(start);
  c.note(
      fmt("%s: E* = %.6g GPa, K* = %.6g, gap %.4g, Z = %.4f; E = %.6g GPa, nu = %.6f, "
          "G = %.6g GPa; %d evaluations (%d computed), %.2f s",
          r.is_converged ? "calibrated" : "NOT within tolerance", E_star / 1e9, K_star, gap,
          r.coordination, r.E / 1e9, r.nu, r.G / 1e9, r.evaluations, r.computed, r.wall_seconds));
  return r;
}

}  // namespace dem::calibrate
