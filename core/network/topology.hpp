// Connectivity of a bond network: rattlers, floating clusters and the load-carrying spanning part.
// SPDX-License-Identifier: MIT
#pragma once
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

/// @throws std::invalid_argument if a bond names a sphere >= sphere_count.
NetworkTopology analyse_topology(std::size_t sphere_count, const std::vector<Bond>& bonds);

}  // namespace dem
