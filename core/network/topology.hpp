// Connectivity of a bond network: rattlers, floating clusters and the load-carrying spanning part.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "core/network/bond_network.hpp"

namespace dem {

/// Which spheres carry load. A connected cluster of bonded spheres carries load only if it spans
/// the periodic cell in all three directions: its bond cycles wind around the cell along three
/// independent lattice directions. Clusters that span fewer directions (isolated groups, columns,
/// slabs) have zero-energy modes of their own and are excluded from the solve.
struct NetworkTopology {
  std::vector<int> component;  ///< per sphere: index of its spanning component, or -1 if excluded
  std::size_t spanning_components = 0;  ///< components that span in 3 directions [-]
  std::size_t loaded_spheres = 0;       ///< spheres in spanning components [-]
  std::size_t rattlers = 0;             ///< spheres with no bond [-]
  std::size_t floating_clusters = 0;    ///< bonded clusters that do not span the cell [-]
  std::size_t floating_spheres = 0;     ///< spheres in those clusters [-]
};

/// Rank of a growing set of integer winding vectors (how far a bond cycle winds around the cell),
/// kept as an orthonormal basis: a cluster spans the cell when it reaches 3.
class WindingRank {
 public:
  void add(Eigen::Vector3d v);
  int rank() const { return rank_; }

 private:
  Eigen::Vector3d basis_[3];
  int rank_ = 0;
};

/// @throws std::invalid_argument if a bond names a sphere >= sphere_count.
NetworkTopology analyse_topology(std::size_t sphere_count, const std::vector<Bond>& bonds);

}  // namespace dem
