// Explicit virtual lab tests: set-up of masses and time step, test loop with stop criteria, and the
// tensors of the paper's sections 3.7.1 and 3.7.2.
// SPDX-License-Identifier: MIT
#include "core/explicit/lab_test.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

#include "core/elasticity/voigt.hpp"
#include "core/error.hpp"
#include "core/timing.hpp"

namespace dem {
ExplicitModel build_explicit_model(const Sample& sample, const ExplicitOptions& options) {
  validate(options, "solver");
  for (std::size_t k = 0; k < sample.materials.size(); ++k) {
    const std::string name =
        k < sample.phase_names.size() ? sample.phase_names[k] : "phase " + std::to_string(k);
    validate(sample.materials[k], "materials." + name);
  }
  ExplicitModel m;
  auto start = std::chrono::steady_clock::now();
  const Packing& p = sample.packing;
  const std::vector<Bond> bonds = build_bonds(p, sample.phase, sample.materials, sample.bonding);
  m.topology = analyse_topology(p.x.size(), bonds);
  m.bonds = bonds.size();
  const std::size_t bonded_spheres = p.x.size() - m.topology.rattlers;
  m.coordination = bonded_spheres ? 2.0 * static_cast<double>(bonds.size()) / bonded_spheres : 0.0;
  m.seconds_bonding = seconds_since(start);

  start = std::chrono::steady_clock::now();
  std::unique_ptr<ContactSet> contacts;
  if (options.contacts.enabled) {
    const BondMaterial& matrix = sample.materials.at(0);
    const double modulus =
        options.contacts.modulus > 0.0 ? options.contacts.modulus : matrix.E_star;
    const double ratio =
        options.contacts.stiffness_ratio > 0.0 ? options.contacts.stiffness_ratio : matrix.K_star;
    contacts =
        std::make_unique<ContactSet>(p.radius, bonds, modulus, ratio, options.contacts.friction,
                                     options.contacts.skin * mean_radius(p));
  }
  const SphereInertia physical =
      solid_sphere_inertia(p.radius, std::vector<double>(p.x.size(), options.density));
  // A first integrator with physical masses gives the stiffness blocks (with contact candidates).
  auto integrator = std::make_unique<ExplicitIntegrator>(p.cell, p.x, p.radius, bonds, physical,
                                                         1.0, options.damping, std::move(contacts),
                                                         contact_point(sample.bonding.law));
  const std::vector<Matrix6d> blocks = integrator->stiffness_blocks();
  m.physical = critical_time_step(blocks, physical, options.damping.local);
  m.time_step = choose_time_step(options.time_step, m.physical, options.time_step_safety,
                                 options.refuse_unstable_time_step);
  SphereInertia used = physical;
  if (options.density_scaling) {
    used = equalised_inertia(blocks, physical, m.time_step.dt, options.time_step_safety,
                             options.damping.local);
    m.density_scaled = true;
    m.mass_scale_min = INFINITY;
    m.mass_scale_max = 0.0;
    for (std::size_t s = 0; s < used.mass.size(); ++s) {
      const double r = used.mass[s] / physical.mass[s];
      m.mass_scale_min = std::min(m.mass_scale_min, r);
      m.mass_scale_max = std::max(m.mass_scale_max, r);
    }
    m.time_step.message += "; density scaling: masses x [" + std::to_string(m.mass_scale_min) +
                           ", " + std::to_string(m.mass_scale_max) +
                           "] so every sphere has the same time-step limit (quasi-static)";
  }
  m.scaled = critical_time_step(blocks, used, options.damping.local);
  integrator->set_inertia(used, m.time_step.dt);
  m.integrator = std::move(integrator);
  m.affine = m.integrator->affine_stiffness();
  m.seconds_setup = seconds_since(start);
  return m;
}

ExplicitTestResult run_explicit_test(ExplicitModel& model, ExplicitTestKind kind, int component,
                                     const ExplicitOptions& options) {
  ExplicitIntegrator& integ = *model.integrator;
  LoadPath path;
  switch (kind) {
    case ExplicitTestKind::uniaxial_tension:
      path = uniaxial_tension(component, options.strain, options.lateral_stress);
      break;
    case ExplicitTestKind::simple_shear:
      path = simple_shear(component, options.strain);
      break;
    case ExplicitTestKind::pure_strain:
      path = pure_strain(component, options.strain);
      break;
  }
  path.ramp_steps = options.ramp_steps;
  const auto start = std::chrono::steady_clock::now();
  integ.reset();
  const FrameControl control(path, model.affine, options.servo_gain, options.measure_interval);

  ExplicitTestResult r;
  r.kind = kind;
  r.component = component;
  // The values whose settling ends the test, and the scale each is compared with.
  std::vector<int> stress_watch, strain_watch;
  int axis = component;
  if (kind == ExplicitTestKind::uniaxial_tension) {
    stress_watch = {component};
    for (int d = 0; d < 3; ++d)
      if (d != component) strain_watch.push_back(d);
  } else if (kind == ExplicitTestKind::simple_shear) {
    stress_watch = {component};
  } else {
    stress_watch = {0, 1, 2, 3, 4, 5};
  }
  const std::size_t watched = stress_watch.size() + strain_watch.size();
  std::deque<std::vector<double>> window;
  const Eigen::Matrix3d h0 = integ.h_reference();
  Vector6d stress = Vector6d::Zero(), strain = Vector6d::Zero();
  // Divergence guard (see run_explicit_test's doc): the energy put in so far and the scale of the
  // servo-held strains.
  const double volume = std::abs(h0.determinant());
  double initial_energy = 0.0, work = 0.0, affine_energy = 0.0;
  Vector6d last_stress = Vector6d::Zero(), last_strain = Vector6d::Zero();
  double servo_strain_scale = std::abs(options.strain);
  for (int k = 0; k < 6; ++k) {
    if (path.drive[k] == FrameDrive::stress) {
      servo_strain_scale += std::abs(path.target[k]) / model.affine(k, k);
    }
  }
  bool settled = false;
  long step = 0;
  for (; step < options.max_steps; ++step) {
    const bool measure = step % options.measure_interval == 0;
    integ.compute_forces(measure, step == 0);
    if (measure) {
      stress = voigt_stress(integ.measurement().stress);
      strain = frame_strain(integ.h(), h0);
      if (step == 0) initial_energy = std::max(0.0, integ.measurement().potential_energy);
    }
    integ.advance(control.velocity_gradient(step, stress, integ.dt()));
    if (!measure) continue;
    const ExplicitMeasurement& m = integ.measurement();
    // Only the strain-driven components count: a servo that chases an unstable stress moves its
    // strains in step with it and would otherwise raise the budget as fast as the instability.
    Vector6d driven = strain, driven_step = strain - last_strain;
    for (int k = 0; k < 6; ++k) {
      if (path.drive[k] == FrameDrive::stress) driven[k] = driven_step[k] = 0.0;
    }
    work += 0.5 * volume * std::abs((stress + last_stress).dot(driven_step));
    affine_energy = std::max(affine_energy, 0.5 * volume * driven.dot(model.affine * driven));
    last_stress = stress;
    last_strain = strain;
    const double budget = initial_energy + work + affine_energy;
    if (m.kinetic_energy > kDivergenceEnergyFactor * budget) {
      std::ostringstream msg;
      msg << "explicit test diverged after " << step + 1 << " steps: kinetic energy "
          << m.kinetic_energy << " J exceeds " << kDivergenceEnergyFactor
          << " x the energy the loading put in (" << budget << " J); time step " << integ.dt()
          << " s is above the stable limit of the network (solver.time_step, "
             "solver.time_step_safety in (0, 1]) or the servo is unstable (solver.servo_gain)";
      throw NumericalError(msg.str());
    }
    for (int k = 0; k < 6; ++k) {
      if (path.drive[k] == FrameDrive::stress &&
          std::abs(strain[k]) > kDivergenceStrainFactor * servo_strain_scale) {
        std::ostringstream msg;
        msg << "explicit test diverged after " << step + 1 << " steps: servo-held strain "
            << strain[k] << " (Voigt component " << k << ") exceeds " << kDivergenceStrainFactor
            << " x its scale " << servo_strain_scale
            << "; the servo gain is too high for the stiffness it controls (solver.servo_gain = "
            << options.servo_gain
            << ", allowed (0, 1] with the affine stiffness as estimate) or the time step "
            << integ.dt() << " s is unstable";
        throw NumericalError(msg.str());
      }
    }
    if (options.record_history) {
      r.history.push_back({step, seconds_since(start), strain, stress, m.unbalanced_force_ratio});
    }
    if (!control.ramp_done(step)) continue;
    std::vector<double> values;
    values.reserve(watched);
    for (int k : stress_watch) values.push_back(stress[k]);
    for (int k : strain_watch) values.push_back(strain[k]);
    window.push_back(std::move(values));
    if (window.size() > static_cast<std::size_t>(options.settle_window)) window.pop_front();
    if (window.size() < static_cast<std::size_t>(options.settle_window)) continue;
    const double stress_scale = std::abs(stress[axis]);
    const double strain_scale = std::abs(strain[axis]);
    double range = 0.0;
    for (std::size_t q = 0; q < watched; ++q) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& v : window) {
        lo = std::min(lo, v[q]);
        hi = std::max(hi, v[q]);
      }
      const double scale = q < stress_watch.size() ? stress_scale : strain_scale;
      range = std::max(range, scale > 0.0 ? (hi - lo) / scale : INFINITY);
    }
    r.settle_range = range;
    r.servo_error = stress_scale > 0.0 ? control.servo_error(stress) / stress_scale : 0.0;
    r.unbalanced_force_ratio = m.unbalanced_force_ratio;
    if (range <= options.settle_tolerance && r.servo_error <= options.stress_tolerance &&
        (options.force_ratio_tolerance <= 0.0 ||
         m.unbalanced_force_ratio <= options.force_ratio_tolerance)) {
      settled = true;
      ++step;
      break;
    }
  }
  r.converged = settled;
  r.steps = step;
  r.simulated_time = integ.time();
  r.wall_seconds = seconds_since(start);
  r.strain = strain;
  r.stress = stress;
  std::ostringstream why;
  if (settled) {
    why << "settled: range " << r.settle_range << " <= " << options.settle_tolerance;
    if (control.has_servo())
      why << ", servo error " << r.servo_error << " <= " << options.stress_tolerance;
    if (options.force_ratio_tolerance > 0.0) {
      why << ", unbalanced force ratio " << r.unbalanced_force_ratio
          << " <= " << options.force_ratio_tolerance;
    }
  } else {
    why << "max_steps " << options.max_steps << " reached (range " << r.settle_range
        << ", servo error " << r.servo_error << ")";
  }
  r.stop = why.str();
  switch (kind) {
    case ExplicitTestKind::uniaxial_tension: {
      r.modulus = stress[axis] / strain[axis];
      int q = 0;
      for (int d = 0; d < 3; ++d)
        if (d != axis) r.poisson[q++] = -strain[d] / strain[axis];
      break;
    }
    case ExplicitTestKind::simple_shear:
      r.modulus = stress[axis] / strain[axis];
      break;
    case ExplicitTestKind::pure_strain:
      r.column = stress / strain[axis];
      r.modulus = r.column[axis];
      break;
  }
  return r;
}

ExplicitHomogenization explicit_homogenize(const Sample& sample, const ExplicitOptions& options) {
  ExplicitModel model = build_explicit_model(sample, options);
  ExplicitHomogenization h;
  const auto start = std::chrono::steady_clock::now();
  auto run = [&](ExplicitTestKind kind, int component) {
    h.runs.push_back(run_explicit_test(model, kind, component, options));
    return h.runs.back();
  };
  switch (options.tests) {
    case ExplicitTests::cubic: {
      const ExplicitTestResult t = run(ExplicitTestKind::uniaxial_tension, 0);
      const ExplicitTestResult s = run(ExplicitTestKind::simple_shear, 5);
      const double nu = 0.5 * (t.poisson[0] + t.poisson[1]);
      h.tests.E.setConstant(t.modulus);
      h.tests.nu.setConstant(nu);
      h.tests.nu.diagonal().setZero();
      h.tests.G.setConstant(s.modulus);
      h.isotropic = lab_average(h.tests);
      h.cubic = cubic_tensor(h.isotropic);
      break;
    }
    case ExplicitTests::orthotropic: {
      for (int a = 0; a < 3; ++a) {
        const ExplicitTestResult t = run(ExplicitTestKind::uniaxial_tension, a);
        h.tests.E[a] = t.modulus;
        int q = 0;
        for (int d = 0; d < 3; ++d)
          if (d != a) h.tests.nu(a, d) = t.poisson[q++];
      }
      for (int k = 3; k < 6; ++k) h.tests.G[k - 3] = run(ExplicitTestKind::simple_shear, k).modulus;
      h.isotropic = lab_average(h.tests);
      h.cubic = cubic_tensor(h.isotropic);
      h.orthotropic = orthotropic_tensor(h.tests);
      break;
    }
    case ExplicitTests::strain_paths: {
      for (int k = 0; k < 6; ++k) h.C.col(k) = run(ExplicitTestKind::pure_strain, k).column;
      h.C = 0.5 * (h.C + h.C.transpose()).eval();
      h.has_full_stiffness = true;
      h.tests = lab_tests(h.C);
      h.isotropic = lab_average(h.tests);
      h.cubic = cubic_tensor(h.isotropic);
      h.orthotropic = orthotropic_tensor(h.tests);
      break;
    }
  }
  h.converged = std::all_of(h.runs.begin(), h.runs.end(),
                            [](const ExplicitTestResult& r) { return r.converged; });
  for (const ExplicitTestResult& r : h.runs) h.steps += r.steps;
  h.seconds_tests = seconds_since(start);
  h.physical = model.physical;
  h.scaled = model.scaled;
  h.time_step = model.time_step;
  h.density_scaled = model.density_scaled;
  h.mass_scale_min = model.mass_scale_min;
  h.mass_scale_max = model.mass_scale_max;
  h.bonds = model.bonds;
  h.topology = model.topology;
  h.coordination = model.coordination;
  h.seconds_bonding = model.seconds_bonding;
  h.seconds_setup = model.seconds_setup;
  return h;
}

}  // namespace dem
