// The 27 periodic images of a centre around a point: the one loop every inclusion test shares.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <algorithm>

#include "core/cell.hpp"

namespace dem::detail {

/// A lower bound on |h n| over integer n != 0: the smallest distance between opposite cell faces
/// (h n has the component n_d width(d) normal to the faces of d) [m].
inline double image_spacing(const Cell& cell) {
  return std::min({cell.width(0), cell.width(1), cell.width(2)});
}

/// Visits the image of c nearest to x in fractional coordinates and the 26 around it, for a
/// visitor that ignores every image at distance >= `reach` from x (`spacing` = image_spacing):
/// when the other 26 lie at least spacing - |nearest - x| away and that is beyond reach (with a
/// margin far above the rounding of the distances), only the nearest is visited. Random placement
/// and every fraction routine see the same images, computed the same way and in the same order,
/// so sums and placements stay bitwise reproducible.
template <typename F>
void for_each_image_within(const Cell& cell, double spacing, const Eigen::Vector3d& c,
                           const Eigen::Vector3d& x, double reach, F f) {
  const Eigen::Vector3d s = cell.fractional(x - c);
  const Eigen::Vector3d base = c + cell.h() * s.array().round().matrix();
  const double margin = 1e-9 * (spacing + reach);
  if (spacing - (base - x).norm() >= reach + margin) {
    f(base);
    return;
  }
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) f(base + cell.h() * Eigen::Vector3d(i, j, k));
}

/// True if any of the 27 images of c visited by for_each_image_within lies nearer to x than
/// `distance` (the same images and the same comparison, stopping at the first hit).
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
