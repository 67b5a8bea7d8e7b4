// dempc export TABLE PHASE --to yade|lammps|pfc [--packing P] --out DIR: a calibrated phase as
// an input of the target code, ready to run a periodic uniaxial test printing E and nu.
// SPDX-License-Identifier: MIT
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/commands.hpp"
#include "apps/export_writers.hpp"
#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/io/text_file.hpp"
#include "core/packing/generator.hpp"

namespace dem::app {
namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  std::string table, phase, to, packing, out;
};

// Parameters are valid only for the law they were calibrated with: each code takes its own.
void require_law_of_target(const ExportPhase& phase, const std::string& to) {
  const std::string needed = to == "yade"     ? "yade_cohfrict"
                             : to == "lammps" ? "lammps_bpm_rotational"
                                              : "flat_joint";
  if (phase.law != needed)
    throw InputError("export --to " + to + ": phase " + phase.name + " of " + phase.table +
                     " was calibrated with law " + phase.law + "; " + to +
                     " takes a " + needed + " calibration (calibrate --law " + needed + ")");
}

void run_export(const ExportOptions& o) {
  const ExportPhase phase = read_export_phase(o.table, o.phase);
  require_law_of_target(phase, o.to);
  Packing packing;
  if (!o.packing.empty()) {
    packing = load_packing(o.packing);
  } else if (phase.generated_packing) {
    std::fprintf(stderr, "export: generating the table's packing (%zu spheres, seed %llu)...\n",
                 phase.generated_packing->particles,
                 static_cast<unsigned long long>(phase.generated_packing->seed));
    packing = generate_packing(*phase.generated_packing);
  } else {
    throw InputError("export: phase " + o.phase + " of " + o.table +
                     " was not calibrated on a generated packing; give it with --packing");
  }
  ExportFiles files;
  if (o.to == "yade") files = yade_export(phase, packing);
  if (o.to == "lammps") files = lammps_export(phase, packing);
  if (o.to == "pfc") files = pfc_export(phase, packing);
  fs::create_directories(o.out);
  for (const auto& [name, text] : files) write_file_atomically((fs::path(o.out) / name).string(), text);
  std::printf("export: phase %s (law %s, %zu spheres) for %s in %s:", o.phase.c_str(),
              phase.law.c_str(), packing.x.size(), o.to.c_str(), o.out.c_str());
  for (const auto& file : files) std::printf(" %s", file.first.c_str());
  std::printf("\n");
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a calibrated phase as a Yade, LAMMPS or PFC input running a periodic "
                "uniaxial test");
  cmd->add_option("table", options->table, "Calibration table")->required()->check(
      CLI::ExistingFile);
  cmd->add_option("phase", options->phase, "Phase name in the table")->required();
  cmd->add_option("--to", options->to, "Target code")
      ->required()
      ->check(CLI::IsMember({"yade", "lammps", "pfc"}));
  cmd->add_option("--packing", options->packing,
                  "Packing file (default: the table's generated packing, regenerated)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", options->out, "Output folder (created)")->required();
  cmd->callback([options] { run_export(*options); });
}

}  // namespace dem::app
