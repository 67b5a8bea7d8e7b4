// dempc export TABLE PHASE --to yade|lammps|pfc [--packing P] --out DIR: a calibrated phase as
// an input of the target code, ready to run a periodic uniaxial test printing E and nu.
// SPDX-License-Identifier: MIT
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/commands.hpp"
#include "apps/export_writers.hpp"
#include "calibrate/packing_source.hpp"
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
                     " was calibrated with law " + phase.law + "; " + to + " takes a " + needed +
                     " calibration (calibrate --law " + needed + ")");
}

// The packing the phase belongs to: --packing, else the file the table names (as given, or
// next to the table), else the table's generated packing, made again. A packing whose content
// hash differs from the table's is refused when it is the table's own (the file changed since
// the calibration) and warned about when the user gave it.
Packing export_packing(const ExportPhase& phase, const std::string& given) {
  Packing packing;
  if (!given.empty()) {
    packing = load_packing(given);
  } else if (!phase.packing_file.empty()) {
    fs::path file = phase.packing_file;
    if (!fs::exists(file)) file = fs::path(phase.table).parent_path() / phase.packing_file;
    if (!fs::exists(file))
      throw InputError("export: phase " + phase.name + " of " + phase.table +
                       " was calibrated on " + phase.packing_file +
                       ", which is not there (nor next to the table); give it with --packing");
    packing = load_packing(file.string());
  } else if (phase.generated_packing) {
    std::fprintf(stderr, "export: generating the table's packing (%zu spheres, seed %llu)...\n",
                 phase.generated_packing->particles,
                 static_cast<unsigned long long>(phase.generated_packing->seed));
    packing = generate_packing(*phase.generated_packing);
  } else {
    throw InputError("export: phase " + phase.name + " of " + phase.table +
                     " names no packing; give it with --packing");
  }
  const std::string hash = calibrate::packing_content_hash(packing);
  if (!phase.packing_hash.empty() && hash != phase.packing_hash) {
    const std::string what = "the packing (content hash " + hash + ") is not the one phase " +
                             phase.name + " was calibrated on (" + phase.packing_hash + ")";
    if (given.empty()) throw InputError("export: " + what);
    std::fprintf(stderr, "export: warning: %s; its parameters may not hold there\n", what.c_str());
  }
  return packing;
}

void run_export(const ExportOptions& o) {
  const ExportPhase phase = read_export_phase(o.table, o.phase);
  require_law_of_target(phase, o.to);
  const Packing packing = export_packing(phase, o.packing);
  ExportFiles files;
  if (o.to == "yade") files = yade_export(phase, packing);
  if (o.to == "lammps") files = lammps_export(phase, packing);
  if (o.to == "pfc") files = pfc_export(phase, packing);
  fs::create_directories(o.out);
  for (const auto& [name, text] : files)
    write_file_atomically((fs::path(o.out) / name).string(), text);
  std::printf("export: phase %s (law %s, %zu spheres) for %s in %s:", o.phase.c_str(),
              phase.law.c_str(), packing.x.size(), o.to.c_str(), o.out.c_str());
  for (const auto& file : files) std::printf(" %s", file.first.c_str());
  std::printf("\n");
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Write a calibrated phase as a Yade, LAMMPS or PFC input running a periodic "
      "uniaxial test");
  cmd->add_option("table", options->table, "Calibration table")
      ->required()
      ->check(CLI::ExistingFile);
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
