// Requested accuracies and the saved run-time-against-error bench (`dempc bench --error`): the
// cheapest measured setting that reaches a target error, shared by bench, homogenize and calibrate.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace dem::app {

/// Parses a requested relative error: "0.5%" (percent) or "0.005" (a fraction) [-].
/// @throws InputError naming `option`, the value and the allowed range unless it is a finite
/// number in (0, 1), i.e. between 0 % and 100 % exclusive.
double parse_target_error(const std::string& text, const std::string& option);

/// "0.5 %" style text of a relative error [-].
std::string percent(double relative_error);

/// A data file of this project: `relative` (e.g. "data/reference/error_bench.json") in the working
/// directory, else in the source tree this program was built from.
/// @throws InputError naming both places when neither has it.
std::string find_data_file(const std::string& relative);

/// The saved bench shipped with the project.
constexpr const char* kDefaultErrorBench = "data/reference/error_bench.json";

/// Adds --error-bench FILE (an existing saved error bench; default kDefaultErrorBench), the
/// file --target-error reads, to a command.
void add_error_bench_option(CLI::App* cmd, std::string& path);

/// One measured setting of the bench (a row of its "settings" array).
struct ErrorBenchSetting {
  std::string cell;           ///< "glass" (one-phase glass cell) or "ga_50" (50 % G/A FCC RVE)
  std::string path;           ///< "static" or "explicit"
  std::string rule;           ///< interface rule of the RVE ("" for the glass cell)
  std::size_t particles = 0;  ///< N [-]
  /// Static: solver tolerance [-]. Explicit: the convergence level the row stops at, relative to
  /// the static answer of the same cell (1e-2 or 1e-3) [-].
  double tolerance = 0.0;
  /// Worst relative error of E and nu (lab-test means) over the seeds, against the bench's
  /// reference for the cell: max over seeds of max(|E/E_ref - 1|, |nu/nu_ref - 1|) [-].
  double error = 0.0;
  /// The same over E, nu, C11, C12 and C44 (cubic means) for the RVE; = error for the glass cell;
  /// NaN where the row does not measure them all (explicit RVE rows: tension tests only).
  double error_all = 0.0;
  double seconds = 0.0;  ///< median wall time of one run over the seeds, packing excluded [s]
  int seeds = 0;         ///< packings (seeds) measured [-]
  /// The row is (at the N of) its cell's own reference (glass: the largest N), so its error is
  /// only the seed scatter about that mean: never recommended.
  bool is_reference = false;
};

/// A saved bench result (format "dempc-error-bench").
struct ErrorBenchTable {
  std::string source;   ///< file it was read from
  std::string command;  ///< the command that produced it
  std::string machine;  ///< where it ran (cores, threads)
  std::vector<ErrorBenchSetting> settings;
};

/// The settings of a bench document (format "dempc-error-bench"); `source` names it in errors and
/// recommendations. @throws InputError naming the key when a row lacks one or has a bad value.
ErrorBenchTable error_bench_table(const nlohmann::json& doc, const std::string& source);

/// Reads the settings of a saved bench. @throws InputError naming the file and key when it is not
/// a dempc-error-bench document or a row lacks a key.
ErrorBenchTable load_error_bench(const std::string& path);

/// Which error a recommendation bounds.
enum class ErrorMeasure {
  E_nu,  ///< E and nu (ErrorBenchSetting::error)
  all,   ///< E, nu and, for the RVE, C11, C12, C44 (ErrorBenchSetting::error_all)
};

/// Which settings a recommendation may choose from; an empty string allows any value.
struct SettingFilter {
  std::string cell;
  std::string path;
  std::string rule;
};

struct Recommendation {
  bool is_found = false;
  ErrorBenchSetting setting;  ///< the cheapest setting within the target, if found
  ErrorBenchSetting best;     ///< the most accurate setting measured (for the refusal message)
  std::string line;           ///< one line saying what was picked and why, or why nothing was
};

/// The cheapest (smallest `seconds`) setting passing `filter` whose error (per `measure`) is at
/// most `target`. @throws InputError if no setting passes the filter at all.
Recommendation recommend(const ErrorBenchTable& table, double target, const SettingFilter& filter,
                         ErrorMeasure measure);

/// What `--target-error` picked for a command (homogenize, calibrate).
struct TargetSetting {
  std::size_t particles = 0;  ///< N [-]
  double tolerance = 0.0;     ///< static solver tolerance [-]
  double target = 0.0;        ///< the requested error [-]
  std::string line;           ///< what was picked, from which file, and why
};

/// Parses `text` (see parse_target_error, `option` names it in errors) and picks the cheapest
/// static setting of the saved bench `bench_path` (empty: kDefaultErrorBench, found with
/// find_data_file) that passes `filter` and reaches the target per `measure`.
/// @throws InputError naming `option` for a bad value, or when no measured setting reaches the
/// target (the message gives the most accurate one).
TargetSetting pick_for_target(const std::string& text, const std::string& option,
                              const std::string& bench_path, SettingFilter filter,
                              ErrorMeasure measure);

}  // namespace dem::app
