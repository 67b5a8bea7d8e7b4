// Options of the explicit path and the choice between the static and explicit engines: what a
// scene sets, without the explicit engine itself.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace dem {

/// Damping of the fluctuating motion (velocities relative to the affine field L x).
struct DampingOptions {
  /// PFC local non-viscous damping alpha in [0, 1): each component of the force and torque is
  /// replaced by F_k - alpha |F_k| sign(v_k), v_k the velocity at mid step (Yade's
  /// NewtonIntegrator form). It needs dt below the critical step / sqrt(1 + alpha).
  double local = 0.7;
  /// Mass-proportional viscous damping per step, c = beta dt in [0, 1]: the force gets -beta m v
  /// (torque -beta I w), integrated with the mid-point rule, so it never limits the step [-].
  double viscous = 0.0;
};

/// Linear frictional contact (PFC's linear model with deformability parameters). Between radii
/// r_i and r_j: k_n = E_c pi min(r_i, r_j)^2 / (r_i + r_j) [N/m], k_s = k_n / kappa [N/m], and
/// Coulomb friction coefficient mu. With E_c = E* and kappa = K* this is the flat-joint bond's
/// normal and shear stiffness for lambda = 1.
struct ContactOptions {
  bool enabled = false;          ///< install unbonded contacts at all
  double modulus = 0.0;          ///< effective modulus E_c [Pa]; 0 = the matrix bond material's E*
  double stiffness_ratio = 0.0;  ///< kappa = k_n / k_s [-]; 0 = the matrix bond material's K*
  double friction = 0.5;         ///< Coulomb coefficient mu [-], >= 0
  double skin = 0.2;             ///< Verlet skin relative to the mean radius [-], > 0
};

/// Which explicit tests a homogenization runs.
enum class ExplicitTests {
  cubic,        ///< paper 3.7.1: tension along x and simple shear in xy -> E, nu, G, Eq. 3
  orthotropic,  ///< paper 3.7.2: tension along x, y, z and shear in yz, xz, xy -> Eq. 4 (and Eq. 3)
  strain_paths,  ///< the six pure strain paths -> the full C, then lab tests from C as the static
                 ///< path
};

std::string to_string(ExplicitTests tests);
/// @throws InputError naming `field` for an unknown name.
ExplicitTests explicit_tests_from_string(const std::string& name, const std::string& field);

/// Largest strain the `auto` solver choice still calls small (the static solver's linearisation
/// is then exact to about this relative error) [-].
constexpr double kSmallStrainLimit = 1.0e-3;

/// Options of the explicit path. Defaults: PFC local damping 0.7 with density scaling that
/// equalises the per-sphere time-step limits, and the strain applied as one affine jump, after
/// which only the fluctuations relax.
struct ExplicitOptions {
  ExplicitTests tests = ExplicitTests::orthotropic;
  double strain = 1.0e-5;  ///< imposed axial or engineering shear strain [-], in (0, 0.1]
  int ramp_steps = 1;      ///< steps of constant strain rate that reach it (1 = affine jump) [-]
  DampingOptions damping;  ///< local alpha = 0.7, viscous 0
  /// Quasi-static density scaling: masses and inertias chosen so that every sphere has the same
  /// time-step limit (see equalised_inertia); the dynamics is then not physical, the equilibria
  /// are. Off: solid spheres of `density`.
  bool density_scaling = true;
  double density = 2500.0;                 ///< solid density of the spheres [kg/m^3]
  double time_step = 0.0;                  ///< requested step [s]; 0 = time_step_safety x critical
  double time_step_safety = 0.9;           ///< [-], in (0, 1]
  bool refuse_unstable_time_step = false;  ///< throw instead of reducing a too-large step
  double servo_gain = 0.5;      ///< alpha of the servo gain G = alpha / (A_kk dt) [-], (0, 1]
  double lateral_stress = 0.0;  ///< servo target of the lateral normal stresses [Pa]
  /// Stop only when every servo component is within this fraction of the axial stress of its
  /// target [-].
  double stress_tolerance = 1.0e-4;
  /// Stop when the monitored values (axial or shear stress, lateral strains or stresses) have
  /// varied by at most this fraction of their scale over the last settle_window measurements [-].
  double settle_tolerance = 1.0e-5;
  int settle_window = 10;  ///< measurements [-], >= 2
  double force_ratio_tolerance =
      0.0;                      ///< also require an unbalanced-force ratio <= this (0: off) [-]
  int measure_interval = 1;     ///< steps between Love-Weber measurements [-]
  long max_steps = 200000;      ///< per test [-]
  bool record_history = false;  ///< keep every measurement in the results
  ContactOptions contacts;      ///< unbonded contacts (off by default)
};

/// @throws InputError naming `field` + "." + the option for a value out of range.
void validate(const ExplicitOptions& options, const std::string& field);

/// The engine a scene asks for (scene key solver.type).
enum class SolverType {
  static_equilibrium,  ///< "static": the linear bond network's equilibrium, solved directly
  explicit_dem,        ///< "explicit": damped explicit DEM with servo control (the paper's method)
  automatic,           ///< "auto": static where it is exact, explicit otherwise
};

/// Every solver type, in the order the messages list them.
inline constexpr SolverType kAllSolverTypes[] = {SolverType::static_equilibrium,
                                                 SolverType::explicit_dem, SolverType::automatic};

/// Name used in scene files ("static", "explicit", "auto").
std::string to_string(SolverType type);
/// @throws InputError "<field> must be "static", "explicit" or "auto", got ..." for another name.
SolverType solver_type_from_string(const std::string& name, const std::string& field);

/// Which solver a scene runs and why.
struct SolverPath {
  bool is_explicit = false;
  std::string why;
};

/// Auto takes the static path for a linear elastic bonded network at small strain (no unbonded
/// contacts, strain <= kSmallStrainLimit), the explicit path otherwise.
SolverPath choose_solver_path(SolverType type, const ExplicitOptions& options);

}  // namespace dem
