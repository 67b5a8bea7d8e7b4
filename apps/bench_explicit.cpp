// Explicit benchmark rows.
// SPDX-License-Identifier: MIT
#include "apps/bench_explicit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "core/explicit/lab_test.hpp"
#include "core/packing/generator.hpp"
#include "core/parallel.hpp"
#include "core/statics/homogenization.hpp"
#include "core/timing.hpp"

namespace dem::app {
namespace {

struct Profile {
  const char* name;
  double local, viscous;
  bool density_scaling;
};

// "paper" is the explicit path's default (PFC local damping 0.7, density scaling); "physical" the
// same damping with solid-sphere masses.
const DampingOptions kPaperDamping;
const Profile kProfiles[] = {
    {"paper", kPaperDamping.local, kPaperDamping.viscous, ExplicitOptions{}.density_scaling},
    {"fast", 0.0, 0.3, true},
    {"physical", kPaperDamping.local, kPaperDamping.viscous, false}};

// E and nu a test gives at one measurement, and the static answer for the same test.
// Uniaxial strain along x: M = s11/e11, l = (s22 + s33)/(2 e11), the isotropic relations
// nu = l/(M + l), E = (M - l)(M + 2l)/(M + l) (the static answer: the same of C11, C21, C31).
// Servo tension along x: E = s11/e11, nu = -(e22 + e33)/(2 e11) (static: lab_tests of C).
struct Moduli {
  double E, nu;
};

Moduli from_uniaxial_strain(double M, double l) {
  return {(M - l) * (M + 2.0 * l) / (M + l), l / (M + l)};
}

Moduli measured(ExplicitTestKind kind, const ExplicitHistoryPoint& p) {
  if (kind == ExplicitTestKind::pure_strain) {
    return from_uniaxial_strain(p.stress[0] / p.strain[0],
                                0.5 * (p.stress[1] + p.stress[2]) / p.strain[0]);
  }
  return {p.stress[0] / p.strain[0], -0.5 * (p.strain[1] + p.strain[2]) / p.strain[0]};
}

nlohmann::json test_row(ExplicitModel& model, ExplicitTestKind kind, const ExplicitOptions& o,
                        const Moduli& reference, int repeats) {
  std::vector<ExplicitTestResult> runs;
  for (int r = 0; r < repeats; ++r) runs.push_back(run_explicit_test(model, kind, 0, o));
  const ExplicitTestResult& first = runs.front();
  std::vector<double> err;
  for (const ExplicitHistoryPoint& p : first.history) {
    const Moduli m = measured(kind, p);
    err.push_back(moduli_error(m.E, m.nu, reference.E, reference.nu));
  }
  nlohmann::json row;
  for (const auto& [key, tol] : {std::pair<const char*, double>{"1pct", 1e-2}, {"0.1pct", 1e-3}}) {
    const long k = settled_within(err, tol);
    if (k < 0) {
      row["steps_" + std::string(key)] = nullptr;
      row["wall_" + std::string(key) + "_s"] = nullptr;
      continue;
    }
    std::vector<double> wall;
    for (const ExplicitTestResult& r : runs) wall.push_back(r.history[k].wall_seconds);
    // The step counts the measurement's own step: steps done = index of the point + 1.
    row["steps_" + std::string(key)] = first.history[k].step + 1;
    row["wall_" + std::string(key) + "_s"] = median(wall);
  }
  std::vector<double> wall;
  for (const ExplicitTestResult& r : runs) wall.push_back(r.wall_seconds);
  const Moduli final_moduli = measured(kind, first.history.back());
  row["steps_settled"] = first.steps;
  row["wall_settled_s"] = median(wall);
  row["converged"] = first.converged;
  row["E_error_final"] = final_moduli.E / reference.E - 1.0;
  row["nu_error_final"] = final_moduli.nu / reference.nu - 1.0;
  row["E_static"] = reference.E;
  row["nu_static"] = reference.nu;
  return row;
}

}  // namespace

Sample bench_cell(Packing packing, double K_star, double gap_ratio) {
  Sample sample;
  sample.phase.assign(packing.x.size(), 0);
  sample.packing = std::move(packing);
  sample.materials = {{kBenchEStar, K_star, BondMaterial{}.radius_factor}};
  sample.bonding.gap_ratio = gap_ratio;
  return sample;
}

double moduli_error(double E, double nu, double E_ref, double nu_ref) {
  const double e = std::max(std::abs(E / E_ref - 1.0), std::abs(nu / nu_ref - 1.0));
  return std::isfinite(e) ? e : INFINITY;
}

long settled_within(const std::vector<double>& error, double level) {
  long first = -1;
  for (std::size_t k = 0; k < error.size(); ++k) {
    if (error[k] > level)
      first = -1;
    else if (first < 0)
      first = static_cast<long>(k);
  }
  return first;
}

nlohmann::json bench_explicit(const ExplicitBenchOptions& options) {
  const int threads = max_threads();
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t n : options.sizes) {
    PackingSpec spec;
    spec.particles = n;
    const Sample sample = bench_cell(generate_packing(spec), options.K_star, options.gap_ratio);
    StaticSolverOptions so;
    so.tolerance = kStaticReferenceTolerance;
    const Homogenization h = homogenize(sample, so);
    const Matrix6d& C = h.solution.C;
    const Moduli strain_ref = from_uniaxial_strain(C(0, 0), 0.5 * (C(1, 0) + C(2, 0)));
    const Moduli tension_ref = {h.tests.E[0], 0.5 * (h.tests.nu(0, 1) + h.tests.nu(0, 2))};
    for (const Profile& profile : kProfiles) {
      ExplicitOptions o;
      o.damping.local = profile.local;
      o.damping.viscous = profile.viscous;
      o.density_scaling = profile.density_scaling;
      o.record_history = true;
      std::vector<double> setup;
      ExplicitModel model;
      for (int r = 0; r < options.repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        model = build_explicit_model(sample, o);
        setup.push_back(seconds_since(start));
      }
      // Plain stepping: forces without measurement and the update, the strain held.
      ExplicitIntegrator& integ = *model.integrator;
      std::vector<double> step_time;
      for (int r = 0; r < options.repeats; ++r) {
        integ.reset();
        const auto start = std::chrono::steady_clock::now();
        for (int k = 0; k < options.stepping_steps; ++k) {
          integ.compute_forces(false);
          integ.advance(Eigen::Matrix3d::Zero());
        }
        step_time.push_back(seconds_since(start) / options.stepping_steps);
      }
      const double step = median(step_time);
      nlohmann::json row = {
          {"particles", n},
          {"bonds", model.bonds},
          {"threads", threads},
          {"profile", profile.name},
          {"local_damping", profile.local},
          {"viscous_damping", profile.viscous},
          {"density_scaling", profile.density_scaling},
          {"dt", model.time_step.dt},
          {"setup_s", median(setup)},
          {"step_ms", 1e3 * step},
          {"step_ms_min", 1e3 * *std::min_element(step_time.begin(), step_time.end())},
          {"bond_updates_per_s", static_cast<double>(model.bonds) / step},
          {"static_solve_s", h.seconds_solve}};
      row["uniaxial_strain"] =
          test_row(model, ExplicitTestKind::pure_strain, o, strain_ref, options.repeats);
      row["servo_tension"] =
          test_row(model, ExplicitTestKind::uniaxial_tension, o, tension_ref, options.repeats);
      const auto show = [](const nlohmann::json& t, const char* key) {
        return t[key].is_null() ? std::string("-") : std::to_string(t[key].get<long>());
      };
      std::fprintf(stderr,
                   "bench explicit: N=%zu %-8s step %.2f ms (%.1f M bond updates/s), setup %.3f s;"
                   " strain test 0.1%% at step %s (%.3f s), servo test 0.1%% at step %s (%.3f s)\n",
                   n, profile.name, 1e3 * step, model.bonds / step / 1e6, median(setup),
                   show(row["uniaxial_strain"], "steps_0.1pct").c_str(),
                   row["uniaxial_strain"]["wall_0.1pct_s"].is_null()
                       ? NAN
                       : row["uniaxial_strain"]["wall_0.1pct_s"].get<double>(),
                   show(row["servo_tension"], "steps_0.1pct").c_str(),
                   row["servo_tension"]["wall_0.1pct_s"].is_null()
                       ? NAN
                       : row["servo_tension"]["wall_0.1pct_s"].get<double>());
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace dem::app
