// dempc batch: local parameters of many phases at once, from the packing's surrogate, each
// verified by DEM.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/evaluation_options.hpp"
#include "apps/phase_report.hpp"
#include "apps/preflight.hpp"
#include "apps/range_check.hpp"
#include "apps/surrogate_options.hpp"
#include "calibrate/batch_design.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"
#include "core/network/bond_network.hpp"
#include "farm/rank_farm.hpp"

namespace dem::app {
namespace {

struct BatchCommandOptions {
  std::string phases;
  std::string table;
  EvaluationChoice evaluation;
  SurrogateChoice surrogate;
  double gap = BondingOptions{}.gap_ratio;
  int max_dem_runs = 4;
  std::string out;
};

using ordered = nlohmann::ordered_json;

// A gap-node surrogate: its nodes, and per output the largest leave-one-out errors over them.
ordered node_summary(const calibrate::PhaseSurrogate& s, const std::string& path, bool is_built) {
  const surrogate::NodeModel& nodes = s.node_model();
  ordered outputs = ordered::array();
  for (std::size_t k = 0; k < nodes.output_names().size(); ++k) {
    ordered per_node = ordered::array();
    for (std::size_t i = 0; i < nodes.node_count(); ++i) {
      per_node.push_back(nodes.model(i).report().outputs[k].cv_max_abs_error);
    }
    outputs.push_back({{"name", nodes.output_names()[k]},
                       {"cv_max_abs_error", nodes.max_cv_error(k)},
                       {"cv_max_abs_error_per_node", per_node}});
  }
  return {{"path", path},
          {"built_now", is_built},
          {"build_seconds", std::stod(nodes.metadata().at("build_seconds"))},
          {"form", "gap nodes: answers only at the node gaps"},
          {"gap_nodes", nodes.nodes()},
          {"K_samples_per_node", nodes.model(0).report().sample_count},
          {"cross_validation", "leave-one-out per node"},
          {"K_star_range", {s.K_min(), s.K_max()}},
          {"outputs", outputs},
          {"note", "ln_ outputs: the absolute error of ln(E/E*) is the relative error of E/E*"}};
}

ordered surrogate_summary(const calibrate::PhaseSurrogate& s, const std::string& path,
                          bool is_built) {
  if (s.has_gap_nodes()) return node_summary(s, path, is_built);
  const surrogate::FitReport& r = s.model().report();
  ordered outputs = ordered::array();
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    outputs.push_back({{"name", s.model().output_names()[k]},
                       {"degree", r.outputs[k].degree},
                       {"cv_rms", r.outputs[k].cv_rms},
                       {"cv_max_abs_error", r.outputs[k].cv_max_abs_error}});
  }
  const auto& metadata = s.model().metadata();
  return {{"path", path},
          {"built_now", is_built},
          {"build_seconds", std::stod(metadata.at("build_seconds"))},
          {"samples", r.sample_count},
          {"folds", r.folds},
          {"K_star_range", {s.K_min(), s.K_max()}},
          {"gap_ratio_range", {s.gap_min(), s.gap_max()}},
          {"outputs", outputs},
          {"note", "ln_ outputs: the absolute error of ln(E/E*) is the relative error of E/E*"}};
}

void run(const BatchCommandOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<calibrate::PhaseTarget> phases = calibrate::load_phase_targets(o.phases);
  // Every input and output checked before the surrogate or any DEM run (a corrupt table used to
  // be found at the final merge, after the surrogate file had been written).
  require_valid_table(o.table, "--table");
  require_writable_file(o.out, "--out");
  const calibrate::EvaluatorOptions eval_options = evaluator_options(o.evaluation);
  calibrate::EvaluatorPool pool(packing_source(o.evaluation), eval_options, job_count(o.surrogate));
  const std::string folder = o.table.empty()
                                 ? cache_folder(o.evaluation)
                                 : std::filesystem::path(o.table).parent_path().string();
  SurrogateChoice choice = o.surrogate;
  choice.design.node_gap = o.gap;  // the batch's default gap is a node of a gap-node surrogate
  const std::string path = surrogate_path(choice, folder.empty() ? "." : folder, pool);
  bool is_built = false;
  const calibrate::PhaseSurrogate surrogate = calibrate::obtain_phase_surrogate(
      pool, choice.design, path, choice.is_rebuild, pool.progress(), &is_built);
  const double seconds_surrogate =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  calibrate::BatchOptions options;
  options.base.gap_ratio = o.gap;
  options.base.radius_factor = o.surrogate.design.radius_factor;
  options.max_dem_runs = o.max_dem_runs;
  const auto design_start = std::chrono::steady_clock::now();
  const calibrate::BatchRun result =
      calibrate::design_phases(phases, options, surrogate, pool, o.table, pool.progress());
  const double seconds_design =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - design_start).count();

  ordered summary = {{"format", "dempc-batch-summary"}, {"version", 1}, {"units", "SI"}};
  summary["surrogate"] = surrogate_summary(surrogate, path, is_built);
  summary["phases"] = ordered::array();
  summary["failed"] = ordered::array();
  std::size_t failed = 0;
  for (const calibrate::BatchPhase& p : result.phases) {
    if (!p.calibration) {
      summary["failed"].push_back({{"name", p.name}, {"error", p.error}});
      ++failed;
      continue;
    }
    summary["phases"].push_back(
        {{"name", p.name},
         {"method", p.method},
         {"dem_runs", p.dem_runs},
         {"seconds", p.seconds},
         {"surrogate_answer",
          {{"K_star", p.surrogate_K_star},
           {"gap_ratio", p.surrogate_gap_ratio},
           {"E_star", p.surrogate_E_star},
           {"nu_error_of_first_run", p.surrogate_nu_miss}}},
         {"calibration", ordered::parse(calibrate::phase_calibration_json(*p.calibration))}});
  }
  summary["table"] = result.is_table_written ? ordered(o.table) : ordered(nullptr);
  summary["seconds"] = {
      {"surrogate", seconds_surrogate},
      {"design", seconds_design},
      {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  const std::string text = summary.dump(2) + "\n";
  if (o.out.empty() || o.out == "-") {
    std::cout << text;
  } else if (farm::is_writer()) {
    write_file_atomically(o.out, text);
  }

  if (farm::is_writer()) {  // the report of the job, once
    print_surrogate_report(surrogate, std::cerr);
    for (const calibrate::BatchPhase& p : result.phases) {
      if (p.calibration) {
        std::cerr << "[" << p.method << "] ";
        print_phase(*p.calibration, std::cerr);
      } else {
        std::cerr << "FAILED " << p.name << ": " << p.error << "\n";
      }
    }
    std::fprintf(stderr, "batch: %zu phases, %zu failed; surrogate %.2f s (%s), design %.2f s\n",
                 result.phases.size(), failed, seconds_surrogate, is_built ? "built" : "loaded",
                 seconds_design);
    if (!o.table.empty()) {
      std::cerr << (result.is_table_written ? "table written: "
                                            : "table not written (no phase within tolerance): ")
                << o.table << "\n";
    }
  }
  if (failed > 0) {
    throw InputError(std::to_string(failed) + " of " + std::to_string(result.phases.size()) +
                     " phases could not be designed (see \"failed\")");
  }
  if (!result.is_complete()) throw NumericalError("a phase missed its tolerance");
}

}  // namespace

void add_batch_command(CLI::App& app) {
  auto o = std::make_shared<BatchCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Design the local parameters of many phases from the packing's surrogate, verified by DEM");
  cmd->add_option("phases", o->phases, "Phases file (dempc-phases JSON: name, E [Pa], nu, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--table", o->table, "Calibration table to add the designed phases to (JSON)");
  cmd->add_option("--gap", o->gap,
                  "Bonding gap / MEAN sphere radius for phases that choose none [-]")
      ->capture_default_str()
      ->check(in_range(ranges::kGapRatio));
  cmd->add_option("--max-dem-runs", o->max_dem_runs,
                  "Surrogate-guided DEM runs per phase before the calibrator takes over")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  add_evaluation_options(cmd, o->evaluation);
  add_surrogate_options(cmd, o->surrogate);
  cmd->add_option("--out,-o", o->out, "Summary JSON file (default: stdout)");
  cmd->callback([o]() { run(*o); });
}

}  // namespace dem::app
