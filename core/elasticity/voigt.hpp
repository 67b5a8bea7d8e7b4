// Voigt notation: order 11, 22, 33, 23, 13, 12 with engineering shear strains (gamma = 2 eps).
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <array>

#include "core/types.hpp"

namespace dem {

/// Voigt component -> (row, column), a <= b.
std::array<int, 2> voigt_indices(int component);

/// Unit macro strain of Voigt load case k (engineering shear, so case 3 has
/// eps_23 = eps_32 = 1/2) [-].
Eigen::Matrix3d voigt_unit_strain(int k);

/// Voigt form of the symmetric part of a stress [Pa].
Vector6d voigt_stress(const Eigen::Matrix3d& sigma);

/// Mandel form of a Voigt stiffness: the shear rows and columns scaled by sqrt 2, so the tensor
/// inner product is the Euclidean one and the stiffness a symmetric matrix acting on
/// [e11 e22 e33 √2e23 √2e13 √2e12].
Matrix6d voigt_to_mandel(const Matrix6d& voigt);
Matrix6d mandel_to_voigt(const Matrix6d& mandel);

}  // namespace dem
