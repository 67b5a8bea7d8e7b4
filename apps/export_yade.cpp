// dempc export --to yade: SpherePack text, the uniaxial script, and dempc's prediction.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <cstdio>

#include "apps/error_study.hpp"
#include "apps/export_writers.hpp"
#include "apps/report.hpp"
#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/text_file.hpp"
#include "core/network/bond_network.hpp"
#include "core/statics/homogenization.hpp"
#include "core/timing.hpp"

namespace dem::app {
namespace {

void require_diagonal_cell(const Packing& packing, const std::string& target) {
  const Eigen::Matrix3d& h = packing.cell.h();
  if (!h.isDiagonal(0.0))
    throw InputError("export --to " + target +
                     ": the packing's cell is not orthogonal (its edges must lie along x, y, z)");
}

// dempc on the same network: C, the uniaxial tests and the lab means (solver tolerance 1e-10,
// far below any comparison made with it).
nlohmann::json prediction(const Packing& packing, const LawPhase& yade) {
  const auto start = std::chrono::steady_clock::now();
  Sample sample;
  sample.packing = packing;
  sample.phase.assign(packing.x.size(), 0);
  sample.materials = {yade.material};
  sample.phase_names = {"phase"};
  sample.bonding.law = yade.law;  // its kinematics choose the solver (StaticNetwork)
  const std::vector<Bond> bonds =
      build_bonds(packing, sample.phase, sample.materials, sample.bonding);
  StaticSolverOptions solver;
  solver.tolerance = 1e-10;
  const Homogenization h = homogenize(sample, bonds, solver);
  const LabTests& t = h.tests;
  return {{"format", "dempc-export-prediction"},
          {"version", 1},
          {"law", std::string("yade_cohfrict (per-bond network, avoidGranularRatcheting=") +
                      (yade.law.avoid_granular_ratcheting ? "True)" : "False)")},
          {"bonds", h.bonds},
          {"loaded_bonds", h.loaded_bonds},
          {"coordination", h.coordination},
          {"solver_tolerance", solver.tolerance},
          {"iterations", h.solution.iterations},
          {"seconds", seconds_since(start)},
          {"C_Pa", matrix_json(h.solution.C)},
          {"E_Pa", {t.E[0], t.E[1], t.E[2]}},
          {"nu",
           {{0.0, t.nu(0, 1), t.nu(0, 2)},
            {t.nu(1, 0), 0.0, t.nu(1, 2)},
            {t.nu(2, 0), t.nu(2, 1), 0.0}}},
          {"G_Pa", {t.G[0], t.G[1], t.G[2]}},
          {"E_mean_Pa", h.isotropic.E},
          {"nu_mean", h.isotropic.nu},
          {"G_mean_Pa", h.isotropic.G}};
}

}  // namespace

std::string sphere_rows(const Packing& packing, const std::string& separator, bool with_id) {
  std::string out;
  char line[160];
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    if (with_id) out += std::to_string(p + 1) + separator;
    std::snprintf(line, sizeof line, "%.17g%s%.17g%s%.17g%s%.17g\n", packing.x[p][0],
                  separator.c_str(), packing.x[p][1], separator.c_str(), packing.x[p][2],
                  separator.c_str(), packing.radius[p]);
    out += line;
  }
  return out;
}

ExportFiles yade_export(const ExportPhase& phase, const Packing& packing) {
  require_diagonal_cell(packing, "yade");
  const LawPhase& yade = phase.yade_cohfrict.value();  // law checked by export_command
  const Eigen::Matrix3d& h = packing.cell.h();
  // Yade SpherePack text; to be unified with the `formats` branch's writer at merge.
  char header[160];
  std::snprintf(header, sizeof header, "##PERIODIC:: %.17g %.17g %.17g\n", h(0, 0), h(1, 1),
                h(2, 2));
  const std::string packing_text = header + sphere_rows(packing, " ", false);

  const nlohmann::json parameters = {
      {"phase", phase.name},
      {"table", phase.table},
      {"targets", {{"E", phase.E_target}, {"nu", phase.nu_target}}},
      {"packing_file", "packing.txt"},
      {"density", kExportDensity},
      {"law", law_json(yade.law, yade.material).at("parameters")}};
  std::string script = read_text_file(find_data_file("peers/yade/export_uniaxial.py"));
  const std::string marker = "PARAMETERS = None  # dempc export writes the phase's parameters here";
  const std::size_t at = script.find(marker);
  if (at == std::string::npos)
    throw std::runtime_error("peers/yade/export_uniaxial.py lacks its PARAMETERS line");
  script.replace(at, marker.size(), "PARAMETERS = json.loads(r'''" + parameters.dump(1) + "''')");

  ExportFiles files{{"packing.txt", packing_text}, {"uniaxial_yade.py", script}};
  files.emplace_back("dempc_prediction.json", prediction(packing, yade).dump(1) + "\n");
  return files;
}

}  // namespace dem::app
