// Inverse of a 6x6 stiffness block that may be only semi-definite.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>

namespace dem {

/// Inverse of a symmetric positive semi-definite 6x6 block: the Cholesky inverse when the block
/// is definite, else the pseudo-inverse (eigenvalues below 1e-12 of the largest dropped), whose
/// missing directions are the block's null space (a sphere bonded only to its own images, or a
/// constrained degree of freedom).
Eigen::Matrix<double, 6, 6> invert_semidefinite(const Eigen::Matrix<double, 6, 6>& block);

namespace detail {

/// Inverse of a symmetric positive definite 6x6 block (packed, detail::packed_index) by Cholesky
/// factorisation, scaled by `scale`, written packed (kBlockStride doubles). Returns false if a
/// pivot is not positive relative to its diagonal entry (the rotational and translational entries
/// differ by the squared radius, so no common threshold); `out` is then unspecified.
bool invert_definite_block(const double* packed, double scale, double* out);

}  // namespace detail

}  // namespace dem
