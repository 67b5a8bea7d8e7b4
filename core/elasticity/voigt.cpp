// Voigt notation helpers.
// SPDX-License-Identifier: MIT
#include "core/elasticity/voigt.hpp"

#include <cmath>
#include <stdexcept>

namespace dem {
namespace {

const double kSqrt2 = std::sqrt(2.0);

}  // namespace

std::array<int, 2> voigt_indices(int component) {
  static const std::array<std::array<int, 2>, 6> kIndex{
      {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}};
  if (component < 0 || component > 5) {
    throw std::invalid_argument("voigt_indices: component must be 0..5");
  }
  return kIndex[component];
}

Eigen::Matrix3d voigt_unit_strain(int k) {
  if (k < 0 || k > 5) throw std::invalid_argument("voigt_unit_strain: case must be 0..5");
  Eigen::Matrix3d e = Eigen::Matrix3d::Zero();
  if (k < 3) {
    e(k, k) = 1.0;
  } else {
    const int a = (k == 3) ? 1 : 0, b = (k == 5) ? 1 : 2;
    e(a, b) = e(b, a) = 0.5;
  }
  return e;
}

Vector6d voigt_stress(const Eigen::Matrix3d& sigma) {
  Vector6d s;
  s << sigma(0, 0), sigma(1, 1), sigma(2, 2), 0.5 * (sigma(1, 2) + sigma(2, 1)),
      0.5 * (sigma(0, 2) + sigma(2, 0)), 0.5 * (sigma(0, 1) + sigma(1, 0));
  return s;
}

Matrix6d voigt_to_mandel(const Matrix6d& voigt) {
  Vector6d d;
  d << 1.0, 1.0, 1.0, kSqrt2, kSqrt2, kSqrt2;
  return d.asDiagonal() * voigt * d.asDiagonal();
}

Matrix6d mandel_to_voigt(const Matrix6d& mandel) {
  Vector6d d;
  d << 1.0, 1.0, 1.0, 1.0 / kSqrt2, 1.0 / kSqrt2, 1.0 / kSqrt2;
  return d.asDiagonal() * mandel * d.asDiagonal();
}

}  // namespace dem
