// Inverse of a semi-definite 6x6 block.
// SPDX-License-Identifier: MIT
#include "core/statics/block_inverse.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "core/types.hpp"

namespace dem {

Eigen::Matrix<double, 6, 6> invert_semidefinite(const Eigen::Matrix<double, 6, 6>& block) {
  Eigen::LLT<Matrix6d> llt(block);
  if (llt.info() == Eigen::Success) return llt.solve(Matrix6d::Identity());
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(block);
  const double cut = 1e-12 * eig.eigenvalues().cwiseAbs().maxCoeff();
  Eigen::Matrix<double, 6, 1> inv = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < 6; ++k)
    if (eig.eigenvalues()[k] > cut) inv[k] = 1.0 / eig.eigenvalues()[k];
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace dem
