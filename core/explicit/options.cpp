// Validation of the explicit options and the choice of engine.
// SPDX-License-Identifier: MIT
#include "core/explicit/options.hpp"

#include <iterator>
#include <sstream>

#include "core/error.hpp"

namespace dem {
namespace {

template <typename T>
void check_range(const std::string& field, const std::string& key, T value, T min, T max,
                 const char* what) {
  if (!(value >= min && value <= max)) {
    std::ostringstream msg;
    msg << field << "." << key << " must be " << what << ", got " << value;
    throw InputError(msg.str());
  }
}

}  // namespace

std::string to_string(ExplicitTests tests) {
  switch (tests) {
    case ExplicitTests::cubic:
      return "cubic";
    case ExplicitTests::orthotropic:
      return "orthotropic";
    case ExplicitTests::strain_paths:
      return "strain_paths";
  }
  return "?";
}

ExplicitTests explicit_tests_from_string(const std::string& name, const std::string& field) {
  if (name == "cubic") return ExplicitTests::cubic;
  if (name == "orthotropic") return ExplicitTests::orthotropic;
  if (name == "strain_paths") return ExplicitTests::strain_paths;
  throw InputError(field + " must be \"cubic\", \"orthotropic\" or \"strain_paths\", got \"" +
                   name + "\"");
}

void validate(const ExplicitOptions& o, const std::string& f) {
  check_range(f, "strain", o.strain, 1e-12, 0.1, "in [1e-12, 0.1]");
  check_range(f, "ramp_steps", o.ramp_steps, 1, 100000000, "an integer in [1, 1e8]");
  check_range(f, "local_damping", o.damping.local, 0.0, 0.999, "in [0, 0.999]");
  check_range(f, "viscous_damping", o.damping.viscous, 0.0, 1.0, "in [0, 1] (per step)");
  check_range(f, "density", o.density, 1e-300, 1e300, "a density > 0 kg/m^3");
  check_range(f, "time_step", o.time_step, 0.0, 1e300, "a step >= 0 s (0 = automatic)");
  check_range(f, "time_step_safety", o.time_step_safety, 1e-6, 1.0, "in (0, 1]");
  check_range(f, "servo_gain", o.servo_gain, 1e-9, 1.0, "in (0, 1]");
  check_range(f, "lateral_stress", o.lateral_stress, -1e300, 1e300, "finite [Pa]");
  check_range(f, "stress_tolerance", o.stress_tolerance, 1e-14, 1.0, "in [1e-14, 1]");
  check_range(f, "settle_tolerance", o.settle_tolerance, 1e-14, 1.0, "in [1e-14, 1]");
  check_range(f, "settle_window", o.settle_window, 2, 1000000, "an integer in [2, 1e6]");
  check_range(f, "force_ratio_tolerance", o.force_ratio_tolerance, 0.0, 1.0, "in [0, 1]");
  check_range(f, "measure_interval", o.measure_interval, 1, 1000000, "an integer in [1, 1e6]");
  check_range(f, "max_steps", o.max_steps, 1L, 1000000000L, "an integer in [1, 1e9]");
  if (o.contacts.enabled) {
    const std::string c = f + ".contacts";
    check_range(c, "modulus", o.contacts.modulus, 0.0, 1e300, ">= 0 Pa (0 = the bond material's)");
    check_range(c, "stiffness_ratio", o.contacts.stiffness_ratio, 0.0, 1e300,
                ">= 0 (0 = the bond material's)");
    check_range(c, "friction", o.contacts.friction, 0.0, 1e6, ">= 0");
    check_range(c, "skin", o.contacts.skin, 1e-6, 10.0, "in [1e-6, 10] mean radii");
  }
}

std::string to_string(SolverType type) {
  switch (type) {
    case SolverType::static_equilibrium:
      return "static";
    case SolverType::explicit_dem:
      return "explicit";
    case SolverType::automatic:
      return "auto";
  }
  return "?";
}

SolverType solver_type_from_string(const std::string& name, const std::string& field) {
  std::string allowed;
  for (std::size_t k = 0; k < std::size(kAllSolverTypes); ++k) {
    const SolverType type = kAllSolverTypes[k];
    if (name == to_string(type)) return type;
    if (k > 0) allowed += k + 1 == std::size(kAllSolverTypes) ? " or " : ", ";
    allowed += "\"" + to_string(type) + "\"";
  }
  throw InputError(field + " must be " + allowed + ", got \"" + name + "\"");
}

SolverPath choose_solver_path(SolverType type, const ExplicitOptions& options) {
  SolverPath p;
  if (type == SolverType::static_equilibrium) {
    p.why =
        "solver.type \"static\" requested: the equilibrium of the linear bond network is "
        "solved directly, no time stepping";
    return p;
  }
  if (type == SolverType::explicit_dem) {
    p.is_explicit = true;
    p.why =
        "solver.type \"explicit\" requested: damped explicit DEM with periodic-frame "
        "distortion and servo control (the paper's method)";
    return p;
  }
  std::ostringstream why;
  if (options.contacts.enabled) {
    p.is_explicit = true;
    why << "auto: unbonded frictional contacts are not a linear elastic bonded network, so the "
           "explicit path runs";
  } else if (options.strain > kSmallStrainLimit) {
    p.is_explicit = true;
    why << "auto: strain " << options.strain << " is above the small-strain limit "
        << kSmallStrainLimit << ", so the explicit (geometrically exact) path runs";
  } else {
    why << "auto: linear elastic bonded network at small strain (" << options.strain
        << " <= " << kSmallStrainLimit
        << ", no unbonded contacts): the static equilibrium is exact and needs no time stepping";
  }
  p.why = why.str();
  return p;
}

}  // namespace dem
