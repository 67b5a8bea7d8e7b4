// Surrogate design and file options, and the fit report.
// SPDX-License-Identifier: MIT
#include "apps/surrogate_options.hpp"

#include <cmath>
#include <cstdio>

#include "apps/range_check.hpp"
#include "core/io/value_range.hpp"
#include "core/parallel.hpp"

namespace dem::app {

void add_surrogate_options(CLI::App* cmd, SurrogateChoice& choice) {
  cmd->add_option("--samples", choice.design.samples,
                  "DEM evaluations of the surrogate's design (box corners + Sobol' points)")
      ->capture_default_str()
      ->check(CLI::Range(16, 4096));
  cmd->add_option("--max-degree", choice.design.max_degree,
                  "Highest polynomial degree cross-validation may choose")
      ->capture_default_str()
      ->check(CLI::Range(1, 12));
  cmd->add_option_function<std::vector<double>>(
         "--surrogate-K",
         [&choice](const std::vector<double>& v) {
           choice.design.K_min = v[0];
           choice.design.K_max = v[1];
         },
         "K* box of the surrogate's design, sampled in ln K* [-] (default 1 50; the "
         "calibrator's box is 0.2 1e4)")
      ->expected(2)
      ->check(in_range(ranges::kStiffnessRatio));
  cmd->add_option_function<std::vector<double>>(
         "--surrogate-gap",
         [&choice](const std::vector<double>& v) {
           choice.design.gap_min = v[0];
           choice.design.gap_max = v[1];
         },
         "Gap ratio box of the surrogate's design, of the mean radius [-] (default 0.2 0.8)")
      ->expected(2)
      ->check(in_range(ranges::kGapRatio));
  cmd->add_option("--gap-nodes", choice.design.gap_nodes,
                  "Build a gap-node surrogate: a fit in ln K* at each of this many gaps (for "
                  "wide boxes; it answers only at its nodes); 0 = one polynomial")
      ->check(CLI::Range(2, 64));
  cmd->add_option("--node-K-samples", choice.design.node_K_samples,
                  "K* samples per gap node (Chebyshev-Lobatto in ln K*)")
      ->capture_default_str()
      ->check(CLI::Range(4, 64));
  cmd->add_option("--surrogate", choice.path,
                  "Surrogate file (default: surrogates/<hash>.json next to the table or cache)");
  cmd->add_flag("--rebuild-surrogate", choice.is_rebuild,
                "Build the surrogate even if its file exists");
  cmd->add_option("--jobs", choice.jobs, "Parallel DEM evaluations (default: one per thread)")
      ->check(CLI::Range(1, 256));
}

std::string surrogate_path(const SurrogateChoice& choice, const std::string& folder,
                           const calibrate::EvaluatorPool& pool) {
  if (!choice.path.empty()) return choice.path;
  const calibrate::Evaluator& e = pool.primary();
  return calibrate::phase_surrogate_path(folder, e.packing_source().identity(),
                                         e.options().solver_tolerance, choice.design,
                                         e.options().law);
}

int job_count(const SurrogateChoice& choice) {
  if (choice.jobs > 0) return choice.jobs;
  return max_threads();
}

namespace {

// Per node: gap, Z, and the leave-one-out max errors of nu and E/E*; then the max over nodes.
void print_node_report(const calibrate::PhaseSurrogate& surrogate, std::ostream& os) {
  const surrogate::NodeModel& nodes = surrogate.node_model();
  const surrogate::FitReport& first = nodes.model(0).report();
  char line[256];
  std::snprintf(line, sizeof line,
                "gap-node surrogate over K* in [%g, %g] (log) at %zu gap nodes in [%g, %g] (of the "
                "mean radius; it answers only at the nodes); %zu K* samples per node, "
                "leave-one-out CV\n",
                surrogate.K_min(), surrogate.K_max(), nodes.node_count(), surrogate.gap_min(),
                surrogate.gap_max(), first.sample_count);
  os << line;
  os << "  gap node   Z        nu CV max (degree)   E/E* CV max (degree)   G/E* CV max (degree)\n";
  for (std::size_t i = 0; i < nodes.node_count(); ++i) {
    const surrogate::PolynomialModel& m = nodes.model(i);
    const auto& o = m.report().outputs;
    const double Z = surrogate.predict(surrogate.K_min(), nodes.nodes()[i]).coordination;
    std::snprintf(line, sizeof line,
                  "  %-8.4g %7.3f   %.2e (%2d)          %.4f %% (%2d)          %.4f %% (%2d)\n",
                  nodes.nodes()[i], Z, o[0].cv_max_abs_error, o[0].degree,
                  100.0 * o[1].cv_max_abs_error, o[1].degree, 100.0 * o[2].cv_max_abs_error,
                  o[2].degree);
    os << line;
  }
  std::snprintf(line, sizeof line,
                "  max over nodes: nu %.2e (absolute), E/E* %.4f %%, G/E* %.4f %% (relative)\n",
                nodes.max_cv_error(0), 100.0 * nodes.max_cv_error(1),
                100.0 * nodes.max_cv_error(2));
  os << line;
}

}  // namespace

void print_surrogate_report(const calibrate::PhaseSurrogate& surrogate, std::ostream& os) {
  if (surrogate.has_gap_nodes()) {
    print_node_report(surrogate, os);
    return;
  }
  const surrogate::PolynomialModel& m = surrogate.model();
  const surrogate::FitReport& r = m.report();
  char line[256];
  std::snprintf(line, sizeof line,
                "surrogate over K* in [%g, %g] (log), gap ratio in [%g, %g] (of the mean radius); "
                "%zu samples, %d-fold CV\n",
                surrogate.K_min(), surrogate.K_max(), surrogate.gap_min(), surrogate.gap_max(),
                r.sample_count, r.folds);
  os << line;
  for (std::size_t k = 0; k < m.output_count(); ++k) {
    const surrogate::OutputReport& o = r.outputs[k];
    const std::string& name = m.output_names()[k];
    // ln outputs: an absolute error of ln(E/E*) is the relative error of E/E*.
    const bool is_log = name.rfind("ln_", 0) == 0;
    if (is_log) {
      std::snprintf(line, sizeof line,
                    "  %-18s degree %d: CV RMS %.3f %%, CV max %.3f %% (relative error of %s)\n",
                    name.c_str(), o.degree, 100.0 * o.cv_rms, 100.0 * o.cv_max_abs_error,
                    name.substr(3).c_str());
    } else {
      std::snprintf(line, sizeof line, "  %-18s degree %d: CV RMS %.2e, CV max %.2e (absolute)\n",
                    name.c_str(), o.degree, o.cv_rms, o.cv_max_abs_error);
    }
    os << line;
  }
}

}  // namespace dem::app
