// dempc bench --peer yade: dempc's exact C as the reference, Yade's damped relaxation per column,
// and dempc's loosest tolerance reaching the same band, timed side by side.
// SPDX-License-Identifier: MIT
#include "apps/peer_bench.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "apps/error_study.hpp"
#include "apps/report.hpp"
#include "apps/sample_builder.hpp"
#include "core/error.hpp"
#include "core/io/scene.hpp"
#include "core/parallel.hpp"
#include "core/timing.hpp"

namespace dem::app {

void add_peer_options(CLI::App* cmd, PeerBenchOptions& o) {
  cmd->add_option("--peer", o.peer,
                  "Run the same network in a peer engine (yade) and print the time ratio at "
                  "equal accuracy; exit 77 if the peer is not installed")
      ->check(CLI::IsMember({"yade"}));
  cmd->add_option("--peer-scene", o.scene, "--peer: scene whose network both engines run")
      ->check(CLI::ExistingFile);
  cmd->add_option("--peer-columns", o.columns, "--peer: Voigt columns of C, 'all' or e.g. 1,4");
  cmd->add_option("--peer-runs", o.runs, "--peer: Yade runs and dempc repeats (medians)")
      ->check(CLI::Range(1, 20));
  cmd->add_option("--peer-out", o.out, "--peer: JSON output file");
  cmd->add_option("--peer-max-difference", o.max_difference,
                  "--peer: fail (exit 3) if a converged entry differs by more than this "
                  "fraction of the largest diagonal entry of C")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--peer-damping", o.yade.damping, "--peer: NewtonIntegrator damping")
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--peer-timestep-safety", o.yade.timestep_safety,
                  "--peer: dt as a fraction of the critical step estimate")
      ->check(CLI::Range(0.01, 2.0));
  cmd->add_option("--peer-density-scaling", o.yade.density_scaling,
                  "--peer: Yade density scaling (true) or glass density (false)");
  cmd->add_option("--peer-avoid-granular-ratcheting", o.yade.avoid_granular_ratcheting,
                  "--peer: ScGeom6D avoidGranularRatcheting (false = dempc's kinematics)");
  cmd->add_option("--peer-max-steps", o.yade.max_steps, "--peer: Yade steps per column at most")
      ->check(CLI::Range(10, 1000000));
  cmd->add_option("--peer-timeout", o.yade.timeout_s, "--peer: Yade process time limit [s]")
      ->check(CLI::Range(1.0, 1e6));
}

namespace {

constexpr const char* kVoigt[6] = {"11", "22", "33", "23", "13", "12"};

std::vector<int> parse_columns(const std::string& text) {
  if (text == "all") return {0, 1, 2, 3, 4, 5};
  std::vector<int> columns;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long k = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || k < 1 || k > 6)
      throw InputError("--peer-columns: '" + item + "' is not a column 1..6 (or 'all')");
    columns.push_back(static_cast<int>(k) - 1);
  }
  if (columns.empty()) throw InputError("--peer-columns: no column given");
  return columns;
}

// dempc at one solver tolerance: C, iterations and median wall times over the repeats.
struct DempcRung {
  double tolerance = 0.0;
  Matrix6d C = Matrix6d::Zero();
  int iterations = 0;
  double bonding_s = 0.0, setup_s = 0.0, solve_s = 0.0;
  double error_c11 = 0.0;      ///< |dC11| / C11 against the reference
  double error_columns = 0.0;  ///< max |dC| over the columns run / max diag C
};

DempcRung dempc_rung(const Sample& sample, double tolerance, int repeats, const Matrix6d& reference,
                     const std::vector<int>& columns) {
  StaticSolverOptions solver;
  solver.tolerance = tolerance;
  std::vector<double> bonding, setup, solve;
  DempcRung rung;
  rung.tolerance = tolerance;
  for (int r = 0; r < repeats; ++r) {
    const Homogenization h = homogenize(sample, solver);
    bonding.push_back(h.seconds_bonding);
    setup.push_back(h.seconds_setup);
    solve.push_back(h.seconds_solve);
    rung.C = h.solution.C;
    rung.iterations = h.solution.iterations;
  }
  rung.bonding_s = median(bonding);
  rung.setup_s = median(setup);
  rung.solve_s = median(solve);
  rung.error_c11 = std::abs(rung.C(0, 0) - reference(0, 0)) / reference(0, 0);
  const double scale = reference.diagonal().maxCoeff();
  for (int k : columns)
    for (int r = 0; r < 6; ++r)
      rung.error_columns =
          std::max(rung.error_columns, std::abs(rung.C(r, k) - reference(r, k)) / scale);
  return rung;
}

// The loosest rung whose error (per `error_of`) is within the band; the tightest if none is.
template <typename ErrorOf>
const DempcRung& loosest_within(const std::vector<DempcRung>& ladder, double band,
                                ErrorOf error_of) {
  for (const DempcRung& rung : ladder)
    if (error_of(rung) <= band) return rung;
  return ladder.back();
}

// Per column, the medians over the runs of Yade's steps and seconds to the band.
struct YadeColumnSummary {
  int column = 0;
  double steps_diagonal = 0, seconds_diagonal = 0, steps_column = 0, seconds_column = 0;
  double seconds_per_step = 0;
  int steps_run = 0;
};

std::vector<YadeColumnSummary> summarise(const std::vector<YadeRun>& runs) {
  std::vector<YadeColumnSummary> out;
  for (std::size_t c = 0; c < runs.front().columns.size(); ++c) {
    std::vector<double> sd, td, sc, tc, ps;
    for (const YadeRun& run : runs) {
      const YadeColumn& col = run.columns[c];
      sd.push_back(col.steps_diagonal);
      td.push_back(col.seconds_diagonal);
      sc.push_back(col.steps_column);
      tc.push_back(col.seconds_column);
      ps.push_back(col.seconds_per_step);
    }
    out.push_back({runs.front().columns[c].column, median(sd), median(td), median(sc), median(tc),
                   median(ps), runs.front().columns[c].steps_run});
  }
  return out;
}

nlohmann::json rung_json(const DempcRung& r, double load_s) {
  return {{"tolerance", r.tolerance}, {"iterations", r.iterations},
          {"bonding_s", r.bonding_s}, {"setup_s", r.setup_s},
          {"solve_s", r.solve_s},     {"total_s", load_s + r.bonding_s + r.setup_s + r.solve_s},
          {"error_C11", r.error_c11}, {"error_columns", r.error_columns}};
}

}  // namespace

void run_peer_bench(const PeerBenchOptions& options) {
  YadeSettings yade = options.yade;
  yade.columns = parse_columns(options.columns);  // bad input is refused before anything runs
  if (find_yade().empty()) {
    std::cerr << "bench --peer yade: yade is not installed (not on PATH, no $DEMPC_YADE); "
                 "install it with .ci/install --peers (Debian 12 package yade 2023.02a). "
                 "Nothing was run.\n";
    std::exit(kPeerUnavailableExit);
  }
  yade.threads = max_threads();  // the same cores as dempc's OpenMP threads

  const auto start = std::chrono::steady_clock::now();
  Scene scene = load_scene(find_data_file(options.scene));
  resolve_calibrated_materials(scene);
  const Sample sample = scene_sample(scene, scene_packing(scene));
  const double load_s = seconds_since(start);
  const std::vector<Bond> bonds =
      build_bonds(sample.packing, sample.phase, sample.materials, sample.bonding);
  const NetworkTopology topology = analyse_topology(sample.packing.x.size(), bonds);
  const PeerNetwork network = peer_network(sample.packing, bonds, topology);

  // The reference: dempc's exact solve (its own error estimate far below the band).
  StaticSolverOptions exact;
  exact.tolerance = 1e-10;
  const Homogenization reference_run = homogenize(sample, bonds, exact);
  const Matrix6d& reference = reference_run.solution.C;
  std::fprintf(stderr, "peer: dempc reference at tolerance 1e-10: %d iterations, C11 %.6g GPa\n",
               reference_run.solution.iterations, reference(0, 0) / 1e9);

  std::vector<DempcRung> ladder;
  for (double t : {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5})
    ladder.push_back(dempc_rung(sample, t, options.runs, reference, yade.columns));

  std::vector<YadeRun> runs;
  for (int r = 0; r < options.runs; ++r) runs.push_back(run_yade(network, reference, yade));
  const std::vector<YadeColumnSummary> columns = summarise(runs);

  const double band = yade.band;
  const DempcRung& for_c11 =
      loosest_within(ladder, band, [](const DempcRung& r) { return r.error_c11; });
  const DempcRung& for_columns =
      loosest_within(ladder, band, [](const DempcRung& r) { return r.error_columns; });
  auto total = [&](const DempcRung& r) { return load_s + r.bonding_s + r.setup_s + r.solve_s; };
  double yade_columns_s = 0.0, yade_c11_s = -1.0;
  for (const YadeColumnSummary& c : columns) {
    yade_columns_s += c.seconds_column;
    if (c.column == 0) yade_c11_s = c.seconds_diagonal;
  }

  // Converged agreement: Yade's last step against dempc's exact C, per entry of the columns run.
  const double scale = reference.diagonal().maxCoeff();
  nlohmann::json agreement = nlohmann::json::array();
  double worst = 0.0;
  for (const YadeColumn& col : runs.front().columns)
    for (int r = 0; r < 6; ++r) {
      const double d = col.final_C[r] - reference(r, col.column);
      worst = std::max(worst, std::abs(d) / scale);
      agreement.push_back({{"entry", "C" + std::to_string(r + 1) + std::to_string(col.column + 1)},
                           {"dempc_Pa", reference(r, col.column)},
                           {"yade_Pa", col.final_C[r]},
                           {"difference_over_max_diagonal", d / scale}});
    }

  // The table.
  const YadeRun& first = runs.front();
  std::printf(
      "Yade %s vs dempc on %s: %zu loaded spheres, %zu bonds, %d thread(s) each; "
      "medians of %d run(s), machine shared\n",
      first.version.c_str(), options.scene.c_str(), network.x.size(), network.bonds.size(),
      yade.threads, options.runs);
  std::printf(
      "reference: dempc exact solve (tolerance 1e-10); band %.2g %%: C_kk within %.2g of "
      "C_kk, a column within %.2g of max diag C, from that step on\n",
      100 * band, band, band);
  std::printf(
      "yade: dt %.3g s, damping %.2f, density scaling %s, avoidGranularRatcheting %s, "
      "strain %.1g in one step; set-up %.2f s, process %.1f s\n",
      first.dt, yade.damping, yade.density_scaling ? "on" : "off",
      yade.avoid_granular_ratcheting ? "True" : "False", yade.strain, first.setup_seconds,
      first.process_seconds);
  std::printf("%-12s %10s %10s %12s %12s %10s\n", "column", "steps C_kk", "s C_kk", "steps column",
              "s column", "ms/step");
  for (const YadeColumnSummary& c : columns)
    std::printf("%d (e_%s)     %10.0f %10.3f %12.0f %12.3f %10.2f\n", c.column + 1,
                kVoigt[c.column], c.steps_diagonal, c.seconds_diagonal, c.steps_column,
                c.seconds_column, 1e3 * c.seconds_per_step);
  std::printf("dempc at equal accuracy (load %.3f s + bonding + set-up + solve of all 6 cases):\n",
              load_s);
  std::printf("  C11 0.1 %%:     tolerance %.0e, %d it, solve %.3f s, total %.3f s\n",
              for_c11.tolerance, for_c11.iterations, for_c11.solve_s, total(for_c11));
  std::printf("  columns 0.1 %%: tolerance %.0e, %d it, solve %.3f s, total %.3f s\n",
              for_columns.tolerance, for_columns.iterations, for_columns.solve_s,
              total(for_columns));
  if (yade_c11_s >= 0.0)
    std::printf("ratio C11: yade %.3f s / dempc %.3f s = %.1fx (solve only: %.1fx)\n", yade_c11_s,
                total(for_c11), yade_c11_s / total(for_c11), yade_c11_s / for_c11.solve_s);
  std::printf("ratio %zu column(s): yade %.3f s / dempc %.3f s = %.1fx (solve only: %.1fx)\n",
              columns.size(), yade_columns_s, total(for_columns),
              yade_columns_s / total(for_columns), yade_columns_s / for_columns.solve_s);
  std::printf("converged agreement (yade last step vs dempc exact): max |dC| / max diag C = %.2e\n",
              worst);
  // The entries people quote, each relative to itself: the diagonal of every column run and the
  // normal couplings C21, C31 (C12, C13 by symmetry) of the normal columns.
  std::printf("  per entry, (yade - dempc) / dempc:");
  for (const YadeColumn& col : runs.front().columns) {
    const int k = col.column;
    for (int r : {k, k == 0 ? 1 : -1, k == 0 ? 2 : -1}) {
      if (r < 0) continue;
      std::printf(" C%d%d %+.1e", r + 1, k + 1,
                  (col.final_C[r] - reference(r, k)) / reference(r, k));
    }
  }
  std::printf("\n");

  nlohmann::json yade_json = {{"version", first.version},
                              {"settings", settings_json(yade)},
                              {"dt_s", first.dt},
                              {"interactions", first.interactions}};
  nlohmann::json per_run = nlohmann::json::array();
  for (const YadeRun& run : runs)
    per_run.push_back({{"setup_s", run.setup_seconds},
                       {"script_s", run.script_seconds},
                       {"process_s", run.process_seconds}});
  yade_json["runs"] = per_run;
  nlohmann::json column_json = nlohmann::json::array();
  for (const YadeColumnSummary& c : columns)
    column_json.push_back({{"column", c.column + 1},
                           {"strain", kVoigt[c.column]},
                           {"steps_diagonal", c.steps_diagonal},
                           {"seconds_diagonal", c.seconds_diagonal},
                           {"steps_column", c.steps_column},
                           {"seconds_column", c.seconds_column},
                           {"seconds_per_step", c.seconds_per_step},
                           {"steps_run", c.steps_run}});
  // The at-rest check of the first run (zero force and speed before the strain step).
  for (std::size_t c = 0; c < column_json.size(); ++c) {
    const YadeColumn& col = runs.front().columns[c];
    column_json[c]["at_rest"] = {{"max_force_N", col.rest_force},
                                 {"max_torque_Nm", col.rest_torque},
                                 {"max_speed", col.rest_speed}};
  }
  yade_json["columns"] = column_json;
  yade_json["columns_seconds"] = yade_columns_s;
  nlohmann::json ladder_json = nlohmann::json::array();
  for (const DempcRung& r : ladder) ladder_json.push_back(rung_json(r, load_s));
  const nlohmann::json doc = {
      {"format", "dempc-peer-bench"},
      {"version", 1},
      {"scene", options.scene},
      {"spheres", network.x.size()},
      {"bonds", network.bonds.size()},
      {"threads", yade.threads},
      {"runs", options.runs},
      {"note",
       "reference C = dempc at tolerance 1e-10. Yade: per column, the Voigt unit strain times "
       "settings.strain in one step, then NewtonIntegrator; C column = symmetrised Love-Weber "
       "stress / strain after each step. steps_diagonal: first step from which C_kk stays within "
       "band*C_kk of the reference; steps_column: every entry of the column within band*max "
       "diag C. seconds = sum of O.step wall times to that step (stress evaluation and set-up "
       "excluded). dempc total = scene load + bonding + set-up + solve of all 6 cases at the "
       "loosest tolerance of the ladder reaching the same band. Times are medians; the machine "
       "may be shared."},
      {"reference_C_Pa", matrix_json(reference)},
      {"dempc",
       {{"load_s", load_s},
        {"ladder", ladder_json},
        {"for_C11", rung_json(for_c11, load_s)},
        {"for_columns", rung_json(for_columns, load_s)}}},
      {"yade", yade_json},
      {"ratio_C11", yade_c11_s >= 0.0 ? nlohmann::json(yade_c11_s / total(for_c11)) : nullptr},
      {"ratio_columns", yade_columns_s / total(for_columns)},
      {"agreement", agreement},
      {"agreement_max", worst}};
  emit_json(doc, options.out);
  if (options.max_difference > 0.0 && !(worst <= options.max_difference))
    throw NumericalError("bench --peer yade: converged Yade and dempc differ by " +
                         std::to_string(worst) + " of max diag C, more than " +
                         "--peer-max-difference " + std::to_string(options.max_difference));
}

}  // namespace dem::app
