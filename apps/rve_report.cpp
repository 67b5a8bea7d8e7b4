// Reports of RVE results.
// SPDX-License-Identifier: MIT
#include "apps/rve_report.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

#include "apps/reference_io.hpp"
#include "apps/report.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem::app {
namespace {

nlohmann::json moduli_json(const IsotropicModuli& m) {
  return {{"E", m.E}, {"nu", m.nu}, {"G", m.G}, {"K", m.K}};
}

}  // namespace

nlohmann::json rve_result_json(const RveResult& r, const RvePhases& phases) {
  const Homogenization& h = r.periodic;
  nlohmann::json doc = homogenization_report(h);
  doc["format"] = "dempc-rve-result";
  doc["version"] = 1;
  doc["rve"] = {
      {"layout", to_string(r.spec.layout)},     {"kind", to_string(r.spec.kind)},
      {"target_fraction", r.spec.fraction},     {"cells", r.spec.cells},
      {"inclusion_radius", r.inclusion_radius}, {"interface_rule", to_string(r.rules.interface)},
      {"pore_rule", to_string(r.rules.pore)}};
  doc["phases"] = {{"matrix",
                    {{"name", phases.matrix_name},
                     {"E_star", phases.matrix.E_star},
                     {"K_star", phases.matrix.K_star},
                     {"moduli", moduli_json(phases.matrix_moduli)}}}};
  if (r.spec.kind == InclusionKind::solid) {
    doc["phases"]["inclusion"] = {{"name", phases.inclusion_name},
                                  {"E_star", phases.inclusion.E_star},
                                  {"K_star", phases.inclusion.K_star},
                                  {"moduli", moduli_json(phases.inclusion_moduli)}};
  }
  doc["realisations"] = r.realisations;
  doc["standard_error"] = {{"C", matrix_json(r.C_standard_error)},
                           {"C11", r.cubic_standard_error[0]},
                           {"C12", r.cubic_standard_error[1]},
                           {"C44", r.cubic_standard_error[2]}};
  doc["fractions"] = {{"geometric", r.fractions.geometric},
                      {"sphere_volume", r.fractions.sphere_volume},
                      {"bond_count", r.fractions.bond_count}};
  doc["network"]["matrix_bonds"] = r.matrix_bonds;
  doc["network"]["inclusion_bonds"] = r.inclusion_bonds;
  doc["network"]["interface_bonds"] = r.interface_bonds;
  doc["network"]["removed_bonds"] = r.removed_bonds;
  doc["network"]["pore_spheres"] = r.pore_spheres;
  doc["network"]["fragment_clusters"] = r.fragment_clusters;
  doc["network"]["fragment_spheres"] = r.fragment_spheres;
  const Eigen::Vector3d cm = cubic_means(h.solution.C);
  doc["cubic_means"] = {{"C11", cm[0]}, {"C12", cm[1]}, {"C44", cm[2]}};
  nlohmann::json hs;
  for (int k = 0; k < 3; ++k) {
    const FractionComparison& c = r.comparisons[k];
    nlohmann::json& entry = hs[to_string(kAllFractionDefinitions[k])];
    entry = {{"fraction", c.fraction},
             {"lower", moduli_json(c.bounds.lower)},
             {"upper", moduli_json(c.bounds.upper)},
             {"E_deviation", c.E_deviation},
             {"nu_deviation", c.nu_deviation},
             {"E_deviation_hill", c.E_deviation_hill},
             {"nu_deviation_hill", c.nu_deviation_hill}};
    if (r.free_boundary) {
      entry["E_deviation_fbc"] = c.E_deviation_fbc;
      entry["nu_deviation_fbc"] = c.nu_deviation_fbc;
    }
  }
  doc["hashin_shtrikman"] = hs;
  doc["hashin_shtrikman"]["reference_bound"] = r.reference_is_upper ? "upper" : "lower";
  if (r.free_boundary) {
    const FreeBoundaryResult& f = *r.free_boundary;
    doc["free_boundary"] = {{"E", {f.tests.E[0], f.tests.E[1], f.tests.E[2]}},
                            {"isotropic", {{"E", f.isotropic.E}, {"nu", f.isotropic.nu}}},
                            {"spheres", f.spheres},
                            {"bonds", f.bonds},
                            {"cut_bonds", f.cut_bonds},
                            {"iterations", f.iterations},
                            {"converged", f.converged},
                            {"relative_residual", f.relative_residual}};
  }
  doc["timings"]["rve_total"] = r.seconds;
  return doc;
}

std::string rve_csv_header() {
  return "series,kind,rule,target_fraction,f_geometric,f_sphere_volume,f_bond_count,E,nu,G,"
         "C11,C12,C44,zener,hs_lower_E,hs_lower_nu,hs_upper_E,hs_upper_nu,E_dev_geometric,"
         "nu_dev_geometric,E_dev_sphere_volume,nu_dev_sphere_volume,E_dev_bond_count,"
         "nu_dev_bond_count,hill_E,hill_nu,E_dev_hill_geometric,nu_dev_hill_geometric,fbc_E,fbc_nu,"
         "seconds";
}

std::string rve_csv_row(const std::string& series, const RveResult& r) {
  const Homogenization& h = r.periodic;
  const Eigen::Vector3d cm = cubic_means(h.solution.C);
  const FractionComparison& g = r.comparisons[0];
  char line[1024];
  std::snprintf(
      line, sizeof line,
      "%s,%s,%s,%.6g,%.6f,%.6f,%.6f,%.6e,%.6f,%.6e,%.6e,%.6e,%.6e,%.6f,%.6e,%.6f,%.6e,%.6f,%.6e,"
      "%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6f,%.6e,%.6e,%.6e,%.6f,%.3f",
      series.c_str(), to_string(r.spec.kind).c_str(),
      r.spec.kind == InclusionKind::pore ? to_string(r.rules.pore).c_str()
                                         : to_string(r.rules.interface).c_str(),
      r.spec.fraction, r.fractions.geometric, r.fractions.sphere_volume, r.fractions.bond_count,
      h.isotropic.E, h.isotropic.nu, h.isotropic.G, cm[0], cm[1], cm[2], h.zener, g.bounds.lower.E,
      g.bounds.lower.nu, g.bounds.upper.E, g.bounds.upper.nu, g.E_deviation, g.nu_deviation,
      r.comparisons[1].E_deviation, r.comparisons[1].nu_deviation, r.comparisons[2].E_deviation,
      r.comparisons[2].nu_deviation, h.hill.E, h.hill.nu, g.E_deviation_hill, g.nu_deviation_hill,
      r.free_boundary ? r.free_boundary->isotropic.E : 0.0,
      r.free_boundary ? r.free_boundary->isotropic.nu : 0.0, r.seconds);
  return line;
}

void print_rve(const RveResult& r, const RvePhases& phases, std::ostream& os) {
  char line[256];
  const Homogenization& h = r.periodic;
  std::snprintf(line, sizeof line,
                "RVE: %s %s %s in %s, target fraction %.4f, inclusion radius %.4g m, rule %s\n",
                to_string(r.spec.layout).c_str(),
                r.spec.kind == InclusionKind::pore ? "pores" : "inclusions of",
                r.spec.kind == InclusionKind::pore ? "" : phases.inclusion_name.c_str(),
                phases.matrix_name.c_str(), r.spec.fraction, r.inclusion_radius,
                r.spec.kind == InclusionKind::pore ? to_string(r.rules.pore).c_str()
                                                   : to_string(r.rules.interface).c_str());
  os << line;
  if (r.realisations > 1) {
    const Eigen::Vector3d c = cubic_means(h.solution.C), se = r.cubic_standard_error;
    std::snprintf(line, sizeof line,
                  "mean of %zu realisations (inclusion placements in this packing); standard "
                  "error of the mean: C11 %.3f, C12 %.3f, C44 %.3f GPa (%.2f / %.2f / %.2f %%)\n",
                  r.realisations, se[0] / 1e9, se[1] / 1e9, se[2] / 1e9, 100 * se[0] / c[0],
                  100 * se[1] / c[1], 100 * se[2] / c[2]);
    os << line;
  }
  os << "C [GPa] (PBC, Voigt order 11 22 33 23 13 12):\n";
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      std::snprintf(line, sizeof line, "%9.2f", h.solution.C(i, j) / 1e9);
      os << line;
    }
    os << "\n";
  }
  std::snprintf(line, sizeof line,
                "PBC lab tests: E = %.3f GPa, nu = %.4f, G = %.3f GPa, Zener %.4f; bonds %zu "
                "(interface %zu), removed %zu; %zu pore spheres, %zu fragments (%zu spheres)\n",
                h.isotropic.E / 1e9, h.isotropic.nu, h.isotropic.G / 1e9, h.zener, h.bonds,
                r.interface_bonds, r.removed_bonds, r.pore_spheres, r.fragment_clusters,
                r.fragment_spheres);
  os << line;
  if (r.free_boundary) {
    std::snprintf(line, sizeof line, "FBC tension tests: E = %.3f GPa, nu = %.4f (%d iterations)\n",
                  r.free_boundary->isotropic.E / 1e9, r.free_boundary->isotropic.nu,
                  r.free_boundary->iterations);
    os << line;
  }
  std::snprintf(line, sizeof line,
                "Hill isotropic projection of C: E = %.3f GPa, nu = %.4f, G = %.3f GPa\n",
                h.hill.E / 1e9, h.hill.nu, h.hill.G / 1e9);
  os << line;
  os << "fraction definition    f        HS- E    HS- nu   HS+ E    HS+ nu   dev E    dev nu"
     << "  Hill dE  Hill dnu" << (r.free_boundary ? "   FBC dE   FBC dnu" : "")
     << "  (deviation from HS" << (r.reference_is_upper ? "+" : "-") << ")\n";
  for (int k = 0; k < 3; ++k) {
    const FractionComparison& c = r.comparisons[k];
    std::snprintf(line, sizeof line, "%-20s %7.4f %8.2f %8.4f %8.2f %8.4f %7.2f%% %7.2f%%",
                  to_string(kAllFractionDefinitions[k]).c_str(), c.fraction, c.bounds.lower.E / 1e9,
                  c.bounds.lower.nu, c.bounds.upper.E / 1e9, c.bounds.upper.nu, 100 * c.E_deviation,
                  100 * c.nu_deviation);
    os << line;
    std::snprintf(line, sizeof line, " %7.2f%% %7.2f%%", 100 * c.E_deviation_hill,
                  100 * c.nu_deviation_hill);
    os << line;
    if (r.free_boundary) {
      std::snprintf(line, sizeof line, " %7.2f%% %7.2f%%", 100 * c.E_deviation_fbc,
                    100 * c.nu_deviation_fbc);
      os << line;
    }
    os << "\n";
  }
}

void print_reference_comparison(const RveResult& r, const SceneReference* reference,
                                std::ostream& os) {
  char line[256];
  const Eigen::Vector3d dem = cubic_means(r.periodic.solution.C) / 1e9;
  const FractionComparison& g = r.comparisons[0];
  const IsotropicModuli& hs = r.reference_is_upper ? g.bounds.upper : g.bounds.lower;
  const Matrix6d C_hs = isotropic_tensor(hs.E, hs.nu);
  struct Row {
    std::string name;
    Eigen::Vector3d c;
  };
  std::vector<Row> rows = {
      {"this DEM (PBC, cubic means)", dem},
      {std::string("HS") + (r.reference_is_upper ? "+" : "-") + " isotropic at geometric f",
       cubic_means(C_hs) / 1e9}};
  if (reference) {
    const ReferenceFile file = load_reference_file(reference->file);
    const auto found = file.cases.find(reference->name);
    if (found == file.cases.end()) {
      throw InputError(reference->file + ": no reference case \"" + reference->name + "\"");
    }
    const double fraction = found->second.fraction;
    if (std::abs(fraction - r.spec.fraction) > 1e-9) {
      os << "\n(reference case \"" << reference->name << "\" is for fraction " << fraction
         << ", not " << r.spec.fraction << ": published tensors not shown)\n";
      rows.resize(2);
      return print_reference_comparison(r, nullptr, os);
    }
    for (const ReferenceTensor& t : found->second.tensors) rows.push_back({t.name, t.cubic_GPa});
  }
  // Differences are against the last reference row named "continuum" if present, else HS.
  Eigen::Vector3d base = rows[1].c;
  std::string base_name = rows[1].name;
  for (const Row& row : rows)
    if (row.name.find("continuum") != std::string::npos) {
      base = row.c;
      base_name = row.name;
    }
  os << "\nCubic stiffness [GPa]                        C11      C12      C44    (difference vs "
     << base_name << ")\n";
  for (const Row& row : rows) {
    std::snprintf(line, sizeof line, "%-40s %8.2f %8.2f %8.2f   %+6.2f%% %+6.2f%% %+6.2f%%\n",
                  row.name.c_str(), row.c[0], row.c[1], row.c[2], 100 * (row.c[0] / base[0] - 1),
                  100 * (row.c[1] / base[1] - 1), 100 * (row.c[2] / base[2] - 1));
    os << line;
  }
}

}  // namespace dem::app
