// dempc table list|show: the saved calibration tables and their phases.
// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/phase_report.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem::app {
namespace {

namespace fs = std::filesystem;

struct ListOptions {
  std::vector<std::string> paths{"data/calibrations"};
};

struct ShowOptions {
  std::string table;
  std::vector<std::string> names;
  bool is_json = false;
};

void list_table(const std::string& path, const calibrate::CalibrationTable& table) {
  std::printf("%s: %zu phase%s\n", path.c_str(), table.phases.size(),
              table.phases.size() == 1 ? "" : "s");
  for (const calibrate::PhaseCalibration& p : table.phases) {
    std::printf(
        "  %-16s E = %8.3f GPa, nu = %.4f (targets) | E* = %8.3f GPa, K* = %7.4f, "
        "gap %.3f%s\n",
        p.name.c_str(), p.E_target / 1e9, p.nu_target, p.material.E_star / 1e9, p.material.K_star,
        p.gap_ratio, p.is_converged ? "" : "  NOT converged");
  }
}

// Table files of a folder (those that are not tables are named, not fatal) or one file.
void list(const ListOptions& o) {
  for (const std::string& path : o.paths) {
    if (!fs::exists(path)) throw InputError("table list: no such file or folder: " + path);
    if (!fs::is_directory(path)) {
      list_table(path, calibrate::load_calibration_table(path));
      continue;
    }
    std::vector<std::string> files;
    for (const fs::directory_entry& e : fs::directory_iterator(path)) {
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      try {
        list_table(file, calibrate::load_calibration_table(file));
      } catch (const InputError& e) {
        std::printf("%s: not a calibration table (%s)\n", file.c_str(), e.what());
      }
    }
  }
}

void show(const ShowOptions& o) {
  const calibrate::CalibrationTable table = calibrate::load_calibration_table(o.table);
  std::vector<const calibrate::PhaseCalibration*> chosen;
  for (const std::string& name : o.names) chosen.push_back(&calibrate::find_phase(table, name));
  if (o.names.empty()) {
    for (const calibrate::PhaseCalibration& p : table.phases) chosen.push_back(&p);
  }
  if (o.is_json) {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto* p : chosen) {
      out.push_back(nlohmann::ordered_json::parse(calibrate::phase_calibration_json(*p)));
    }
    std::cout << out.dump(2) << "\n";
    return;
  }
  for (const auto* p : chosen) {
    print_phase(*p, std::cout);
    std::printf("  targets E = %.6g GPa, nu = %.6g; packing %s %s; dempc %s, %s\n",
                p->E_target / 1e9, p->nu_target, p->packing.origin.c_str(),
                p->packing.origin == "generated"
                    ? ("N=" + std::to_string(p->packing.spec.particles) +
                       " seed=" + std::to_string(p->packing.spec.seed))
                          .c_str()
                    : p->packing.file.c_str(),
                p->code_version.c_str(), p->date.c_str());
  }
}

}  // namespace

void add_table_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("table", "List or show saved calibration tables");
  cmd->require_subcommand(1);

  auto l = std::make_shared<ListOptions>();
  CLI::App* list_cmd = cmd->add_subcommand("list", "List the phases of table files or folders");
  list_cmd->add_option("paths", l->paths, "Table files or folders")->capture_default_str();
  list_cmd->callback([l]() { list(*l); });

  auto s = std::make_shared<ShowOptions>();
  CLI::App* show_cmd = cmd->add_subcommand("show", "Print phases of a table in full");
  show_cmd->add_option("table", s->table, "Table file")->required()->check(CLI::ExistingFile);
  show_cmd->add_option("names", s->names, "Phases to show (default: all)");
  show_cmd->add_flag("--json", s->is_json, "Print the phases as JSON");
  show_cmd->callback([s]() { show(*s); });
}

}  // namespace dem::app
