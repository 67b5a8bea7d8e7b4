// Runs peers/yade/network_test.py under yade and reads back, per column, the stress history.
// SPDX-License-Identifier: MIT
#include "apps/peer_yade.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "apps/error_study.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/text_file.hpp"
#include "core/timing.hpp"

namespace dem::app {
namespace fs = std::filesystem;

std::string find_yade() {
  if (const char* given = std::getenv("DEMPC_YADE")) return fs::exists(given) ? given : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "yade";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

nlohmann::json settings_json(const YadeSettings& s) {
  return {{"columns", s.columns},
          {"strain", s.strain},
          {"damping", s.damping},
          {"timestep_safety", s.timestep_safety},
          {"density_scaling", s.density_scaling},
          {"avoid_granular_ratcheting", s.avoid_granular_ratcheting},
          {"band", s.band},
          {"max_steps", s.max_steps},
          {"settle_fraction", s.settle_fraction},
          {"settle_steps", s.settle_steps},
          {"threads", s.threads}};
}

namespace {

// Quotes a path for /bin/sh.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The last lines of a log, for error messages.
std::string tail(const std::string& path, std::size_t lines) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const std::exception&) {
    return "(no log)";
  }
  std::size_t pos = text.size();
  for (std::size_t n = 0; n <= lines && pos > 0; ++n) pos = text.rfind('\n', pos - 1);
  return pos == std::string::npos ? text : text.substr(pos + 1);
}

// 1 + the last index whose error exceeds the allowed one: the first step from which the history
// stays inside (0 if it always was, which a strain step from rest cannot be).
template <typename ErrorAt>
int first_step_inside(std::size_t steps, ErrorAt error_exceeds) {
  int first = 0;
  for (std::size_t i = 0; i < steps; ++i)
    if (error_exceeds(i)) first = static_cast<int>(i) + 1;
  return first;
}

YadeColumn read_column(const nlohmann::json& c, const Matrix6d& reference, double band) {
  YadeColumn col;
  col.column = c.at("column").get<int>();
  const auto history = c.at("history").get<std::vector<std::vector<double>>>();
  const auto step_s = c.at("step_s").get<std::vector<double>>();
  if (history.empty() || history.size() != step_s.size())
    throw std::runtime_error("yade result: column " + std::to_string(col.column) +
                             " has no stress history");
  const int k = col.column;
  const double scale = reference.diagonal().maxCoeff();
  col.steps_run = static_cast<int>(history.size());
  for (int r = 0; r < 6; ++r) col.final_C[r] = history.back().at(r);
  col.steps_diagonal = first_step_inside(history.size(), [&](std::size_t i) {
    return std::abs(history[i][k] - reference(k, k)) > band * reference(k, k);
  });
  col.steps_column = first_step_inside(history.size(), [&](std::size_t i) {
    for (int r = 0; r < 6; ++r)
      if (std::abs(history[i][r] - reference(r, k)) > band * scale) return true;
    return false;
  });
  if (std::max(col.steps_diagonal, col.steps_column) >= col.steps_run)
    throw std::runtime_error("yade: column " + std::to_string(k + 1) + " was still outside the " +
                             "band at its last step (" + std::to_string(col.steps_run) +
                             "); raise --peer-max-steps");
  for (int i = 0; i < col.steps_diagonal; ++i) col.seconds_diagonal += step_s[i];
  for (int i = 0; i < col.steps_column; ++i) col.seconds_column += step_s[i];
  col.seconds_per_step = median(step_s);
  const nlohmann::json& check = c.at("check");
  col.rest_force = check.at("max_force_N").get<double>();
  col.rest_torque = check.at("max_torque_Nm").get<double>();
  col.rest_speed = check.at("max_speed").get<double>();
  for (const auto& h : history) col.history_diagonal.push_back(h.at(k));
  return col;
}

// A fresh private folder for the run's files, removed when the run ends.
struct TemporaryFolder {
  fs::path path;
  TemporaryFolder() {
    std::string pattern = (fs::temp_directory_path() / "dempc-peer-yade-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a folder in /tmp");
    path = pattern;
  }
  ~TemporaryFolder() {
    if (std::getenv("DEMPC_PEER_KEEP")) {  // for looking at a run: network, job, log, result
      std::fprintf(stderr, "peer: kept %s\n", path.c_str());
      return;
    }
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

}  // namespace

YadeRun run_yade(const PeerNetwork& network, const Matrix6d& reference,
                 const YadeSettings& settings) {
  const std::string yade = find_yade();
  if (yade.empty()) throw std::runtime_error("yade not found on PATH (or $DEMPC_YADE)");
  const std::string script =
      settings.script.empty() ? find_data_file("peers/yade/network_test.py") : settings.script;
  TemporaryFolder folder;
  const std::string network_file = (folder.path / "network.bin").string();
  const std::string job_file = (folder.path / "job.json").string();
  const std::string result_file = (folder.path / "result.json").string();
  const std::string log_file = (folder.path / "yade.log").string();
  write_peer_network(network, network_file);
  nlohmann::json job = settings_json(settings);
  job["network"] = network_file;
  job["result"] = result_file;
  job["density"] = 2500.0;  // glass [kg/m^3]; used only without density scaling
  // Yade's detection test is never used (interactions are created explicitly), but the geometry
  // functor refuses distant pairs below this factor: larger than any bond's length / (r1 + r2).
  job["detection_factor"] = 10.0;
  write_file_atomically(job_file, job.dump());

  // ulimit -f: a runaway log (a warning per interaction and step) stops at 100 MB.
  const std::string command = "ulimit -f 204800; timeout --kill-after=10 " +
                              std::to_string(static_cast<long>(settings.timeout_s)) + " " +
                              quoted(yade) + " -n -x -j " + std::to_string(settings.threads) + " " +
                              quoted(script) + " " + quoted(job_file) + " > " + quoted(log_file) +
                              " 2>&1";
  std::fprintf(stderr, "peer: yade on %zu spheres, %zu bonds, %zu column(s), %d thread(s)...\n",
               network.x.size(), network.bonds.size(), settings.columns.size(), settings.threads);
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  const double process_seconds = seconds_since(start);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 124 || code == 137)
    throw std::runtime_error("yade did not finish within " + std::to_string(settings.timeout_s) +
                             " s; log tail:\n" + tail(log_file, 15));
  if (!fs::exists(result_file))
    throw std::runtime_error("yade exited with " + std::to_string(code) +
                             " and no result; log tail:\n" + tail(log_file, 15));
  const nlohmann::json result = read_json_file(result_file);
  if (result.contains("error"))
    throw std::runtime_error("yade script failed: " + result["error"].get<std::string>() +
                             "\nlog tail:\n" + tail(log_file, 15));
  YadeRun run;
  run.version = result.at("yade").get<std::string>();
  run.spheres = result.at("spheres").get<std::size_t>();
  run.interactions = result.at("interactions").get<std::size_t>();
  run.dt = result.at("dt").get<double>();
  run.setup_seconds = result.at("setup_s").get<double>();
  run.script_seconds = result.at("total_s").get<double>();
  run.process_seconds = process_seconds;
  if (run.interactions != network.bonds.size())
    throw std::runtime_error("yade holds " + std::to_string(run.interactions) +
                             " interactions for " + std::to_string(network.bonds.size()) +
                             " bonds");
  double rest_force_scale = 0.0;
  for (const Bond& b : network.bonds) rest_force_scale = std::max(rest_force_scale, b.normal);
  rest_force_scale *=
      settings.strain * *std::max_element(network.radius.begin(), network.radius.end());
  for (const auto& c : result.at("columns")) {
    run.columns.push_back(read_column(c, reference, settings.band));
    const YadeColumn& col = run.columns.back();
    // At rest every bond must be at zero force: a bond installed across a gap with unp = 0, or
    // forces left from set-up, would act as a kick at the first live step. Allowed: a billionth
    // of the force the strain puts on the stiffest bond over the largest radius.
    if (!(col.rest_force <= 1e-9 * rest_force_scale) || !(col.rest_speed == 0.0)) {
      char what[256];
      std::snprintf(what, sizeof what,
                    "yade: spheres not at rest before column %d (max force %.3g N, torque %.3g "
                    "N m, speed %.3g): the bonds would kick the first step",
                    col.column + 1, col.rest_force, col.rest_torque, col.rest_speed);
      throw std::runtime_error(what);
    }
    std::fprintf(stderr,
                 "peer: yade column %d: %d steps to 0.1 %% on C_kk, %d for the column, "
                 "%.2f ms/step\n",
                 col.column + 1, col.steps_diagonal, col.steps_column, 1e3 * col.seconds_per_step);
  }
  return run;
}

}  // namespace dem::app
