// dempc bench: packing, bonding, set-up and static solve times against N, with memory and counts.
// SPDX-License-Identifier: MIT
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <utility>

#include "apps/bench_error.hpp"
#include "apps/bench_explicit.hpp"
#include "apps/commands.hpp"
#include "apps/error_study.hpp"
#include "apps/peer_bench.hpp"
#include "apps/report.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"
#include "core/parallel.hpp"
#include "core/statics/homogenization.hpp"
#include "core/statics/static_network.hpp"
#include "core/timing.hpp"
#include "farm/rank_farm.hpp"

namespace dem::app {
namespace {

struct BenchOptions {
  std::vector<std::size_t> sizes{5000, 20000, 68000};
  bool large = false;
  int repeats = 3;
  double tolerance = StaticSolverOptions{}.tolerance;
  double K_star = 5.6;
  double gap_ratio = BondingOptions{}.gap_ratio;
  std::size_t sweep_particles = 0;  ///< > 0: also sweep the solver tolerance at this N
  bool explicit_rows = false;       ///< also time the explicit path (bench_explicit.hpp)
  bool explicit_only = false;       ///< only the explicit rows
  std::vector<std::size_t> explicit_sizes{5000, 20000};
  std::string out = "bench.json";
  std::string csv = "bench.csv";
  // Run time against error (bench_error.hpp) and recommendations (error_study.hpp).
  bool error = false;  ///< run the error bench instead of the timing rows
  ErrorBenchOptions error_options;
  std::string plot;          ///< SVG of the error bench
  std::string target_error;  ///< e.g. "0.5%": print the cheapest setting reaching it
  std::string error_bench;   ///< saved error bench to recommend from (without --error)
  PeerBenchOptions peer;     ///< --peer yade: the same network in Yade (peer_bench.hpp)
};

// Wall time of reading `packing` back from a packing file (saved once, to a temporary file of
// the system's temporary folder, removed afterwards): the load stage of a run on a saved packing.
std::vector<double> load_seconds(const Packing& packing, int repeats) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("dempc-bench-" + std::to_string(::getpid()) + ".json");
  save_packing(packing, path.string());
  std::vector<double> seconds;
  try {
    for (int r = 0; r < repeats; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const Packing loaded = load_packing(path.string());
      seconds.push_back(seconds_since(start));
    }
  } catch (...) {
    std::filesystem::remove(path);
    throw;
  }
  std::filesystem::remove(path);
  return seconds;
}

nlohmann::json bench_size(std::size_t n, const BenchOptions& options) {
  PackingSpec spec;
  spec.particles = n;
  const auto start = std::chrono::steady_clock::now();
  Packing generated = generate_packing(spec);
  const double packing = seconds_since(start);
  const std::vector<double> load = load_seconds(generated, options.repeats);
  const Sample sample = bench_cell(std::move(generated), options.K_star, options.gap_ratio);
  StaticSolverOptions solver;
  solver.tolerance = options.tolerance;
  std::vector<double> bonding, setup, solve, restiffen, resolve;
  Homogenization h;
  for (int r = 0; r < options.repeats; ++r) {
    h = homogenize(sample, solver);
    bonding.push_back(h.seconds_bonding);
    setup.push_back(h.seconds_setup);
    solve.push_back(h.seconds_solve);
  }
  // An evaluation of a calibration: the same network with new stiffnesses (K* 10 % up), then
  // the solve; the network is built once, outside the timing.
  {
    StaticNetwork network(sample);
    std::vector<BondMaterial> stiffer = sample.materials;
    for (BondMaterial& m : stiffer) m.K_star *= 1.1;
    for (int r = 0; r < options.repeats; ++r) {
      network.restiffen(r % 2 == 0 ? stiffer : sample.materials);
      const Homogenization e = network.homogenize(solver);
      restiffen.push_back(e.seconds_bonding + e.seconds_setup);
      resolve.push_back(e.seconds_solve);
    }
  }
  const double total = median(load) + median(bonding) + median(setup) + median(solve);
  nlohmann::json row = {{"particles", n},
                        {"bonds", h.bonds},
                        {"coordination_number", h.coordination},
                        {"packing_s", packing},
                        {"load_s", median(load)},
                        {"bonding_s", median(bonding)},
                        {"setup_s", median(setup)},
                        {"solve_s", median(solve)},
                        {"total_s", total},
                        {"restiffen_s", median(restiffen)},
                        {"resolve_s", median(resolve)},
                        {"iterations", h.solution.iterations},
                        {"estimated_error", h.solution.estimated_error},
                        {"relative_residual", h.solution.relative_residual},
                        {"E_over_Estar", h.isotropic.E / kBenchEStar},
                        {"nu", h.isotropic.nu},
                        {"G_over_Estar", h.isotropic.G / kBenchEStar},
                        {"peak_memory_bytes", peak_memory_bytes()}};
  std::fprintf(
      stderr,
      "bench: N=%zu generate %.2fs | load %.3fs bond %.3fs setup %.3fs solve %.3fs (%d it) "
      "= %.3fs | restiffen %.3fs + solve %.3fs | peak %.0f MB  nu=%.5f E/E*=%.5f\n",
      n, packing, median(load), median(bonding), median(setup), median(solve),
      h.solution.iterations, total, median(restiffen), median(resolve), peak_memory_bytes() / 1e6,
      h.isotropic.nu, h.isotropic.E / kBenchEStar);
  return row;
}

// The digits a tolerance buys: C, E and nu at tolerances 1e-3 .. 1e-10 against the tightest.
nlohmann::json tolerance_sweep(const BenchOptions& options) {
  PackingSpec spec;
  spec.particles = options.sweep_particles;
  const Sample sample = bench_cell(generate_packing(spec), options.K_star, options.gap_ratio);
  const std::vector<double> tolerances{1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10};
  std::vector<Homogenization> runs;
  for (double t : tolerances) {
    StaticSolverOptions solver;
    solver.tolerance = t;
    runs.push_back(homogenize(sample, solver));
  }
  const Homogenization& best = runs.back();
  const double c_scale = best.solution.C.cwiseAbs().maxCoeff();
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Homogenization& h = runs[k];
    const double c_error = (h.solution.C - best.solution.C).cwiseAbs().maxCoeff() / c_scale;
    rows.push_back({{"tolerance", tolerances[k]},
                    {"iterations", h.solution.iterations},
                    {"solve_s", h.seconds_solve},
                    {"estimated_error", h.solution.estimated_error},
                    {"C_error_vs_tightest", c_error},
                    {"E", h.isotropic.E},
                    {"nu", h.isotropic.nu},
                    {"G", h.isotropic.G}});
    std::fprintf(stderr,
                 "sweep: N=%zu tol %.0e: %3d it %.3fs  est %.1e  max|dC|/max|C| %.1e  "
                 "E/E* %.7f nu %.7f G/E* %.7f\n",
                 spec.particles, tolerances[k], h.solution.iterations, h.seconds_solve,
                 h.solution.estimated_error, c_error, h.isotropic.E / kBenchEStar, h.isotropic.nu,
                 h.isotropic.G / kBenchEStar);
  }
  return rows;
}

void write_csv(const nlohmann::json& rows, const std::string& path) {
  std::string text =
      "particles,bonds,coordination_number,packing_s,load_s,bonding_s,setup_s,solve_s,total_s,"
      "restiffen_s,resolve_s,iterations,estimated_error,nu,E_over_Estar,peak_memory_bytes\n";
  char line[512];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line,
                  "%zu,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.3e,%.6f,%.6f,%.0f\n",
                  r["particles"].get<std::size_t>(), r["bonds"].get<std::size_t>(),
                  r["coordination_number"].get<double>(), r["packing_s"].get<double>(),
                  r["load_s"].get<double>(), r["bonding_s"].get<double>(),
                  r["setup_s"].get<double>(), r["solve_s"].get<double>(),
                  r["total_s"].get<double>(), r["restiffen_s"].get<double>(),
                  r["resolve_s"].get<double>(), r["iterations"].get<int>(),
                  r["estimated_error"].get<double>(), r["nu"].get<double>(),
                  r["E_over_Estar"].get<double>(), r["peak_memory_bytes"].get<double>());
    text += line;
  }
  write_file_atomically(path, text);
}

// This process's command line (/proc/self/cmdline), the program as "dempc", for the record.
std::string command_line() {
  std::ifstream f("/proc/self/cmdline", std::ios::binary);
  std::string text, arg;
  bool first = true;
  while (std::getline(f, arg, '\0')) {
    text += first ? std::string("dempc") : " " + arg;
    first = false;
  }
  return text;
}

// `bench --error`: the run-time-against-error study, its files and (with --target-error) the
// cheapest setting reaching the target; without --error, --target-error reads a saved study.
void bench_error(BenchOptions options, CLI::App* cmd) {
  double target = 0.0;
  if (!options.target_error.empty())
    target = parse_target_error(options.target_error, "--target-error");
  if (!options.error) {
    const std::string path =
        options.error_bench.empty() ? find_data_file(kDefaultErrorBench) : options.error_bench;
    const ErrorBenchTable table = load_error_bench(path);
    std::cout << recommend(table, target, {}, ErrorMeasure::E_nu).line << "\n";
    for (const char* cell : {"glass", "ga_50"}) {
      std::cout << "  " << recommend(table, target, {cell, "", ""}, ErrorMeasure::E_nu).line
                << "\n";
    }
    return;
  }
  ErrorBenchOptions& eo = options.error_options;
  if (cmd->count("--sizes")) eo.sizes = options.sizes;
  if (options.large) eo.sizes.push_back(200000);
  if (cmd->count("--explicit-sizes")) eo.explicit_sizes = options.explicit_sizes;
  const std::string out = cmd->count("--out") ? options.out : "error_bench.json";
  const std::string csv = cmd->count("--csv") ? options.csv : "error_bench.csv";
  const std::string plot = options.plot.empty() ? "error_bench.svg" : options.plot;
  const nlohmann::json doc = run_error_bench(eo);
  if (!farm::is_writer()) return;  // mpirun: rank 0 writes and reports for the job
  emit_json(doc, out);
  write_error_bench_csv(doc, csv);
  const std::string svg = write_error_bench_plot(doc, plot);
  print_error_bench_summary(doc, std::cout);
  std::cout << "\nwritten: " << out << ", " << csv << ", "
            << (svg.empty() ? plot + " not drawn (no gnuplot; the .gp script is written)" : svg)
            << "\n";
  if (target > 0.0) {
    const ErrorBenchTable table = error_bench_table(doc, out);
    std::cout << recommend(table, target, {}, ErrorMeasure::E_nu).line << "\n";
  }
}

void bench(BenchOptions options) {
  if (options.large) options.sizes.push_back(200000);
  std::sort(options.sizes.begin(), options.sizes.end());  // so peak memory is per size
  nlohmann::json rows = nlohmann::json::array();
  if (!options.explicit_only) {
    for (std::size_t n : options.sizes) rows.push_back(bench_size(n, options));
  }
  const int threads = max_threads();
  nlohmann::json doc = {
      {"format", "dempc-bench"},
      {"version", 1},
      {"threads", threads},
      {"tolerance", options.tolerance},
      {"K_star", options.K_star},
      {"gap_ratio", options.gap_ratio},
      {"note",
       "times are medians of the repeats (packing generated once, packing_s); a run on a saved "
       "packing is total_s = load_s (reading the packing file back) + bonding_s (neighbour "
       "search, bond stiffnesses, topology) + setup_s (bond operator: tiling, colouring, "
       "half-bond layout, diagonal blocks) + solve_s (all 6 load cases to the tolerance on C, "
       "block inverses included); an evaluation of a calibration on a kept network is "
       "restiffen_s (new stiffnesses, K* alternately 10 % up) + resolve_s; peak memory is the "
       "process peak after this size (sizes run in increasing order)"},
      {"rows", rows}};
  if (options.sweep_particles > 0) doc["tolerance_sweep"] = tolerance_sweep(options);
  if (options.explicit_rows || options.explicit_only) {
    ExplicitBenchOptions eb;
    eb.sizes = options.explicit_sizes;
    eb.repeats = options.repeats;
    eb.K_star = options.K_star;
    eb.gap_ratio = options.gap_ratio;
    doc["explicit_rows"] = bench_explicit(eb);
    doc["explicit_note"] =
        "step_ms: median over the repeats of plain steps (forces without measurement + update); "
        "bond_updates_per_s = bonds / step time; wall_*_s: median test wall time from the reset "
        "(one affine jump, Love-Weber stress every step) until E and nu stay within 1 % / 0.1 % "
        "of the static answer (tolerance 1e-10), or until the test's own stop criterion "
        "(settled); setup_s (bonds, masses, time step, integrator) comes on top";
  }
  emit_json(doc, options.out);
  write_csv(rows, options.csv);
  std::cout << doc.dump(2) << "\n";
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Time packing, bonding and the static solve");
  cmd->add_option("--sizes", options->sizes, "Particle counts")->delimiter(',');
  cmd->add_flag("--large", options->large, "Also run N = 200000");
  cmd->add_option("--repeats", options->repeats, "Repeats per size (median)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--tolerance", options->tolerance, "Relative error target on C")
      ->check(CLI::Range(1e-14, 0.1));
  cmd->add_option("--tolerance-sweep", options->sweep_particles,
                  "Also sweep the solver tolerance 1e-3..1e-10 on a cell of this many spheres");
  cmd->add_flag("--explicit", options->explicit_rows,
                "Also time the explicit path: step time, bond updates/s, steps and wall time to "
                "1 % and 0.1 % of the static E and nu");
  cmd->add_flag("--explicit-only", options->explicit_only, "Only the explicit rows");
  cmd->add_option("--explicit-sizes", options->explicit_sizes,
                  "Particle counts of the explicit rows")
      ->delimiter(',');
  cmd->add_option("--out", options->out, "JSON output file");
  cmd->add_option("--csv", options->csv, "CSV output file");
  cmd->add_flag("--error", options->error,
                "Run time against error: glass cell and 50 % G/A RVE over N (default "
                "2000,5000,10000,20000,68000), solver tolerance 1e-3..1e-10, static vs explicit "
                "path, interface rule, packing seeds (default files error_bench.json/.csv/.svg)");
  cmd->add_option("--seeds", options->error_options.seeds,
                  "--error: packings (seeds) per N below the largest")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--largest-seeds", options->error_options.largest_seeds,
                  "--error: packings at the largest N (at most --seeds)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--explicit-seeds", options->error_options.explicit_seeds,
                  "--error: packings per N on the explicit path (0: no explicit rows)")
      ->check(CLI::Range(0, 100));
  cmd->add_option("--tolerances", options->error_options.tolerances,
                  "--error: static solver tolerances")
      ->delimiter(',')
      ->check(CLI::Range(1e-14, 0.1));
  cmd->add_option("--scene", options->error_options.scene,
                  "--error: RVE scene (phases, inclusions, continuum reference)");
  cmd->add_option("--plot", options->plot,
                  "--error: SVG plot of time against error (without --error: redraw the plot of "
                  "--error-bench)");
  cmd->add_option("--target-error", options->target_error,
                  "Print the cheapest setting (N, tolerance, path, rule) whose error in E and nu "
                  "is at most this, e.g. 0.5% or 0.005; from --error's run or a saved one");
  add_error_bench_option(cmd, options->error_bench);
  add_peer_options(cmd, options->peer);
  cmd->callback([options, cmd]() {
    if (!options->peer.peer.empty()) return run_peer_bench(options->peer);
    if (!options->error && options->target_error.empty() && !options->plot.empty()) {
      // Redraw the plot of a saved error bench.
      const std::string path =
          options->error_bench.empty() ? find_data_file(kDefaultErrorBench) : options->error_bench;
      const std::string svg = write_error_bench_plot(read_json_file(path), options->plot);
      std::cout << (svg.empty() ? "plot not drawn (no gnuplot; the .gp script is written)"
                                : "plot of " + path + ": " + svg)
                << "\n";
    } else if (options->error || !options->target_error.empty()) {
      options->error_options.command = command_line();
      bench_error(*options, cmd);
    } else {
      bench(*options);
    }
  });
}

}  // namespace dem::app
