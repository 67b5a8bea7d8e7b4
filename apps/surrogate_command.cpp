// dempc surrogate build|show: the (K*, gap) -> (nu, E/E*, G/E*, Z) surrogate of a packing.
// SPDX-License-Identifier: MIT
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/evaluation_options.hpp"
#include "apps/plot_reach.hpp"
#include "apps/surrogate_options.hpp"
#include "core/error.hpp"
#include "farm/rank_farm.hpp"
#include "surrogate/input_space.hpp"

namespace dem::app {
namespace {

struct BuildOptions {
  EvaluationChoice evaluation;
  SurrogateChoice surrogate;
};

struct ShowOptions {
  std::string path;
  double K_star = 0.0;
  double gap = 0.0;
  std::string plot;  ///< reachability map SVG
};

void build(const BuildOptions& o) {
  const calibrate::EvaluatorOptions eval_options = evaluator_options(o.evaluation);
  calibrate::EvaluatorPool pool(packing_source(o.evaluation), eval_options,
                                job_count(o.surrogate));
  const std::string path = surrogate_path(o.surrogate, cache_folder(o.evaluation), pool);
  bool is_built = false;
  const calibrate::PhaseSurrogate s = calibrate::obtain_phase_surrogate(
      pool, o.surrogate.design, path, o.surrogate.is_rebuild, pool.progress(), &is_built);
  if (!farm::is_writer()) return;  // rank 0 reports for the job
  print_surrogate_report(s, std::cerr);
  const calibrate::EvaluatorStats stats = pool.stats();
  const std::string of_ranks =
      farm::size() > 1 ? " on rank 0 of " + std::to_string(farm::size()) : std::string();
  std::fprintf(stderr, "%s %s: %zu DEM evaluations (%zu computed, %zu from cache)%s\n",
               is_built ? "built" : "already built:", path.c_str(), stats.evaluations,
               stats.computed, stats.cache_hits, of_ranks.c_str());
  std::cout << path << "\n";
}

void show(const ShowOptions& o, CLI::App* cmd) {
  const calibrate::PhaseSurrogate s = calibrate::load_phase_surrogate(o.path);
  std::cout << "packing: " << s.packing_identity() << "\nsolver tolerance: " << s.solver_tolerance()
            << ", lambda: " << s.radius_factor() << "\n";
  print_surrogate_report(s, std::cout);
  if (!o.plot.empty()) {
    write_reach_plot(s, o.plot);
    std::cout << "reachability map: " << o.plot << "\n";
  }
  const bool has_K = cmd->count("--K") > 0, has_gap = cmd->count("--gap") > 0;
  if (has_K != has_gap) throw InputError("--K and --gap go together");
  if (!has_K) return;
  try {
    const calibrate::SurrogatePrediction p = s.predict(o.K_star, o.gap);
    std::printf("at K* = %g, gap ratio %g: nu = %.6f, E/E* = %.6f, G/E* = %.6f, Z = %.4f "
                "(lab-test means)\n",
                o.K_star, o.gap, p.nu, p.E_ratio, p.G_ratio, p.coordination);
  } catch (const surrogate::OutOfDomain& e) {
    throw InputError(e.what());
  }
}

}  // namespace

void add_surrogate_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "surrogate", "Build or inspect the surrogate (K*, gap) -> (nu, E/E*, G/E*, Z) of a packing");
  cmd->require_subcommand(1);

  auto b = std::make_shared<BuildOptions>();
  CLI::App* build_cmd = cmd->add_subcommand("build", "Evaluate the design by DEM and fit it");
  add_evaluation_options(build_cmd, b->evaluation);
  add_surrogate_options(build_cmd, b->surrogate);
  build_cmd
      ->add_option("--node-gap", b->surrogate.design.node_gap,
                   "With --gap-nodes: a gap that is a node (batch's --gap; default 0.4) [-]")
      ->capture_default_str();
  build_cmd->callback([b]() { build(*b); });

  auto s = std::make_shared<ShowOptions>();
  CLI::App* show_cmd = cmd->add_subcommand("show", "Print a surrogate's domain and fit errors");
  show_cmd->add_option("file", s->path, "Surrogate file")->required()->check(CLI::ExistingFile);
  show_cmd->add_option("--K", s->K_star, "Also predict at this K* [-]");
  show_cmd->add_option("--gap", s->gap, "... and this gap ratio (of the mean radius) [-]");
  show_cmd->add_option("--plot", s->plot,
                       "Draw the reachability map: nu over (K*, gap) with nu and coordination "
                       "contours, as this SVG file (needs gnuplot)");
  show_cmd->callback([s, show_cmd]() { show(*s, show_cmd); });
}

}  // namespace dem::app
