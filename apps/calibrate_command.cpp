// dempc calibrate: local bond parameters (E*, K*, gap) of phases from their apparent E and nu.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/error_study.hpp"
#include "apps/evaluation_options.hpp"
#include "apps/phase_report.hpp"
#include "apps/preflight.hpp"
#include "apps/range_check.hpp"
#include "calibrate/calibration_run.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"
#include "core/network/bond_network.hpp"

namespace dem::app {
namespace {

struct CalibrateOptions {
  std::string name;
  double E = 0.0, nu = 0.0;
  EvaluationChoice evaluation;
  double gap = BondingOptions{}.gap_ratio;
  bool is_free_gap = false;
  double coordination = 0.0;
  double modulus_ratio = 0.0;  ///< 0: not imposed (the free-gap rule)
  double K_max = calibrate::CalibrationOptions{}.K_max;
  bool is_gap_kept = false;
  std::string table;
  std::string phases;
  std::string out;
  std::string target_error, error_bench;  ///< --target-error: N and tolerance from a saved bench
};

void run(const CalibrateOptions& o, CLI::App* cmd) {
  const auto start = std::chrono::steady_clock::now();
  // --target-error: N and solver tolerance of the cheapest glass-cell setting of the saved error
  // bench within the target, the error in E and nu that calibrated local parameters carry to a
  // converged (large) cell.
  EvaluationChoice evaluation = o.evaluation;
  TargetSetting target;
  if (!o.target_error.empty()) {
    target = pick_for_target(o.target_error, "--target-error", o.error_bench,
                             {"glass", "static", ""}, ErrorMeasure::E_nu);
    evaluation.particles = target.particles;
    evaluation.solver_tolerance = target.tolerance;
    std::cerr << target.line << "\n";
  }
  std::vector<calibrate::PhaseTarget> phases;
  if (!o.phases.empty()) {
    if (cmd->count("--name") || cmd->count("--E") || cmd->count("--nu")) {
      throw InputError("--phases replaces --name, --E and --nu; give one or the other");
    }
    phases = calibrate::load_phase_targets(o.phases);
    for (std::size_t k = 0; k < phases.size(); ++k) {
      if (phases[k].law) {
        throw InputError(o.phases + ": phases[" + std::to_string(k) +
                         "].law: a per-phase law is read by `dempc batch`; calibrate --phases "
                         "calibrates every phase under --law");
      }
    }
  } else {
    if (o.name.empty() || !cmd->count("--E") || !cmd->count("--nu")) {
      throw InputError("calibrate needs --name, --E [Pa] and --nu, or --phases FILE");
    }
    phases.push_back({{o.name, o.E, o.nu}, {}, {}, false, {}, {}});
  }
  // Every input and output checked before the first DEM run.
  require_valid_table(o.table, "--table");
  require_writable_file(o.out, "--out");

  calibrate::CalibrationOptions base;
  base.gap_ratio = o.gap;
  base.modulus_ratio = o.modulus_ratio;
  base.K_max = o.K_max;
  base.is_gap_move_allowed = !o.is_gap_kept;
  if (o.is_free_gap) base.gap_mode = calibrate::GapMode::free;
  if (cmd->count("--coordination")) {
    base.gap_mode = calibrate::GapMode::coordination;
    base.coordination = o.coordination;
  }

  const calibrate::EvaluatorOptions eval_options = evaluator_options(evaluation);
  const calibrate::Progress& progress = eval_options.progress;
  calibrate::Evaluator evaluator(packing_source(evaluation), eval_options);

  const calibrate::CalibrationRun result =
      calibrate::calibrate_phases(phases, base, evaluator, o.table, progress);

  for (const calibrate::PhaseFailure& f : result.failures) {
    if (phases.size() > 1) std::cerr << "error: " << f.error << "\n";
  }
  // Nothing calibrated: the error is the answer (main prints it), and nothing is written.
  if (result.phases.empty() && phases.size() == 1) throw InputError(result.failures[0].error);
  if (result.phases.empty()) throw InputError("no phase could be calibrated");

  using ordered = nlohmann::ordered_json;
  ordered summary = {{"format", "dempc-calibrate-summary"}, {"version", 1}, {"units", "SI"}};
  summary["phases"] = ordered::array();
  for (const calibrate::PhaseCalibration& p : result.phases) {
    summary["phases"].push_back(ordered::parse(calibrate::phase_calibration_json(p)));
  }
  summary["failed"] = ordered::array();
  for (const calibrate::PhaseFailure& f : result.failures) {
    summary["failed"].push_back({{"name", f.name}, {"error", f.error}});
  }
  if (target.particles > 0) {
    summary["target_error"] = {{"target", target.target},
                               {"particles", target.particles},
                               {"solver_tolerance", target.tolerance},
                               {"why", target.line}};
  }
  summary["table"] = result.is_table_written ? ordered(o.table) : ordered(nullptr);
  const calibrate::EvaluatorStats& stats = evaluator.stats();
  summary["evaluations"] = {{"requested", stats.evaluations},
                            {"computed", stats.computed},
                            {"cache_hits", stats.cache_hits},
                            {"seconds_computing", stats.seconds_computing}};
  if (calibrate::RunCache* cache = evaluator.cache()) {
    // Counts of every cache entry this process touched: evaluations, packings, gaps.
    const calibrate::CacheStats& c = cache->stats();
    summary["cache"] = {{"path", cache->path()},
                        {"hits", c.hits},
                        {"misses", c.misses},
                        {"waited_for_other_process", c.waits},
                        {"corrupted_replaced", c.corrupted}};
  } else {
    summary["cache"] = nullptr;
  }
  const calibrate::PackingSource& source = evaluator.packing_source();
  summary["packing"] = {{"identity", source.identity()},
                        {"obtained", source.is_loaded() ? calibrate::to_string(source.origin())
                                                        : std::string("not needed (all cached)")},
                        {"seconds", source.seconds()}};
  summary["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string text = summary.dump(2) + "\n";
  if (o.out.empty() || o.out == "-") {
    std::cout << text;
  } else {
    write_file_atomically(o.out, text);
  }

  for (const calibrate::PhaseCalibration& p : result.phases) print_phase(p, std::cerr);
  if (calibrate::RunCache* cache = evaluator.cache()) {
    std::cerr << "cache " << cache->path() << ": " << cache->stats().hits << " hits, "
              << cache->stats().misses << " misses\n";
  }
  if (!o.table.empty()) {
    std::cerr << (result.is_table_written ? "table written: "
                                          : "table not written (no phase within tolerance): ")
              << o.table << "\n";
  }
  if (!result.failures.empty()) {
    throw InputError(std::to_string(result.failures.size()) + " of " +
                     std::to_string(phases.size()) + " phases could not be calibrated");
  }
  if (!result.is_complete()) {
    throw NumericalError("a phase missed its tolerance within the evaluation budget");
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Find the local bond parameters (E*, K*, gap) that give a phase its apparent E and nu");
  cmd->add_option("--name", o->name, "Phase name");
  cmd->add_option("--E", o->E, "Target apparent Young's modulus [Pa], e.g. 78e9")
      ->check(in_range(ranges::kYoungModulus));
  cmd->add_option("--nu", o->nu, "Target apparent Poisson ratio [-]")
      ->check(in_range(ranges::kPoissonRatio));
  cmd->add_option("--phases", o->phases,
                  "Phases file (dempc-phases JSON) instead of --name/--E/--nu")
      ->check(CLI::ExistingFile);
  add_evaluation_options(cmd, o->evaluation);
  cmd->add_option("--target-error", o->target_error,
                  "Pick --particles and --solver-tolerance from the saved error bench: the "
                  "cheapest glass-cell setting whose error in E and nu is at most this, e.g. "
                  "0.5% or 0.005")
      ->excludes("--particles")
      ->excludes("--solver-tolerance")
      ->excludes("--packing");
  add_error_bench_option(cmd, o->error_bench);
  auto* gap = cmd->add_option("--gap", o->gap, "Bonding gap / MEAN sphere radius [-]")
                  ->capture_default_str()
                  ->check(in_range(ranges::kGapRatio));
  auto* free_gap = cmd->add_flag(
      "--free-gap", o->is_free_gap,
      "Fit the gap too: the given (default) gap if nu is reachable there, else the gap nearest "
      "to it that reaches nu with K* <= --K-max (for a high nu: the largest such gap)");
  auto* coordination = cmd->add_option("--coordination", o->coordination,
                                       "Choose the gap that gives this coordination number")
                          ->check(in_range(ranges::kCoordination));
  gap->excludes(free_gap)->excludes(coordination);
  free_gap->excludes(coordination);
  cmd->add_option("--modulus-ratio", o->modulus_ratio,
                  "With --free-gap: impose E* = (this) * E instead of the gap rule [-]")
      ->check(in_range(ranges::kModulusRatio));
  cmd->add_option("--K-max", o->K_max,
                  "Upper end of the K* = k_n/k_s box [-]; a lower bound makes --free-gap pick a "
                  "smaller gap for a high nu")
      ->capture_default_str()
      ->check(in_range(ranges::kStiffnessRatio));
  cmd->add_flag("--keep-gap", o->is_gap_kept,
                "Refuse a target out of reach at the given gap instead of moving the gap");
  cmd->add_option("--table", o->table, "Calibration table to add the phases to (JSON)");
  cmd->add_option("--out,-o", o->out, "Summary JSON file (default: stdout)");
  cmd->callback([o, cmd]() { run(*o, cmd); });
}

}  // namespace dem::app
