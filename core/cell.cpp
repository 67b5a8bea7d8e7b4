// Periodic parallelepiped cell.
// SPDX-License-Identifier: MIT
#include "core/cell.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace dem {

Cell::Cell(const Eigen::Matrix3d& h) : h_(h) {
  if (!h.allFinite() || !(h.determinant() > 0.0)) {
    std::ostringstream msg;
    msg << "cell: edge matrix must be finite with det(h) > 0 (right-handed, non-degenerate), got det "
        << h.determinant();
    throw InputError(msg.str());
  }
  h_inv_ = h_.inverse();
}

Cell Cell::cube(double edge) {
  if (!(edge > 0.0) || !std::isfinite(edge)) {
    throw InputError("cell: cube edge must be a finite length > 0 m, got " + std::to_string(edge));
  }
  return Cell(edge * Eigen::Matrix3d::Identity());
}

double Cell::width(int d) const {
  const Eigen::Vector3d a = h_.col((d + 1) % 3), b = h_.col((d + 2) % 3);
  return volume() / a.cross(b).norm();
}

Eigen::Vector3i Cell::image_of(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d s = fractional(x);
  return Eigen::Vector3i(static_cast<int>(std::floor(s[0])), static_cast<int>(std::floor(s[1])),
                         static_cast<int>(std::floor(s[2])));
}

Eigen::Vector3d Cell::wrap(const Eigen::Vector3d& x) const {
  return x - h_ * image_of(x).cast<double>();
}

void Cell::deform(const Eigen::Matrix3d& F) {
  const Eigen::Matrix3d h = F * h_;
  if (!h.allFinite() || !(h.determinant() > 0.0)) {
    throw NumericalError("cell: deformation makes the cell degenerate (det(F*h) <= 0)");
  }
  h_ = h;
  h_inv_ = h_.inverse();
}

}  // namespace dem
