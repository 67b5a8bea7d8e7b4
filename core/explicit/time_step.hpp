// Sphere masses and the critical time step of the explicit path, with optional density scaling.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace dem {

/// Translational mass and rotational inertia of each sphere.
struct SphereInertia {
  std::vector<double> mass;     ///< m [kg]
  std::vector<double> inertia;  ///< moment of inertia about any axis through the centre [kg m^2]
};

/// Solid spheres: m = 4/3 pi r^3 rho, I = 2/5 m r^2.
/// @throws std::invalid_argument if a radius or density is not finite and > 0, or sizes differ.
SphereInertia solid_sphere_inertia(const std::vector<double>& radius,
                                   const std::vector<double>& density);

/// Bound on the stable time step of the leapfrog scheme for the linearised network.
///
/// With K the stiffness matrix (sum over pairs of B^T D B), D_s its 6x6 diagonal block for sphere
/// s and M_s = diag(m_s I, I_s I), every pair obeys (B_i q_i + B_j q_j)^T D (...) <= 2 (q_i^T B_i^T
/// D B_i q_i + q_j^T B_j^T D B_j q_j), so K <= 2 blockdiag(D_s) and the highest angular frequency
/// of M^-1 K obeys omega_max^2 <= 2 max_s lambda_max(M_s^-1/2 D_s M_s^-1/2). Leapfrog with
/// mass-proportional viscous damping is stable for omega_max dt < 2. PFC's local damping scales
/// each force component by up to (1 + alpha), so the limit becomes 2 / (omega_max sqrt(1 + alpha)).
struct CriticalTimeStep {
  double omega_bound = 0.0;         ///< upper bound of the highest angular frequency [rad/s]
  double undamped = 0.0;            ///< 2 / omega_bound [s]
  double critical = 0.0;            ///< undamped / sqrt(1 + alpha) [s]
  std::size_t limiting_sphere = 0;  ///< sphere that attains the bound
};

/// @param blocks the 6x6 stiffness block of each sphere (zero for a sphere with no pair)
/// @param local_damping PFC's alpha in [0, 1)
/// @throws std::invalid_argument if sizes differ or no sphere has any stiffness.
CriticalTimeStep critical_time_step(const std::vector<Matrix6d>& blocks,
                                    const SphereInertia& inertia, double local_damping);

/// Density scaling that equalises the time-step limits: every sphere with stiffness gets
/// m_s = c lambda_max(translational 3x3 block of D_s) and I_s = c lambda_max(rotational block),
/// one factor c for all, chosen so that critical_time_step(...).critical = dt / safety. Spheres
/// with no stiffness keep their physical values. The scaled dynamics is not physical; its
/// equilibria are, which is all a quasi-static test uses.
/// @pre dt > 0, 0 < safety <= 1.
SphereInertia equalised_inertia(const std::vector<Matrix6d>& blocks, const SphereInertia& physical,
                                double dt, double safety, double local_damping);

/// The time step a run uses and why.
struct TimeStepChoice {
  double dt = 0.0;       ///< [s]
  bool reduced = false;  ///< a requested step above the stable limit was reduced
  std::string message;   ///< what was chosen and why, for the result
};

/// requested = 0 picks safety * critical. A requested step above safety * critical is reduced to
/// it with a message, or refused.
/// @throws InputError when `refuse` is set and the requested step exceeds the stable one, or for
/// a requested step < 0 or a safety factor outside (0, 1].
TimeStepChoice choose_time_step(double requested, const CriticalTimeStep& critical, double safety,
                                bool refuse);

}  // namespace dem
