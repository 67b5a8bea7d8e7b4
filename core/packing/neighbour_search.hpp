// Periodic neighbour search: every pair of spheres (with its image shift) closer than a surface
// gap. SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/cell.hpp"

namespace dem {

/// Sphere j, taken at periodic image `image`, lies near sphere i: branch l = x_j + h*image - x_i.
struct NeighbourPair {
  std::uint32_t i = 0, j = 0;
  Eigen::Vector3i image = Eigen::Vector3i::Zero();  ///< image shift of j [-]
  double surface_gap = 0.0;  ///< |l| - r_i - r_j, negative if overlapping [m]
};

/// All pairs whose surface gap |l| - r_i - r_j is <= max_gap [m], each unordered pair once:
/// i < j, or i == j with the image lexicographically positive (a sphere bonded to its own image,
/// as in a one-sphere lattice cell). Positions may lie outside the primary cell; images refer to
/// the positions as given. The result is sorted by (i, j, image) and independent of thread count.
/// Works for cells of any size, including cells narrower than the search range.
/// @throws std::invalid_argument if x and radius differ in size or max_gap is not finite.
std::vector<NeighbourPair> find_neighbour_pairs(const Cell& cell,
                                                const std::vector<Eigen::Vector3d>& x,
                                                const std::vector<double>& radius, double max_gap);

}  // namespace dem
