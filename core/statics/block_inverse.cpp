// Inverse of a semi-definite 6x6 block.
// SPDX-License-Identifier: MIT
#include "core/statics/block_inverse.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/statics/operator_layout.hpp"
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

namespace detail {

bool invert_definite_block(const double* packed, double scale, double* out) {
  double L[6][6] = {}, W[6][6] = {}, inv_diag[6];
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    const double diagonal = packed[packed_index(j, j)];
    double d = diagonal;
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > 1e-12 * diagonal)) return false;
    L[j][j] = std::sqrt(d);
    inv_diag[j] = 1.0 / L[j][j];
#pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double v = packed[packed_index(i, j)];
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v * inv_diag[j];
    }
  }
  // W = L^-1 (lower triangular), then M^-1 = W^T W.
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    W[i][i] = inv_diag[i];
#pragma GCC unroll 6
    for (int j = 0; j < i; ++j) {
      double v = 0.0;
      for (int k = j; k < i; ++k) v += L[i][k] * W[k][j];
      W[i][j] = -v * inv_diag[i];
    }
  }
  for (int k = 21; k < kBlockStride; ++k) out[k] = 0.0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) {
      double v = 0.0;
      for (int k = j; k < 6; ++k) v += W[k][i] * W[k][j];
      out[packed_index(i, j)] = scale * v;
    }
  return true;
}

}  // namespace detail

}  // namespace dem
