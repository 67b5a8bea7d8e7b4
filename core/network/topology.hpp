// Connectivity of a bond network: rattlers, floating clusters and the load-carrying spanning part.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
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

/// An undirected graph whose edges carry a periodic image, as adjacency lists in one array: the
/// neighbours of node p are edges[start[p] .. start[p + 1]), every edge listed from both ends (a
/// to b with image n, b to a with -n) in the order the edges were given.
struct ImageGraph {
  struct Edge {
    std::uint32_t to;
    Eigen::Vector3i image;
  };
  std::vector<std::size_t> start;
  std::vector<Edge> edges;
};

/// The graph of `nodes` nodes whose edges `for_each_edge(add)` gives by calling
/// add(a, b, image) once per edge; it is called twice (count, then fill) and must give the same
/// edges in the same order both times.
template <class ForEachEdge>
ImageGraph image_graph(std::size_t nodes, ForEachEdge&& for_each_edge) {
  if (nodes > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("image_graph: more than 2^32 - 1 nodes");
  }
  ImageGraph g;
  g.start.assign(nodes + 1, 0);
  for_each_edge([&](std::size_t a, std::size_t b, const Eigen::Vector3i&) {
    ++g.start[a + 1];
    ++g.start[b + 1];
  });
  for (std::size_t p = 0; p < nodes; ++p) g.start[p + 1] += g.start[p];
  g.edges.resize(g.start.back());
  std::vector<std::size_t> fill(g.start.begin(), g.start.end() - 1);
  for_each_edge([&](std::size_t a, std::size_t b, const Eigen::Vector3i& image) {
    g.edges[fill[a]++] = {static_cast<std::uint32_t>(b), image};
    g.edges[fill[b]++] = {static_cast<std::uint32_t>(a), -image};
  });
  return g;
}

/// @throws std::invalid_argument if a bond names a sphere >= sphere_count.
NetworkTopology analyse_topology(std::size_t sphere_count, const std::vector<Bond>& bonds);

}  // namespace dem
