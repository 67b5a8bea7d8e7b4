// Periodic parallelepiped cell: edge matrix, wrapping and image-aware branch vectors.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <Eigen/LU>

namespace dem {

/// Periodic cell. Column d of h() is the d-th edge vector [m]; the images of a point x are
/// x + h*n for integer n.
class Cell {
 public:
  /// @throws InputError if det(h) <= 0 (degenerate or left-handed cell) or h is not finite.
  explicit Cell(const Eigen::Matrix3d& h);

  /// Cube of edge `edge` [m].
  static Cell cube(double edge);

  const Eigen::Matrix3d& h() const { return h_; }
  const Eigen::Matrix3d& h_inverse() const { return h_inv_; }
  double volume() const { return h_.determinant(); }  ///< [m^3]

  /// Distance between the two faces of the cell spanned by the edges other than d [m].
  double width(int d) const;

  /// Fractional coordinates s = h^-1 x [-].
  Eigen::Vector3d fractional(const Eigen::Vector3d& x) const { return h_inv_ * x; }

  /// Integer shift k with x - h*k inside the primary cell [0,1)^3 in fractional coordinates.
  Eigen::Vector3i image_of(const Eigen::Vector3d& x) const;

  /// x mapped into the primary cell [m].
  Eigen::Vector3d wrap(const Eigen::Vector3d& x) const;

  /// Branch vector from sphere i to image n of sphere j: xj + h*n - xi [m].
  Eigen::Vector3d branch(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj,
                         const Eigen::Vector3i& n) const {
    return xj + h_ * n.cast<double>() - xi;
  }

  /// Affine deformation h <- F*h; the caller maps positions (x <- F*x).
  /// @throws NumericalError if det(F*h) <= 0.
  void deform(const Eigen::Matrix3d& F);

 private:
  Eigen::Matrix3d h_;
  Eigen::Matrix3d h_inv_;  // kept in step with h_ for wrap()
};

}  // namespace dem
