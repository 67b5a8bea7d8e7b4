// Yade as a peer engine: runs a bonded network in Yade 2023.02a (peers/yade/network_test.py) and
// measures, per column of C, the steps and wall time its damped dynamics need to reach a band.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/peer_network.hpp"
#include "core/types.hpp"

namespace dem::app {

/// How Yade runs the network. Each column k of C: spheres at rest with zero bond forces (checked),
/// the Voigt unit strain k times `strain` applied in one step (Cell.velGrad = e/dt for one step,
/// shear as engineering strain), then NewtonIntegrator relaxes it; after every step the
/// Love-Weber stress (utils.getStress, symmetrised) divided by `strain` is column k.
struct YadeSettings {
  std::vector<int> columns{0, 1, 2, 3, 4, 5};  ///< Voigt columns 0..5 (11 22 33 23 13 12)
  double strain = 1.0e-6;                      ///< one-step macro strain [-]
  /// NewtonIntegrator non-viscous damping [-]: 0.5 was best at safety 1.2 (0.7: 14 steps).
  double damping = 0.5;
  /// dt = safety * min over spheres and axes of sqrt(m / k_diag) (GlobalStiffnessTimeStepper's
  /// estimate: k_diag the diagonal bond stiffness, translational and rotational) [-]. Tuned on
  /// the 1k and 20k cells with density scaling (steps to 0.1 % on C11): 0.8 -> 16, 1.0 -> 12,
  /// 1.2 -> 10-11, 1.4 diverges; GlobalStiffnessTimeStepper's default safety is 0.8.
  double timestep_safety = 1.2;
  /// Yade's density scaling: masses and inertias set so every sphere has the same critical step
  /// (statics do not depend on them). False: glass density 2500 kg/m^3, I = 2/5 m r^2.
  bool density_scaling = true;
  /// ScGeom6D's option; false gives dempc's kinematics (lever r + g/2 in shear and moments).
  bool avoid_granular_ratcheting = false;
  double band = 1.0e-3;  ///< accuracy whose steps are counted (0.1 %) [-]
  int max_steps = 4000;  ///< per column, then the run stops
  /// A column stops once, over its last `settle_steps` steps, no entry moved by more than
  /// settle_fraction * band of the column's largest entry: Yade's own convergence, blind to the
  /// reference, so the converged agreement is a real comparison.
  double settle_fraction = 0.01;
  int settle_steps = 100;
  int threads = 1;            ///< yade -j (OpenMP threads)
  double timeout_s = 3600.0;  ///< the whole Yade process [s]
  std::string script;         ///< empty: the bundled peers/yade/network_test.py
};

/// One column as Yade ran it. Steps count from the strain step (step 1).
struct YadeColumn {
  int column = 0;
  Vector6d final_C = Vector6d::Zero();  ///< column after the last step [Pa]
  int steps_run = 0;
  /// First step from which C_kk stays within band * C_kk of the reference (to the last step).
  int steps_diagonal = 0;
  double seconds_diagonal = 0.0;  ///< wall time of those steps (O.step only) [s]
  /// First step from which every entry stays within band * max diag of the reference.
  int steps_column = 0;
  double seconds_column = 0.0;                                   ///< [s]
  double seconds_per_step = 0.0;                                 ///< median of O.step [s]
  double rest_force = 0.0, rest_torque = 0.0, rest_speed = 0.0;  ///< at-rest check [N, N m, -]
  std::vector<double> history_diagonal;                          ///< C_kk after each step [Pa]
};

struct YadeRun {
  std::string version;
  std::size_t spheres = 0, interactions = 0;
  double dt = 0.0;               ///< time step [s]
  double setup_seconds = 0.0;    ///< read + bodies + interactions, inside Yade [s]
  double script_seconds = 0.0;   ///< whole script inside Yade [s]
  double process_seconds = 0.0;  ///< yade process wall time, start-up included [s]
  std::vector<YadeColumn> columns;
};

/// The yade executable on PATH (or $DEMPC_YADE), empty if there is none.
std::string find_yade();

/// Runs `network` in Yade and measures every column of `settings.columns` against `reference`
/// (e.g. dempc's exact C). Progress on stderr; Yade's own output goes to a log in a temporary
/// folder, shown if it fails.
/// @throws std::runtime_error if yade is missing, times out, fails, or the at-rest check finds
/// a force (a kick at the first live step).
YadeRun run_yade(const PeerNetwork& network, const Matrix6d& reference,
                 const YadeSettings& settings);

/// The settings as a JSON object, for reports.
nlohmann::json settings_json(const YadeSettings& settings);

}  // namespace dem::app
