// JSON reports of homogenization results.
// SPDX-License-Identifier: MIT
#include "apps/report.hpp"

#include <sys/resource.h>

#include <iostream>

#include "core/io/json_fields.hpp"

namespace dem::app {
namespace {

nlohmann::json moduli_json(const IsotropicModuli& m) {
  return {{"E", m.E}, {"nu", m.nu}, {"G", m.G}, {"K", m.K}};
}

nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

}  // namespace

nlohmann::json matrix_json(const Matrix6d& C) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 6; ++j) row.push_back(C(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json homogenization_report(const Homogenization& h) {
  const StaticSolution& s = h.solution;
  nlohmann::json doc;
  doc["format"] = "dempc-result";
  doc["version"] = 1;
  doc["units"] = "SI";
  doc["conventions"] = {
      {"stress", "Love-Weber average over bonds, tension positive [Pa]"},
      {"voigt_order", "11, 22, 33, 23, 13, 12 with engineering shear strains"},
      {"nu", "uniaxial -eps_lateral/eps_axial, lateral normal stresses zero, shear strains zero"},
      {"isotropic", "means of the three E_i, six nu_ij and three G_ij lab-test values"}};
  if (s.cases == 6) {
    doc["stiffness"] = {{"voigt", matrix_json(s.C)},
                        {"cubic", matrix_json(h.cubic)},
                        {"orthotropic", matrix_json(h.orthotropic)}};
  } else {
    doc["stiffness"] = {{"voigt_normal_block",
                         {{s.C(0, 0), s.C(0, 1), s.C(0, 2)},
                          {s.C(1, 0), s.C(1, 1), s.C(1, 2)},
                          {s.C(2, 0), s.C(2, 1), s.C(2, 2)}}}};
  }
  nlohmann::json nu = {{"12", h.tests.nu(0, 1)}, {"13", h.tests.nu(0, 2)},
                       {"21", h.tests.nu(1, 0)}, {"23", h.tests.nu(1, 2)},
                       {"31", h.tests.nu(2, 0)}, {"32", h.tests.nu(2, 1)}};
  doc["tension"] = {{"E", vector_json(h.tests.E)}, {"nu", nu}};
  doc["isotropic"] = moduli_json(h.isotropic);
  if (s.cases == 6) {
    doc["shear"] = {{"G23", h.tests.G[0]}, {"G13", h.tests.G[1]}, {"G12", h.tests.G[2]}};
    doc["isotropic_projection"] = {{"voigt", moduli_json(h.voigt)},
                                   {"reuss", moduli_json(h.reuss)},
                                   {"hill", moduli_json(h.hill)}};
    doc["anisotropy"] = {{"zener_ratio", h.zener},
                         {"universal_index", h.anisotropy_index},
                         {"isotropy_distance", h.isotropy_distance}};
  }
  const NetworkTopology& t = h.topology;
  doc["network"] = {{"bonds", h.bonds},
                    {"loaded_bonds", h.loaded_bonds},
                    {"loaded_spheres", t.loaded_spheres},
                    {"coordination_number", h.coordination},
                    {"rattlers", t.rattlers},
                    {"floating_clusters", t.floating_clusters},
                    {"floating_spheres", t.floating_spheres},
                    {"spanning_components", t.spanning_components}};
  doc["solver"] = {{"path", "static"},
                   {"why",
                    "undamaged linear elastic bonded network at small strain: its "
                    "equilibrium is solved directly, no time stepping"},
                   {"load_cases", s.cases},
                   {"converged", s.converged},
                   {"iterations", s.iterations},
                   {"estimated_error", s.estimated_error},
                   {"relative_residual", s.relative_residual},
                   {"asymmetry", s.asymmetry}};
  doc["timings"] = {
      {"bonding", h.seconds_bonding}, {"setup", h.seconds_setup}, {"solve", h.seconds_solve}};
  return doc;
}

void emit_json(const nlohmann::json& doc, const std::string& path) {
  if (path.empty() || path == "-") {
    std::cout << doc.dump(2) << "\n";
  } else {
    write_file_atomically(path, doc.dump(2) + "\n");
  }
}

double peak_memory_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);
}

}  // namespace dem::app
