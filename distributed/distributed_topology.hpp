// Rattlers, floating clusters and the spanning test of the whole bond network from the ranks'
// parts: each rank contracts the clusters of its own spheres, rank 0 joins the contracted graph.
// SPDX-License-Identifier: MIT
#pragma once
#include <petscsys.h>

#include <vector>

#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"

namespace dem {

/// A rank's part of the network as the topology sees it.
struct PartGraph {
  const std::vector<PetscInt>& original;  ///< per local sphere: index in the whole packing, ascending
  const std::vector<char>& own;           ///< per local sphere: owned by this rank
  const std::vector<int>& owner;          ///< per local sphere: its owner rank
  const std::vector<Bond>& bonds;         ///< every bond of the own spheres (local indices, i < j)
};

/// The topology of the whole network and the component of each local sphere.
struct PartTopology {
  std::vector<int> component;  ///< per local sphere: spanning component, or -1 (also ghosts
                               ///< without a bond to an own sphere)
  NetworkTopology counts;      ///< of the whole network (its component vector left empty)
  std::size_t loaded_bonds = 0;  ///< bonds of the whole network between loaded spheres
  std::size_t clusters = 0, edges = 0;  ///< size of the contracted graph rank 0 joined
};

/// analyse_topology of the whole network, on the parts. Each rank walks the bonds among its own
/// spheres (clusters rooted at their lowest sphere, each sphere's image relative to the root, the
/// windings of the cycles closed inside), asks the owners of its ghosts for their roots and
/// images, and sends rank 0 its clusters (root, size, up to 3 windings) and the bonds that leave
/// them as distinct (root, root, image) edges; rank 0 walks that contracted graph as
/// analyse_topology walks the spheres (components numbered by their lowest sphere, spanning
/// when their windings reach rank 3) and sends every rank the component of each cluster. Same
/// counts and components as analyse_topology; memory on rank 0 grows with the clusters and the
/// distinct edges between ranks' clusters, not with the spheres. Collective.
PartTopology distributed_topology(const PartGraph& part, int rank, int ranks);

}  // namespace dem
