// Explicit run reports.
// SPDX-License-Identifier: MIT
#include "apps/explicit_report.hpp"

#include <cstdio>

#include "apps/report.hpp"

namespace dem::app {
namespace {

nlohmann::json voigt_json(const Vector6d& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }

const char* kind_name(ExplicitTestKind kind) {
  switch (kind) {
    case ExplicitTestKind::uniaxial_tension:
      return "uniaxial_tension";
    case ExplicitTestKind::simple_shear:
      return "simple_shear";
    case ExplicitTestKind::pure_strain:
      return "pure_strain";
  }
  return "?";
}

nlohmann::json run_json(const ExplicitTestResult& r) {
  nlohmann::json j = {{"kind", kind_name(r.kind)},
                      {"component", r.component},
                      {"converged", r.converged},
                      {"stop", r.stop},
                      {"steps", r.steps},
                      {"simulated_time", r.simulated_time},
                      {"wall_seconds", r.wall_seconds},
                      {"modulus", r.modulus},
                      {"strain", voigt_json(r.strain)},
                      {"stress", voigt_json(r.stress)},
                      {"unbalanced_force_ratio", r.unbalanced_force_ratio},
                      {"settle_range", r.settle_range}};
  if (r.kind == ExplicitTestKind::uniaxial_tension) {
    j["poisson"] = {r.poisson[0], r.poisson[1]};
    j["servo_error"] = r.servo_error;
  }
  if (r.kind == ExplicitTestKind::pure_strain) j["column"] = voigt_json(r.column);
  return j;
}

}  // namespace

nlohmann::json explicit_report(const ExplicitHomogenization& h, const ExplicitOptions& options,
                               const std::string& why) {
  nlohmann::json doc;
  doc["format"] = "dempc-result";
  doc["version"] = 1;
  doc["units"] = "SI";
  doc["conventions"] = {
      {"stress", "Love-Weber average over bonds and contacts, tension positive [Pa]"},
      {"strain", "Green-Lagrange strain of the periodic frame"},
      {"voigt_order", "11, 22, 33, 23, 13, 12 with engineering shear strains"},
      {"nu", "-eps_lateral/eps_axial in servo-controlled tension, lateral stresses at target"},
      {"G", "tau/gamma in simple shear, every other strain held (servo off)"},
      {"isotropic", "means of the three E_i, six nu_ij and three G_ij lab-test values"}};
  nlohmann::json stiffness = {{"cubic", matrix_json(h.cubic)}};
  if (options.tests != ExplicitTests::cubic) stiffness["orthotropic"] = matrix_json(h.orthotropic);
  if (h.has_full_stiffness) stiffness["voigt"] = matrix_json(h.C);
  doc["stiffness"] = stiffness;
  const LabTests& t = h.tests;
  doc["tension"] = {{"E", {t.E[0], t.E[1], t.E[2]}},
                    {"nu",
                     {{"12", t.nu(0, 1)},
                      {"13", t.nu(0, 2)},
                      {"21", t.nu(1, 0)},
                      {"23", t.nu(1, 2)},
                      {"31", t.nu(2, 0)},
                      {"32", t.nu(2, 1)}}}};
  doc["shear"] = {{"G23", t.G[0]}, {"G13", t.G[1]}, {"G12", t.G[2]}};
  doc["isotropic"] = {
      {"E", h.isotropic.E}, {"nu", h.isotropic.nu}, {"G", h.isotropic.G}, {"K", h.isotropic.K}};
  const NetworkTopology& topo = h.topology;
  doc["network"] = {{"bonds", h.bonds},
                    {"coordination_number", h.coordination},
                    {"rattlers", topo.rattlers},
                    {"floating_clusters", topo.floating_clusters},
                    {"floating_spheres", topo.floating_spheres},
                    {"spanning_components", topo.spanning_components}};
  nlohmann::json runs = nlohmann::json::array();
  for (const ExplicitTestResult& r : h.runs) runs.push_back(run_json(r));
  doc["solver"] = {
      {"path", "explicit"},
      {"why", why},
      {"tests", to_string(options.tests)},
      {"converged", h.converged},
      {"steps", h.steps},
      {"strain", options.strain},
      {"ramp_steps", options.ramp_steps},
      {"damping",
       {{"local", options.damping.local}, {"viscous_per_step", options.damping.viscous}}},
      {"time_step",
       {{"dt", h.time_step.dt},
        {"reduced", h.time_step.reduced},
        {"message", h.time_step.message},
        {"critical_physical", h.physical.critical},
        {"critical_used", h.scaled.critical}}},
      {"density_scaling",
       {{"enabled", h.density_scaled},
        {"mass_scale_min", h.mass_scale_min},
        {"mass_scale_max", h.mass_scale_max},
        {"density", options.density}}},
      {"servo", {{"gain_alpha", options.servo_gain}, {"lateral_stress", options.lateral_stress}}},
      {"stop",
       {{"settle_tolerance", options.settle_tolerance},
        {"settle_window", options.settle_window},
        {"stress_tolerance", options.stress_tolerance},
        {"force_ratio_tolerance", options.force_ratio_tolerance}}},
      {"contacts",
       {{"enabled", options.contacts.enabled}, {"friction", options.contacts.friction}}},
      {"runs", runs}};
  doc["timings"] = {
      {"bonding", h.seconds_bonding}, {"setup", h.seconds_setup}, {"tests", h.seconds_tests}};
  return doc;
}

void print_explicit_summary(const ExplicitHomogenization& h, std::ostream& os) {
  char line[320];
  os << "cubic C [GPa] (paper Eq. 3), Voigt order 11 22 33 23 13 12, engineering shear:\n";
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      std::snprintf(line, sizeof line, "%9.3f", h.cubic(i, j) / 1e9);
      os << line;
    }
    os << "\n";
  }
  std::snprintf(line, sizeof line,
                "isotropic (explicit lab-test means): E = %.4f GPa, nu = %.5f, G = %.4f GPa\n",
                h.isotropic.E / 1e9, h.isotropic.nu, h.isotropic.G / 1e9);
  os << line;
  std::snprintf(line, sizeof line, "explicit: %zu tests, %ld steps, dt %.3e s%s, %s; %.2f s\n",
                h.runs.size(), h.steps, h.time_step.dt, h.density_scaled ? " (density scaled)" : "",
                h.converged ? "all settled" : "NOT all settled", h.seconds_tests);
  os << line;
}

}  // namespace dem::app
