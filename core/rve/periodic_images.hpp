// The 27 periodic images of a centre around a point: the one loop every inclusion test shares.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>

#include "core/cell.hpp"

namespace dem::detail {

/// Visits the image of c nearest to x in fractional coordinates and the 26 around it. Random
/// placement and every fraction routine must see the same images, computed the same way, so the
/// placement stays bitwise reproducible.
template <typename F>
void for_each_image(const Cell& cell, const Eigen::Vector3d& c, const Eigen::Vector3d& x, F f) {
  const Eigen::Vector3d s = cell.fractional(x - c);
  const Eigen::Vector3d base = c + cell.h() * s.array().round().matrix();
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) f(base + cell.h() * Eigen::Vector3d(i, j, k));
}

/// True if any of the 27 images of c visited by for_each_image lies nearer to x than `distance`
/// (the same images and the same comparison, stopping at the first hit).
inline bool any_image_nearer(const Cell& cell, const Eigen::Vector3d& c, const Eigen::Vector3d& x,
                             double distance) {
  const Eigen::Vector3d s = cell.fractional(x - c);
  const Eigen::Vector3d base = c + cell.h() * s.array().round().matrix();
  if ((base - x).norm() < distance) return true;  // the nearest image first: the usual hit
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        const Eigen::Vector3d image = base + cell.h() * Eigen::Vector3d(i, j, k);
        if ((image - x).norm() < distance) return true;
      }
  return false;
}

}  // namespace dem::detail
