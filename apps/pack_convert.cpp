// dempc pack convert: a packing from one form to another (dempc JSON or binary, Yade, LAMMPS, PFC,
// CSV), with the checks of the foreign readers and the largest overlap reported.
// SPDX-License-Identifier: MIT
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/io/packing_io.hpp"

namespace dem::app {
namespace {

struct ConvertOptions {
  std::string input, out;
  std::string from = "auto", to = "json";
  std::vector<double> cell;
  double scale = 1.0;
  double density = kDefaultLammpsDensity;
};

void convert(const ConvertOptions& o) {
  PackingReadOptions read;
  read.format = packing_file_format(o.from, "--from");
  if (!o.cell.empty()) read.cell = cell_from_numbers(o.cell, "--cell");
  read.scale = o.scale;
  const PackingFileFormat to = packing_file_format(o.to, "--to");
  if (to == PackingFileFormat::automatic) {
    throw InputError("--to must name a format: json, binary, yade, lammps, pfc or csv");
  }
  const PackingReadReport report = read_packing_file(o.input, read);
  if (!report.warning.empty()) std::cerr << "warning: " << report.warning << "\n";
  if (to == PackingFileFormat::json || to == PackingFileFormat::binary) {
    save_packing(report.packing, o.out,
                 to == PackingFileFormat::binary ? PackingFormat::binary : PackingFormat::json);
  } else {
    write_foreign_packing(report.packing, o.out, to, o.density);
  }
  const Packing& p = report.packing;
  nlohmann::ordered_json out;
  out["input"] = o.input;
  out["from"] = to_string(report.format);
  out["file"] = o.out;
  out["to"] = to_string(to);
  out["particles"] = p.x.size();
  out["cell_edges"] = {{p.cell.h()(0, 0), p.cell.h()(1, 0), p.cell.h()(2, 0)},
                       {p.cell.h()(0, 1), p.cell.h()(1, 1), p.cell.h()(2, 1)},
                       {p.cell.h()(0, 2), p.cell.h()(1, 2), p.cell.h()(2, 2)}};
  out["mean_radius"] = p.spec.mean_radius;
  out["packing_fraction"] = p.spec.packing_fraction;
  out["max_overlap"] = report.max_overlap;
  out["max_overlap_definition"] = "max over pairs of (r_i + r_j - |l|) / min(r_i, r_j)";
  out["overlap_limit"] = kMaxForeignOverlap;
  out["overlapping_pairs"] = report.overlapping_pairs;
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void add_pack_convert_command(CLI::App& pack) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = pack.add_subcommand(
      "convert", "Convert a packing between dempc JSON/binary, Yade, LAMMPS, PFC and CSV");
  cmd->add_option("input", o->input, "Packing file to read")->required();
  cmd->add_option("--from", o->from,
                  "Form of the input: auto (recognised from the content), json, binary, yade, "
                  "lammps, pfc or csv");
  cmd->add_option("--to", o->to, "Form to write: json (default), binary, yade, lammps, pfc, csv");
  cmd->add_option("--out,-o", o->out, "File to write")->required();
  cmd->add_option("--cell", o->cell,
                  "Periodic cell of an input that states none, in the file's length unit: "
                  "a b c (box) or 9 numbers (edge vectors a, b, c)")
      ->expected(3, 9);
  cmd->add_option("--scale", o->scale,
                  "Metres per length unit of the input (1e-3 for mm); every length is multiplied");
  cmd->add_option("--density", o->density,
                  "Density written into a LAMMPS data file [kg/m^3] (default 2500)");
  cmd->callback([o]() { convert(*o); });
}

}  // namespace dem::app
