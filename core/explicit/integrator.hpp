// Explicit time integration of a bonded sphere assembly in a deforming periodic cell: leapfrog for
// translations and rotations, PFC local and viscous damping, Love-Weber stress.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/cell.hpp"
#include "core/explicit/bonds.hpp"
#include "core/explicit/contact_set.hpp"
#include "core/explicit/options.hpp"
#include "core/explicit/time_step.hpp"
#include "core/network/bond_network.hpp"

namespace dem {

/// One measurement of the state (Love-Weber stress and balances), tension positive.
struct ExplicitMeasurement {
  long step = 0;      ///< step the forces were computed at [-]
  double time = 0.0;  ///< simulated time at that step [s]
  /// sigma = (1/V) sum over bonds and active contacts of f (x) l, f the force on sphere i and l
  /// the branch vector from i to j's image (paper Eq. 1 with F the force on j); not symmetrised
  /// [Pa].
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
  double volume = 0.0;           ///< cell volume [m^3]
  double mean_pair_force = 0.0;  ///< mean |f| over bonds and active contacts [N]
  /// Mean |F_s| of the resultant forces on spheres that have a bond or a contact, over the mean
  /// pair force (PFC's mechanical ratio; 0 at equilibrium) [-]; set by advance().
  double unbalanced_force_ratio = 0.0;
  /// Kinetic energy of the fluctuating motion at the step, 1/2 sum (m v_n-1/2 . v_n+1/2 +
  /// I w_n-1/2 . w_n+1/2): the leapfrog form whose sum with the potential energy is conserved
  /// exactly for a linear undamped network [J]; set by advance().
  double kinetic_energy = 0.0;
  double potential_energy = 0.0;    ///< elastic energy in bonds and contacts (when asked for) [J]
  std::size_t active_contacts = 0;  ///< unbonded contacts that touch [-]
};

/// Explicit dynamics of spheres joined by ExplicitBonds (and optionally touching through a
/// ContactSet) in a periodic cell whose edge matrix follows a velocity gradient L: dh/dt = L h.
///
/// Motion is split into the affine field (velocity L x, spin axial(skew L)) and a fluctuation
/// (v, w) that the forces drive. A step from t_n to t_n+1 = t_n + dt with L held over it:
///   F_step = exp(L dt),   h <- F_step h,
///   v <- ((1 - c/2) v + dt F_damped / m) / (1 + c/2)        (likewise w with torque and I)
///   x <- F_step x + dt v,  Q <- exp((w + axial(skew L)) dt) Q,
/// the leapfrog (PFC) scheme with the velocities at half steps. An affine motion is reproduced
/// exactly (a rigid rotation of the cell rotates every sphere with it, loading no bond).
/// Sweeps are OpenMP parallel over fixed chunks of bonds and of spheres; each sphere gathers its
/// pair loads in a fixed order and sums are added chunk by chunk in order, so results are bitwise
/// the same for any number of threads.
class ExplicitIntegrator {
 public:
  /// @param x, radius reference centres [m] and radii [m] (the bonds' unloaded state)
  /// @param contacts unbonded contacts, or null for none
  /// @param point the bonds' contact point (contact_point of the contact law)
  /// @throws std::invalid_argument for size mismatches, masses or inertias not > 0, dt not > 0 or
  ///         damping out of range.
  ExplicitIntegrator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                     const std::vector<double>& radius, const std::vector<Bond>& bonds,
                     const SphereInertia& inertia, double dt, const DampingOptions& damping,
                     std::unique_ptr<ContactSet> contacts = nullptr,
                     ContactPoint point = ContactPoint::mid_gap);

  /// Forces and torques at the current configuration; with `measure` also the stress, pair force
  /// sums and (with `energy`) the elastic energy.
  void compute_forces(bool measure, bool energy = false);
  /// Advances one step under velocity gradient L [1/s] with the forces of compute_forces(). When
  /// the last compute_forces() measured, completes that measurement (kinetic energy, ratio).
  /// @throws NumericalError if the cell degenerates or a force is not finite.
  void advance(const Eigen::Matrix3d& L);

  /// The last measurement (see compute_forces / advance).
  const ExplicitMeasurement& measurement() const { return measurement_; }

  const Eigen::Matrix3d& h() const { return h_; }             ///< current cell edges [m]
  const Eigen::Matrix3d& h_reference() const { return h0_; }  ///< cell edges at the start [m]
  double dt() const { return dt_; }                           ///< [s]
  long step() const { return step_; }
  double time() const { return time_; }  ///< [s]
  std::size_t sphere_count() const { return frames_.size(); }
  std::size_t bond_count() const { return bonds_.size(); }
  const ExplicitBonds& bonds() const { return bonds_; }
  const ContactSet* contacts() const { return contacts_.get(); }
  const std::vector<SphereFrame>& frames() const { return frames_; }
  const std::vector<Eigen::Vector3d>& velocities() const { return v_; }  ///< fluctuation [m/s]
  const std::vector<Eigen::Vector3d>& angular_velocities() const { return w_; }  ///< [rad/s]
  const SphereInertia& inertia() const { return inertia_; }
  /// Contact candidate rebuilds so far [-].
  long contact_rebuilds() const { return rebuilds_; }
  /// Times a contact rebuild brought new stiffness that put dt above the critical-step bound, so
  /// dt was reduced to 0.9 x the new bound [-].
  long time_step_reductions() const { return time_step_reductions_; }

  /// Replaces the masses and inertias and the time step (e.g. after density scaling).
  /// @throws std::invalid_argument as the constructor.
  void set_inertia(const SphereInertia& inertia, double dt);

  /// Back to the reference state: reference positions and cell, Q = I, at rest, step 0, contact
  /// springs cleared.
  void reset();

  /// Sets the fluctuation velocities (e.g. to start an undamped run) [m/s], [rad/s].
  void set_velocities(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& w);

  /// 6x6 stiffness block of each sphere from bonds and contact candidates at the current state.
  std::vector<Matrix6d> stiffness_blocks() const;
  /// Affine stiffness of the bonds at the current geometry (Voigt, engineering shear) [Pa].
  Matrix6d affine_stiffness() const;

 private:
  void build_adjacency();
  void rebuild_contacts();

  Eigen::Matrix3d h_, h0_;
  double dt_;
  DampingOptions damping_;
  ExplicitBonds bonds_;
  std::unique_ptr<ContactSet> contacts_;
  std::vector<double> radius_;
  SphereInertia inertia_;
  std::vector<double> inv_mass_, inv_inertia_;
  std::vector<Eigen::Vector3d> x0_;
  std::vector<SphereFrame> frames_;
  std::vector<Eigen::Vector4d> quaternion_;  // (w, x, y, z) of Q, unit
  std::vector<Eigen::Vector3d> v_, w_;
  std::vector<SphereLoad> bond_on_i_, bond_on_j_;  // per sphere, per bond (ExplicitBonds::compute)
  std::vector<PairLoad> contact_loads_;
  // Per sphere, the contacts touching it: entry 2 c + side with side 1 = sphere j of the contact.
  std::vector<std::size_t> contact_start_;
  std::vector<std::uint32_t> contact_adj_;
  std::vector<bool> has_pairs_;
  // Contact bookkeeping: positions and cell at the last rebuild.
  std::vector<Eigen::Vector3d> x_at_rebuild_;
  Eigen::Matrix3d h_at_rebuild_;
  Eigen::Matrix3d last_L_ = Eigen::Matrix3d::Zero();
  long rebuilds_ = 0;
  long time_step_reductions_ = 0;
  long step_ = 0;
  double time_ = 0.0;
  bool measuring_ = false;
  ExplicitMeasurement measurement_;
};

/// exp(A) for a 3x3 matrix by scaling and squaring of a degree-12 Taylor polynomial; exact to
/// rounding for the small arguments L dt of a step and orthogonal for skew A to rounding.
Eigen::Matrix3d matrix_exponential(const Eigen::Matrix3d& A);

}  // namespace dem
