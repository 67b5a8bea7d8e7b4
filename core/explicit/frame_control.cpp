// Strain paths and the stress servo of the periodic frame.
// SPDX-License-Identifier: MIT
#include "core/explicit/frame_control.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/elasticity/voigt.hpp"

namespace dem {

LoadPath uniaxial_tension(int axis, double strain, double lateral_stress) {
  if (axis < 0 || axis > 2) throw std::invalid_argument("uniaxial_tension: axis must be 0..2");
  LoadPath p;
  for (int d = 0; d < 3; ++d) {
    if (d != axis) {
      p.drive[d] = FrameDrive::stress;
      p.target[d] = lateral_stress;
    }
  }
  p.target[axis] = strain;
  return p;
}

LoadPath simple_shear(int component, double gamma) {
  if (component < 3 || component > 5) {
    throw std::invalid_argument("simple_shear: component must be 3 (23), 4 (13) or 5 (12)");
  }
  LoadPath p;
  p.target[component] = gamma;
  p.shear = ShearMode::simple;
  return p;
}

LoadPath pure_strain(int component, double strain) {
  if (component < 0 || component > 5) {
    throw std::invalid_argument("pure_strain: component must be 0..5");
  }
  LoadPath p;
  p.target[component] = strain;
  p.shear = ShearMode::pure;
  return p;
}

Vector6d frame_strain(const Eigen::Matrix3d& h, const Eigen::Matrix3d& h0) {
  const Eigen::Matrix3d F = h * h0.inverse();
  const Eigen::Matrix3d E = 0.5 * (F.transpose() * F - Eigen::Matrix3d::Identity());
  Vector6d e;
  e << E(0, 0), E(1, 1), E(2, 2), 2.0 * E(1, 2), 2.0 * E(0, 2), 2.0 * E(0, 1);
  return e;
}

FrameControl::FrameControl(const LoadPath& path, const Matrix6d& stiffness, double servo_gain,
                           int measure_interval)
    : path_(path) {
  if (measure_interval < 1) {
    throw std::invalid_argument("FrameControl: measure_interval must be >= 1");
  }
  if (path.ramp_steps < 1) throw std::invalid_argument("FrameControl: ramp_steps must be >= 1");
  if (!(servo_gain > 0.0 && servo_gain <= 1.0)) {
    throw std::invalid_argument("FrameControl: servo gain alpha must be in (0, 1]");
  }
  std::vector<int> servo, strain;
  for (int k = 0; k < 6; ++k) (path.drive[k] == FrameDrive::stress ? servo : strain).push_back(k);
  servo_count_ = static_cast<int>(servo.size());
  const double ramp = static_cast<double>(path.ramp_steps);
  for (int k : strain) feed_forward_[k] = path.target[k] / ramp;
  if (servo.empty()) return;
  for (int k : servo) {
    if (!(stiffness(k, k) > 0.0)) {
      throw std::invalid_argument("FrameControl: servo component without stiffness");
    }
    gain_[k] = servo_gain / (stiffness(k, k) * measure_interval);
  }
  // Feed-forward of the servo components under the stiffness estimate.
  const int ns = servo_count_;
  Eigen::MatrixXd Ass(ns, ns);
  Eigen::VectorXd rhs(ns);
  for (int a = 0; a < ns; ++a) {
    rhs[a] = path.target[servo[a]] / ramp;
    for (int b = 0; b < ns; ++b) Ass(a, b) = stiffness(servo[a], servo[b]);
    for (int k : strain) rhs[a] -= stiffness(servo[a], k) * feed_forward_[k];
  }
  const Eigen::VectorXd d = Ass.fullPivLu().solve(rhs);
  for (int a = 0; a < ns; ++a) feed_forward_[servo[a]] = d[a];
}

Eigen::Matrix3d FrameControl::velocity_gradient(long step, const Vector6d& stress,
                                                double dt) const {
  if (!(dt > 0.0)) throw std::invalid_argument("FrameControl: dt must be > 0");
  const bool ramping = step < path_.ramp_steps;
  Vector6d rate = Vector6d::Zero();  // strain rate per component [1/s]
  for (int k = 0; k < 6; ++k) {
    if (ramping) rate[k] = feed_forward_[k] / dt;
    if (path_.drive[k] == FrameDrive::stress) {
      rate[k] += gain_[k] * (path_.target[k] - stress[k]) / dt;
    }
  }
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) L(k, k) = rate[k];
  for (int k = 3; k < 6; ++k) {
    const auto [a, b] = voigt_indices(k);
    if (path_.shear == ShearMode::simple && path_.drive[k] == FrameDrive::strain) {
      L(a, b) += rate[k];
    } else {
      L(a, b) += 0.5 * rate[k];
      L(b, a) += 0.5 * rate[k];
    }
  }
  const Eigen::Vector3d& w = path_.spin;
  L(0, 1) -= w.z();
  L(1, 0) += w.z();
  L(0, 2) += w.y();
  L(2, 0) -= w.y();
  L(1, 2) -= w.x();
  L(2, 1) += w.x();
  return L;
}

double FrameControl::servo_error(const Vector6d& stress) const {
  double e = 0.0;
  for (int k = 0; k < 6; ++k) {
    if (path_.drive[k] == FrameDrive::stress) {
      e = std::max(e, std::abs(stress[k] - path_.target[k]));
    }
  }
  return e;
}

}  // namespace dem
