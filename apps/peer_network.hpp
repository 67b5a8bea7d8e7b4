// A bond network as a peer DEM engine takes it: the load-carrying spheres, their bonds and each
// bond's four stiffnesses, in one compact binary file.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/packing/packing.hpp"

namespace dem::app {

/// The loaded part of a network (spheres of spanning components and the bonds between them,
/// what dempc's solver sees), spheres renumbered 0..N-1 in their original order.
struct PeerNetwork {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();  ///< cell edges as columns [m]
  std::vector<Eigen::Vector3d> x;                   ///< sphere centres [m]
  std::vector<double> radius;                       ///< [m]
  std::vector<Bond>
      bonds;  ///< i, j index x; image of j; normal/shear [N/m], bending/twisting [N m]
};

/// The loaded spheres and bonds of `bonds` on `packing` (topology from analyse_topology).
PeerNetwork peer_network(const Packing& packing, const std::vector<Bond>& bonds,
                         const NetworkTopology& topology);

/// Writes the network atomically in the layout peers/yade/network_test.py reads, little endian:
///   "DEMPCNET", uint32 version = 1, uint32 0, uint64 N, uint64 B,
///   float64 h[9] row-major (h(r, c) at 3r + c: columns are the cell edges),
///   N x float64 {x, y, z, r}, B x float64 {i, j, image x, y, z, k_n, k_s, k_r, k_tw}
/// (indices and images are exact in float64; units m, N/m, N m per rad).
void write_peer_network(const PeerNetwork& network, const std::string& path);

}  // namespace dem::app
