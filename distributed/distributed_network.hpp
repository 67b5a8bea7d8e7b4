// A rank's part of the bond network, set up on the rank: the spheres of its sub-box and a ghost
// layer one bond wide, the bonds of its spheres, the topology of the whole network
// (distributed_topology) and its part of the bond operator.
// SPDX-License-Identifier: MIT
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/network/sample.hpp"
#include "core/network/topology.hpp"
#include "core/statics/bond_operator.hpp"
#include "distributed/petsc_decomposition.hpp"

namespace dem {

/// The rank's part of the network, and what the solve and the report need of the whole.
struct DistributedNetwork {
  /// The rank's loaded spheres (rows) and the ghosts their bonds reach, with every bond of an own
  /// sphere; ghosts carry only their bonds to own spheres (their rows are never used).
  std::unique_ptr<BondOperator> op;
  Decomposition decomposition;     ///< owner and global row of each of op's spheres
  std::vector<std::uint32_t> own;  ///< op's spheres owned by this rank, in op order
  Matrix6d affine = Matrix6d::Zero();  ///< affine stiffness of the whole network [Pa]
  int persistence = 1;                 ///< stop_persistence of the whole network
  std::size_t bonds = 0;               ///< bonds of the whole network [-]
  std::size_t loaded_bonds = 0;        ///< of them, between loaded spheres [-]
  NetworkTopology topology;            ///< the whole network's counts (component left empty)
  double seconds_bonding = 0.0;        ///< sub-box, neighbour search, bonds, topology [s]
  double seconds_setup = 0.0;          ///< operator part and its decomposition [s]
};

/// The tile grid all ranks share: tiles at least as wide as a bound on every bond's fractional
/// extent (centre distance <= 2 r_max + the search gap), chosen as the operator chooses its own
/// (BondOperator::tile_grid). None if an axis would have a single tile: a cell only a few bonds
/// wide is set up whole (and may bond a sphere to its own image).
std::optional<std::array<int, 3>> distributed_tile_grid(const Packing& packing,
                                                        const BondGaps& gaps);

/// Sets up the rank's part of the network of `sample` on the tile grid `tiles`
/// (distributed_tile_grid): a tile belongs to the rank of its sub-box (SubBoxes), a sphere to the
/// rank of its tile; the rank keeps its own spheres and the others within one bond length of its
/// sub-box, frees the sample's packing and phases, searches bonds among the spheres it kept and
/// keeps those of its own spheres. Topology: distributed_topology (rattlers, floating clusters
/// and the spanning test as analyse_topology finds them on the whole network). Collective.
/// @throws InputError as build_bonds for a network without bonds; NumericalError for one that
/// does not span the cell (as BondOperator).
DistributedNetwork set_up_distributed(Sample& sample, const BondGaps& gaps,
                                      const std::array<int, 3>& tiles);

}  // namespace dem
