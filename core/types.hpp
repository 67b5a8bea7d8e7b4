// Numeric types and constants every engine shares.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>

namespace dem {

using Matrix6d = Eigen::Matrix<double, 6, 6>;  ///< a stiffness in Voigt (or Mandel) order
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;

}  // namespace dem
