// Periodic-frame distortion for the explicit path: imposed strain paths and the stress servo of
// the paper's Eq. 2, turned into the cell's velocity gradient step by step.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <array>

#include "core/types.hpp"

namespace dem {

/// How one Voigt component of the frame is driven.
enum class FrameDrive {
  strain,  ///< prescribed strain, reached at constant rate over the ramp, then held
  stress,  ///< servo-controlled to a target stress (paper Eq. 2)
};

/// How a strain-controlled shear component moves the frame.
enum class ShearMode {
  simple,  ///< one off-diagonal entry: L_ab = dgamma/dt with a < b (the paper's distortion "only
           ///< in the S direction"; carries the spin -dgamma/2 about the third axis)
  pure,    ///< symmetric: L_ab = L_ba = dgamma/(2 dt), no spin
};

/// A load path in Voigt components 11 22 33 23 13 12 (engineering shear strains), stress
/// tension positive.
struct LoadPath {
  std::array<FrameDrive, 6> drive{FrameDrive::strain, FrameDrive::strain, FrameDrive::strain,
                                  FrameDrive::strain, FrameDrive::strain, FrameDrive::strain};
  /// Strain target [-] of a strain-driven component, stress target [Pa] of a servo one.
  Vector6d target = Vector6d::Zero();
  ShearMode shear = ShearMode::simple;
  int ramp_steps = 1;  ///< strain targets are reached at constant rate over this many steps [-]
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();  ///< rigid spin added to the frame [rad/s]
};

/// Uniaxial tension along `axis` (0..2) to `strain`, the two lateral normal stresses servo-held at
/// `lateral_stress` [Pa], the shear strains held at zero.
LoadPath uniaxial_tension(int axis, double strain, double lateral_stress);
/// Simple shear of Voigt component `component` (3 = 23, 4 = 13, 5 = 12) to engineering strain
/// `gamma`, every other strain held at zero (servo off).
LoadPath simple_shear(int component, double gamma);
/// Pure strain path: component k (0..5) to `strain`, all others held at zero; shear is pure.
LoadPath pure_strain(int component, double strain);

/// Green-Lagrange strain of the frame, E = 1/2 (F^T F - I) with F = h h0^-1, in Voigt form with
/// engineering shear (2 E_ab). Zero for any rigid rotation of the frame.
Vector6d frame_strain(const Eigen::Matrix3d& h, const Eigen::Matrix3d& h0);

/// Turns a load path into the velocity gradient of each step.
///
/// Strain-driven components move at the constant rate target / ramp_steps per step during the
/// ramp and are then held (their L entries zero), so a held component is not moved at all.
/// Servo components follow Eq. 2, eps_dot_k = G_k (sigma_target,k - sigma_k), with the gain
/// G_k = alpha / (A_kk N dt) from the stiffness estimate A (e.g. the affine stiffness, an upper
/// bound of the instantaneous response) and the N steps between stress measurements: the steps
/// until the next measurement remove the fraction alpha of the error the frame itself sees, so
/// any alpha in (0, 1] is stable. During the ramp they also get the
/// feed-forward rate that keeps their stress at the target under A:
/// d eps_S = A_SS^-1 (sigma_t,S d f - A_SP d eps_P), f the ramp fraction, P the strain-driven
/// components.
class FrameControl {
 public:
  /// @param stiffness estimate A [Pa] (Voigt, engineering shear), positive diagonal on servo
  /// components; @param servo_gain alpha in (0, 1];
  /// @param measure_interval N, steps between the stress measurements the servo sees.
  /// @throws std::invalid_argument for ramp_steps < 1, alpha out of range, N < 1 or a servo
  /// component with no stiffness.
  FrameControl(const LoadPath& path, const Matrix6d& stiffness, double servo_gain,
               int measure_interval = 1);

  /// Velocity gradient for step `step` (0 first) of length dt [s], given the latest measured
  /// stress [Pa] [1/s]. The step may change between calls (the strain per step does not).
  /// @throws std::invalid_argument if dt is not > 0.
  Eigen::Matrix3d velocity_gradient(long step, const Vector6d& stress, double dt) const;

  bool ramp_done(long step) const { return step >= path_.ramp_steps; }
  bool has_servo() const { return servo_count_ > 0; }
  /// Largest |sigma_k - target_k| over servo components [Pa] (0 without servo).
  double servo_error(const Vector6d& stress) const;
  /// Gain G_k of each servo component for step dt [s] [1/(Pa s)] (0 for strain-driven ones).
  Vector6d gain(double dt) const { return gain_ / dt; }
  const LoadPath& path() const { return path_; }

 private:
  LoadPath path_;
  int servo_count_ = 0;
  Vector6d gain_ = Vector6d::Zero();  // G_k dt: strain per step per unit stress error [1/Pa]
  Vector6d feed_forward_ = Vector6d::Zero();  // per-step strain increment during the ramp
};

}  // namespace dem
