// dempc bench --error: run time against error of the static and explicit paths for the glass cell
// and the 50 % glass/alumina FCC RVE, over N, solver tolerance, interface rule and packing seeds.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace dem::app {

struct ErrorBenchOptions {
  std::vector<std::size_t> sizes{2000, 5000, 10000, 20000, 68000};  ///< static path N [-]
  int seeds = 5;          ///< packings per N below the largest (PackingSpec seeds 1..seeds) [-]
  int largest_seeds = 2;  ///< packings at the largest N (its runs dominate the cost) [-]
  /// Static solver tolerances (StaticSolverOptions::tolerance) [-]; the smallest is the tightest.
  std::vector<double> tolerances{1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10};
  std::vector<std::size_t> explicit_sizes{2000, 5000, 10000, 20000};  ///< explicit path N [-]
  int explicit_seeds = 5;  ///< packings per N on the explicit path (seeds 1..) [-]
  /// RVE scene: its phases (calibration table), inclusions, bonding and continuum reference.
  std::string scene = "data/scenes/ga_50.json";
  std::string command;  ///< the command line, for the record
};

/// Runs the bench and returns its document (format "dempc-error-bench", version 1): one row per
/// setting (cell, path, rule, N, tolerance) with values, errors against the reference, spread
/// over seeds, wall times and peak memory; the references; the fitted scaling exponents of time
/// in N; and the key points (cheapest setting reaching 1 % and 0.1 %). Progress on stderr.
nlohmann::json run_error_bench(const ErrorBenchOptions& options);

/// CSV of the rows (one line per setting) [SI], written atomically.
void write_error_bench_csv(const nlohmann::json& doc, const std::string& path);

/// Gnuplot script, data and SVG of time against error, one panel per cell and one curve per
/// method (path and interface rule; each curve the cheapest time reaching each error). The script
/// and data go next to `svg_path` (same stem). @returns the SVG path, or "" when gnuplot is
/// missing or failed (the script stays).
std::string write_error_bench_plot(const nlohmann::json& doc, const std::string& svg_path);

/// The key points and scaling exponents as a short human-readable table.
void print_error_bench_summary(const nlohmann::json& doc, std::ostream& os);

}  // namespace dem::app
