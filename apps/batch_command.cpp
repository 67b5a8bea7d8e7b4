// dempc batch: local parameters of many phases at once, from the packing's surrogate, each
// verified by DEM.
// SPDX-License-Identifier: MIT
#include <algorithm>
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

// The phases of one contact law (a phase's own "law", else --law): each law has its surrogate.
struct LawGroup {
  ContactLaw law;
  std::vector<calibrate::PhaseTarget> phases;
  std::vector<std::size_t> index;  // of each phase in the phases file
};

std::vector<LawGroup> group_by_law(const std::vector<calibrate::PhaseTarget>& phases,
                                   const ContactLaw& command_line_law) {
  std::vector<LawGroup> groups;
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const ContactLaw& law = phases[i].law ? *phases[i].law : command_line_law;
    auto group = std::find_if(groups.begin(), groups.end(), [&](const LawGroup& g) {
      return key_text(g.law) == key_text(law);
    });
    if (group == groups.end()) group = groups.insert(groups.end(), LawGroup{law, {}, {}});
    group->phases.push_back(phases[i]);
    group->index.push_back(i);
  }
  return groups;
}

// "built" or "loaded" for each surrogate, in law order.
std::string built_or_loaded(const ordered& summaries) {
  std::string text;
  for (const ordered& s : summaries) {
    if (!text.empty()) text += ", ";
    text += s["built_now"].get<bool>() ? "built" : "loaded";
  }
  return text;
}

void run(const BatchCommandOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<calibrate::PhaseTarget> phases = calibrate::load_phase_targets(o.phases);
  // Every input and output checked before the surrogate or any DEM run (a corrupt table used to
  // be found at the final merge, after the surrogate file had been written).
  require_valid_table(o.table, "--table");
  require_writable_file(o.out, "--out");
  const calibrate::EvaluatorOptions eval_options = evaluator_options(o.evaluation);
  const std::vector<LawGroup> groups = group_by_law(phases, eval_options.law);
  if (groups.size() > 1 && !o.surrogate.path.empty()) {
    throw InputError("--surrogate names one file, but the phases use " +
                     std::to_string(groups.size()) +
                     " contact laws (one surrogate each): leave --surrogate out");
  }
  const std::string folder = o.table.empty()
                                 ? cache_folder(o.evaluation)
                                 : std::filesystem::path(o.table).parent_path().string();
  SurrogateChoice choice = o.surrogate;
  choice.design.node_gap = o.gap;  // the batch's default gap is a node of a gap-node surrogate
  calibrate::BatchOptions options;
  options.base.gap_ratio = o.gap;
  options.base.radius_factor = o.surrogate.design.radius_factor;
  options.max_dem_runs = o.max_dem_runs;

  // One law: its phases go straight into the table. Several: each law's phases are designed on
  // its own surrogate and the table is merged once at the end, in the phases file's order.
  const bool is_one_law = groups.size() == 1;
  calibrate::BatchRun result;
  result.phases.resize(phases.size());
  std::vector<calibrate::PhaseSurrogate> surrogates;
  ordered surrogate_summaries = ordered::array();
  double seconds_surrogate = 0.0, seconds_design = 0.0;
  for (const LawGroup& group : groups) {
    const auto group_start = std::chrono::steady_clock::now();
    calibrate::EvaluatorOptions group_options = eval_options;
    group_options.law = group.law;
    calibrate::EvaluatorPool pool(packing_source(o.evaluation), group_options,
                                  job_count(o.surrogate));
    const std::string path = surrogate_path(choice, folder.empty() ? "." : folder, pool);
    bool is_built = false;
    surrogates.push_back(calibrate::obtain_phase_surrogate(
        pool, choice.design, path, choice.is_rebuild, pool.progress(), &is_built));
    ordered summary = surrogate_summary(surrogates.back(), path, is_built);
    if (!is_one_law) summary["law"] = key_text(group.law);
    surrogate_summaries.push_back(summary);
    const auto design_start = std::chrono::steady_clock::now();
    seconds_surrogate +=
        std::chrono::duration<double>(design_start - (is_one_law ? start : group_start)).count();
    const calibrate::BatchRun group_run = calibrate::design_phases(
        group.phases, options, surrogates.back(), pool, is_one_law ? o.table : "",
        pool.progress());
    seconds_design +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - design_start).count();
    for (std::size_t k = 0; k < group.index.size(); ++k)
      result.phases[group.index[k]] = group_run.phases[k];
    result.is_table_written = group_run.is_table_written;
  }
  if (!is_one_law && !o.table.empty()) {
    std::vector<calibrate::PhaseCalibration> to_write;
    for (const calibrate::BatchPhase& p : result.phases)
      if (p.calibration && p.calibration->is_converged) to_write.push_back(*p.calibration);
    if (!to_write.empty()) {
      if (farm::is_writer()) calibrate::merge_into_table_file(o.table, to_write);
      result.is_table_written = true;
    }
  }

  ordered summary = {{"format", "dempc-batch-summary"}, {"version", 1}, {"units", "SI"}};
  // One law: its surrogate's summary; several: one per law, each naming its law.
  summary["surrogate"] = is_one_law ? surrogate_summaries[0] : surrogate_summaries;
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
    for (const calibrate::PhaseSurrogate& surrogate : surrogates)
      print_surrogate_report(surrogate, std::cerr);
    for (const calibrate::BatchPhase& p : result.phases) {
      if (p.calibration) {
        std::cerr << "[" << p.method << "] ";
        print_phase(*p.calibration, std::cerr);
      } else {
        std::cerr << "FAILED " << p.name << ": " << p.error << "\n";
      }
    }
    std::fprintf(stderr, "batch: %zu phases, %zu failed; surrogate%s %.2f s (%s), design %.2f s\n",
                 result.phases.size(), failed, is_one_law ? "" : "s", seconds_surrogate,
                 built_or_loaded(surrogate_summaries).c_str(), seconds_design);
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
