// Virtual lab tests by explicit DEM (the paper's method, sections 3.3-3.5 and 3.7):
// servo-controlled uniaxial tension, simple shear and pure strain paths in a distorting periodic
// frame, and the cubic and orthotropic stiffness tensors built from them. SPDX-License-Identifier:
// MIT
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/explicit/contact_set.hpp"
#include "core/explicit/frame_control.hpp"
#include "core/explicit/integrator.hpp"
#include "core/explicit/options.hpp"
#include "core/explicit/time_step.hpp"
#include "core/network/sample.hpp"
#include "core/network/topology.hpp"

namespace dem {

enum class ExplicitTestKind { uniaxial_tension, simple_shear, pure_strain };

/// One measurement of a test.
struct ExplicitHistoryPoint {
  long step = 0;
  double wall_seconds = 0.0;            ///< since the test started [s]
  Vector6d strain = Vector6d::Zero();   ///< frame strain (Voigt, engineering shear) [-]
  Vector6d stress = Vector6d::Zero();   ///< Love-Weber, symmetric part (Voigt) [Pa]
  double unbalanced_force_ratio = 0.0;  ///< [-]
};

/// Result of one test. Moduli as the paper takes them: E = sigma_aa / eps_aa and
/// nu_ab = -eps_bb / eps_aa in tension, G = tau_ab / gamma_ab in simple shear, strain from the
/// frame and stress from Eq. 1.
struct ExplicitTestResult {
  ExplicitTestKind kind = ExplicitTestKind::uniaxial_tension;
  int component = 0;                   ///< axis (tension) or Voigt component (shear, pure strain)
  bool converged = false;              ///< settled within the tolerances before max_steps
  std::string stop;                    ///< why the test ended
  long steps = 0;                      ///< steps run [-]
  double simulated_time = 0.0;         ///< [s]
  double wall_seconds = 0.0;           ///< [s]
  Vector6d strain = Vector6d::Zero();  ///< final frame strain [-]
  Vector6d stress = Vector6d::Zero();  ///< final stress [Pa]
  double modulus = 0.0;                ///< E (tension), G (shear) or C_kk (pure strain) [Pa]
  /// Tension: nu towards the two lateral axes in increasing order (x: nu_xy, nu_xz) [-].
  Eigen::Vector2d poisson = Eigen::Vector2d::Zero();
  Vector6d column = Vector6d::Zero();   ///< stress / strain: column `component` of C (pure strain)
  double unbalanced_force_ratio = 0.0;  ///< at the end [-]
  double servo_error = 0.0;   ///< max |sigma_lateral - target| / |sigma_axial| at the end [-]
  double settle_range = 0.0;  ///< relative range of the monitored values over the last window [-]
  std::vector<ExplicitHistoryPoint> history;  ///< every measurement, if recorded
};

/// A sample prepared for explicit tests: the integrator at its reference state and how its
/// masses and time step were chosen.
struct ExplicitModel {
  std::unique_ptr<ExplicitIntegrator> integrator;
  Matrix6d affine = Matrix6d::Zero();  ///< affine stiffness of the bonds: the servo's estimate [Pa]
  CriticalTimeStep physical;           ///< critical step with solid-sphere masses
  CriticalTimeStep scaled;             ///< critical step with the masses actually used
  TimeStepChoice time_step;
  bool density_scaled = false;
  double mass_scale_min = 1.0, mass_scale_max = 1.0;  ///< used / physical mass over spheres [-]
  std::size_t bonds = 0;
  NetworkTopology topology;
  double coordination = 0.0;                          ///< 2 bonds / bonded spheres [-]
  double seconds_bonding = 0.0, seconds_setup = 0.0;  ///< wall [s]
};

/// Bonds, masses, time step and integrator of a sample.
/// @throws InputError for bad options or materials; NumericalError if nothing is bonded.
ExplicitModel build_explicit_model(const Sample& sample, const ExplicitOptions& options);

/// Divergence guard of run_explicit_test, energy: a stable damped run holds at most the energy the
/// loading put in (initial elastic energy, plus the largest affine energy 1/2 V eps.A eps of the
/// strain-driven frame strains so far, plus the work V sum |sigma . d eps| of the measured stress
/// on them; a stable servo takes energy out);
/// kinetic energy above this factor times that budget means the integration is unstable [-].
constexpr double kDivergenceEnergyFactor = 100.0;
/// Divergence guard, servo: a servo-held strain above this factor times its scale (the imposed
/// strain plus |target stress| / A_kk) means the servo runs away [-].
constexpr double kDivergenceStrainFactor = 1000.0;

/// Runs one test from the reference state (the integrator is reset first). `component` is the
/// axis 0..2 for tension, 3..5 for simple shear, 0..5 for a pure strain path. Every measurement
/// is checked for divergence (kDivergenceEnergyFactor, kDivergenceStrainFactor), so an unstable
/// step or servo stops the test long before its numbers overflow.
/// @throws std::invalid_argument for a component that does not fit the kind.
/// @throws NumericalError naming the likely cause (time step, servo gain) when the run diverges
/// or a force becomes non-finite.
ExplicitTestResult run_explicit_test(ExplicitModel& model, ExplicitTestKind kind, int component,
                                     const ExplicitOptions& options);

/// All tests of an explicit homogenization and what they give.
struct ExplicitHomogenization {
  std::vector<ExplicitTestResult> runs;
  LabTests tests;                     ///< E_i, nu_ij, G_ij (cubic: the one test copied to all axes)
  IsotropicModuli isotropic;          ///< lab-test means
  Matrix6d cubic = Matrix6d::Zero();  ///< paper Eq. 3
  Matrix6d orthotropic = Matrix6d::Zero();  ///< paper Eq. 4 (orthotropic and strain paths)
  bool has_full_stiffness = false;          ///< strain paths ran
  Matrix6d C = Matrix6d::Zero();            ///< full C from the strain paths, symmetrised [Pa]
  bool converged = false;                   ///< every test settled
  // Set-up, copied from the model.
  CriticalTimeStep physical, scaled;
  TimeStepChoice time_step;
  bool density_scaled = false;
  double mass_scale_min = 1.0, mass_scale_max = 1.0;
  std::size_t bonds = 0;
  NetworkTopology topology;
  double coordination = 0.0;
  double seconds_bonding = 0.0, seconds_setup = 0.0, seconds_tests = 0.0;  ///< wall [s]
  long steps = 0;                                                          ///< over all tests [-]
};

/// Runs the tests `options.tests` asks for and builds the lab values and tensors.
ExplicitHomogenization explicit_homogenize(const Sample& sample, const ExplicitOptions& options);

/// "cubic", "orthotropic", "strain_paths".

}  // namespace dem
