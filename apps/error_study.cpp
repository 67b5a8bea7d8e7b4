// Target errors and recommendations from a saved error bench.
// SPDX-License-Identifier: MIT
#include "apps/error_study.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <limits>

#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem::app {

double parse_target_error(const std::string& text, const std::string& option) {
  const auto refuse = [&](const std::string& why) -> double {
    throw InputError(option +
                     " must be a relative error in (0, 100 %), written as a percentage "
                     "(0.5%) or a fraction (0.005); got '" +
                     text + "'" + why);
  };
  std::string number = text;
  double scale = 1.0;
  if (!number.empty() && number.back() == '%') {
    number.pop_back();
    scale = 0.01;
  }
  if (number.empty()) return refuse("");
  char* end = nullptr;
  const double value = std::strtod(number.c_str(), &end);
  if (end == number.c_str() || *end != '\0') return refuse(" (not a number)");
  const double relative = value * scale;
  if (!std::isfinite(relative)) return refuse(" (not finite)");
  if (relative <= 0.0) return refuse(" (it must be above 0)");
  if (relative >= 1.0) return refuse(" (it must be below 100 %)");
  return relative;
}

std::string percent(double relative_error) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g %%", 100.0 * relative_error);
  return text;
}

std::string find_data_file(const std::string& relative) {
  namespace fs = std::filesystem;
  if (fs::exists(relative)) return relative;
  // DEM_SOURCE_DIR is the source tree the program was built from (set by apps/CMakeLists.txt), so
  // a build run from another folder still finds the bundled data.
  const fs::path bundled = fs::path(DEM_SOURCE_DIR) / relative;
  if (fs::exists(bundled)) return bundled.string();
  throw InputError("cannot find " + relative +
                   " in the working directory nor in the bundled data (" + bundled.string() +
                   "); give the file explicitly");
}

void add_error_bench_option(CLI::App* cmd, std::string& path) {
  cmd->add_option(
         "--error-bench", path,
         std::string("Saved error bench for --target-error (default ") + kDefaultErrorBench + ")")
      ->check(CLI::ExistingFile);
}

ErrorBenchTable load_error_bench(const std::string& path) {
  return error_bench_table(read_json_file(path), path);
}

namespace {

// Keys the bench writes for people and plots but recommendations do not use: known, not errors.
void skip_recorded(JsonFields& fields, std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    if (fields.has(key)) fields.member(key);
  }
}

}  // namespace

ErrorBenchTable error_bench_table(const nlohmann::json& doc, const std::string& path) {
  JsonFields top(doc, path);
  top.expect("format", "dempc-error-bench");
  top.integer("version", 1, 1);
  ErrorBenchTable table;
  table.source = path;
  table.command = top.text_or("command", "");
  if (top.has("machine")) {
    JsonFields machine(top.member("machine"), top.path("machine"));
    table.machine = machine.text_or("description", "");
    skip_recorded(machine, {"cores", "threads", "ranks"});
    machine.finish();
  }
  const nlohmann::json& rows = top.member("settings");
  if (!rows.is_array() || rows.empty()) {
    throw InputError(path + ": settings must be a non-empty array of measured settings");
  }
  const double inf = std::numeric_limits<double>::max();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    JsonFields row(rows[k], top.path("settings") + "[" + std::to_string(k) + "]");
    ErrorBenchSetting s;
    s.cell = row.text("cell");
    s.path = row.text("path");
    s.rule = row.text_or("rule", "");
    s.particles = static_cast<std::size_t>(row.integer("particles", 1, 4294967295LL));
    s.tolerance = row.number("tolerance", 1e-16, 1.0);
    s.error = row.number("error", 0.0, inf);
    // null: the row does not measure every quantity (explicit RVE rows: E and nu only).
    s.error_all = row.has("error_all") && row.member("error_all").is_null()
                      ? std::numeric_limits<double>::quiet_NaN()
                      : row.number("error_all", 0.0, inf);
    s.seconds = row.number("seconds", 0.0, inf);
    s.seeds = static_cast<int>(row.integer("seeds", 1, 1000));
    s.is_reference = row.flag_or("is_reference", false);
    skip_recorded(row,
                  {"errors", "iterations", "packing_seconds", "peak_rss_bytes", "quantities",
                   "seconds_max", "seconds_min", "seed_list", "solver_error", "steps", "values"});
    row.finish();
    table.settings.push_back(s);
  }
  skip_recorded(top,
                {"cells", "date", "definitions", "explicit_not_reached", "key_points", "options",
                 "packing_scaling", "references", "scaling", "units", "wall_seconds"});
  top.finish();
  return table;
}

namespace {

std::string describe(const ErrorBenchSetting& s) {
  char text[200];
  std::snprintf(text, sizeof text, "N = %zu, %s %s %.0e%s%s", s.particles, s.path.c_str(),
                s.path == "static" ? "solver tolerance" : "path to within", s.tolerance,
                s.rule.empty() ? "" : ", interface rule ", s.rule.c_str());
  return text;
}

}  // namespace

Recommendation recommend(const ErrorBenchTable& table, double target, const SettingFilter& filter,
                         ErrorMeasure measure) {
  const auto error_of = [&](const ErrorBenchSetting& s) {
    return measure == ErrorMeasure::all ? s.error_all : s.error;
  };
  const char* what = measure == ErrorMeasure::all ? "E, nu, C11, C12, C44" : "E and nu";
  Recommendation r;
  bool any = false;
  for (const ErrorBenchSetting& s : table.settings) {
    if (!filter.cell.empty() && s.cell != filter.cell) continue;
    if (!filter.path.empty() && s.path != filter.path) continue;
    if (!filter.rule.empty() && s.rule != filter.rule) continue;
    if (std::isnan(error_of(s)) || s.is_reference) continue;  // not measured / self-referenced
    if (!any || error_of(s) < error_of(r.best)) r.best = s;
    any = true;
    if (error_of(s) <= target && (!r.is_found || s.seconds < r.setting.seconds)) {
      r.setting = s;
      r.is_found = true;
    }
  }
  if (!any) {
    throw InputError(table.source + " has no measured setting for cell '" + filter.cell + "'" +
                     (filter.path.empty() ? "" : ", path " + filter.path) +
                     (filter.rule.empty() ? "" : ", interface rule " + filter.rule));
  }
  char line[640];
  if (r.is_found) {
    std::snprintf(line, sizeof line,
                  "target error %s on %s (%s cell): %s, the cheapest setting measured in %s "
                  "whose worst error over %d seeds is %s, median wall %.3g s (packing excluded)",
                  percent(target).c_str(), what, r.setting.cell.c_str(),
                  describe(r.setting).c_str(), table.source.c_str(), r.setting.seeds,
                  percent(error_of(r.setting)).c_str(), r.setting.seconds);
  } else {
    std::snprintf(line, sizeof line,
                  "target error %s on %s (%s cell) is not reached by any setting measured in %s; "
                  "the most accurate is %s with a worst error of %s over %d seeds",
                  percent(target).c_str(), what, r.best.cell.c_str(), table.source.c_str(),
                  describe(r.best).c_str(), percent(error_of(r.best)).c_str(), r.best.seeds);
  }
  r.line = line;
  return r;
}

TargetSetting pick_for_target(const std::string& text, const std::string& option,
                              const std::string& bench_path, SettingFilter filter,
                              ErrorMeasure measure) {
  TargetSetting t;
  t.target = parse_target_error(text, option);
  const std::string path = bench_path.empty() ? find_data_file(kDefaultErrorBench) : bench_path;
  const ErrorBenchTable table = load_error_bench(path);
  filter.path = "static";
  const Recommendation r = recommend(table, t.target, filter, measure);
  if (!r.is_found) throw InputError(option + ": " + r.line);
  t.particles = r.setting.particles;
  t.tolerance = r.setting.tolerance;
  t.line = option + " " + percent(t.target) + ": picked N = " + std::to_string(t.particles) +
           " spheres and solver tolerance " +
           [&] {
             char s[16];
             std::snprintf(s, sizeof s, "%.0e", t.tolerance);
             return std::string(s);
           }() +
           " (" + r.line + ")";
  return t;
}

}  // namespace dem::app
