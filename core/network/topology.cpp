// Connected components of the bond graph and their winding rank around the periodic cell.
// SPDX-License-Identifier: MIT
#include "core/network/topology.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>

namespace dem {

void WindingRank::add(Eigen::Vector3d v) {
  for (int k = 0; k < rank_; ++k) v -= v.dot(basis_[k]) * basis_[k];
  if (rank_ < 3 && v.norm() > 1e-6) basis_[rank_++] = v.normalized();
}

NetworkTopology analyse_topology(std::size_t sphere_count, const std::vector<Bond>& bonds) {
  for (const Bond& b : bonds) {
    if (b.i >= sphere_count || b.j >= sphere_count) {
      throw std::invalid_argument("analyse_topology: bond names a sphere beyond the packing");
    }
  }
  const ImageGraph graph = image_graph(sphere_count, [&](auto&& add) {
    for (const Bond& b : bonds) add(b.i, b.j, b.image);
  });
  const std::vector<std::size_t>& start = graph.start;

  NetworkTopology topo;
  topo.component.assign(sphere_count, -1);
  std::vector<char> visited(sphere_count, 0);
  std::vector<Eigen::Vector3i> offset(sphere_count, Eigen::Vector3i::Zero());
  std::vector<std::uint32_t> members, queue;
  for (std::size_t root = 0; root < sphere_count; ++root) {
    if (visited[root]) continue;
    if (start[root] == start[root + 1]) {
      visited[root] = 1;
      ++topo.rattlers;
      continue;
    }
    // Breadth-first walk: offset[p] is the image of sphere p reached from the root; a bond that
    // closes a cycle winds around the cell by offset[i] + n - offset[j].
    members.clear();
    queue.assign(1, static_cast<std::uint32_t>(root));
    visited[root] = 1;
    offset[root].setZero();
    WindingRank winding;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t p = queue[head];
      members.push_back(p);
      for (std::size_t e = start[p]; e < start[p + 1]; ++e) {
        const ImageGraph::Edge& edge = graph.edges[e];
        const Eigen::Vector3i reached = offset[p] + edge.image;
        if (!visited[edge.to]) {
          visited[edge.to] = 1;
          offset[edge.to] = reached;
          queue.push_back(edge.to);
        } else if (winding.rank() < 3) {
          winding.add((reached - offset[edge.to]).cast<double>());
        }
      }
    }
    if (winding.rank() == 3) {
      for (std::uint32_t p : members)
        topo.component[p] = static_cast<int>(topo.spanning_components);
      ++topo.spanning_components;
      topo.loaded_spheres += members.size();
    } else {
      ++topo.floating_clusters;
      topo.floating_spheres += members.size();
    }
  }
  return topo;
}

}  // namespace dem
