// Topology of the whole network from the ranks' parts: local clusters contracted, joined on rank 0.
// SPDX-License-Identifier: MIT
#include "distributed/distributed_topology.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cstdint>

namespace dem {
namespace {

using Index = std::int64_t;
constexpr int kNodeWords = 12;  // root, size, windings, 3 x 3 winding components
constexpr int kEdgeWords = 5;   // root, root, image

// Clusters of the own spheres joined by bonds between own spheres.
struct Clusters {
  std::vector<Index> root;              // per local sphere: its cluster's root (or a ghost's)
  std::vector<Eigen::Vector3i> offset;  // per local sphere: its image relative to the root
  std::vector<Index> nodes;             // kNodeWords per cluster
  std::vector<char> bonded;             // per local sphere: has a bond to an own sphere
  std::uint64_t rattlers = 0;
};

Clusters contract(const PartGraph& g) {
  const std::size_t n = g.original.size();
  Clusters c;
  c.root.assign(n, -1);
  c.offset.assign(n, Eigen::Vector3i::Zero());
  c.bonded.assign(n, 0);
  for (const Bond& b : g.bonds) c.bonded[b.i] = c.bonded[b.j] = 1;
  const ImageGraph own = image_graph(n, [&](auto&& add) {
    for (const Bond& b : g.bonds)
      if (g.own[b.i] && g.own[b.j]) add(b.i, b.j, b.image);
  });
  const std::vector<std::size_t>& start = own.start;
  const std::vector<ImageGraph::Edge>& edges = own.edges;
  std::vector<char> visited(n, 0);
  std::vector<std::uint32_t> queue;
  for (std::size_t first = 0; first < n; ++first) {
    if (!g.own[first] || visited[first]) continue;
    visited[first] = 1;
    if (!c.bonded[first]) {
      ++c.rattlers;
      continue;
    }
    // Breadth-first, as analyse_topology: only the windings that raise the rank are kept.
    const Index root = g.original[first];
    queue.assign(1, static_cast<std::uint32_t>(first));
    WindingRank winding;
    std::vector<Eigen::Vector3i> kept;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t p = queue[head];
      c.root[p] = root;
      for (std::size_t e = start[p]; e < start[p + 1]; ++e) {
        const Eigen::Vector3i reached = c.offset[p] + edges[e].image;
        const std::uint32_t q = edges[e].to;
        if (!visited[q]) {
          visited[q] = 1;
          c.offset[q] = reached;
          queue.push_back(q);
        } else if (winding.rank() < 3) {
          const int before = winding.rank();
          const Eigen::Vector3i w = reached - c.offset[q];
          winding.add(w.cast<double>());
          if (winding.rank() > before) kept.push_back(w);
        }
      }
    }
    Index node[kNodeWords] = {root, Index(queue.size()), Index(kept.size())};
    for (std::size_t k = 0; k < kept.size(); ++k)
      for (int a = 0; a < 3; ++a) node[3 + 3 * k + a] = kept[k][a];
    c.nodes.insert(c.nodes.end(), node, node + kNodeWords);
  }
  return c;
}

// Roots and images of the ghosts bonded to own spheres, from their owners.
void ask_ghost_roots(const PartGraph& g, Clusters& c, int ranks) {
  std::vector<std::vector<std::size_t>> asked(ranks);
  for (std::size_t l = 0; l < g.original.size(); ++l)
    if (!g.own[l] && c.bonded[l]) asked[g.owner[l]].push_back(l);
  std::vector<int> send_count(ranks), receive_count(ranks), send_at(ranks + 1, 0),
      receive_at(ranks + 1, 0);
  std::vector<Index> request;
  for (int r = 0; r < ranks; ++r) {
    send_count[r] = static_cast<int>(asked[r].size());
    send_at[r + 1] = send_at[r] + send_count[r];
    for (std::size_t l : asked[r]) request.push_back(g.original[l]);
  }
  MPI_Alltoall(send_count.data(), 1, MPI_INT, receive_count.data(), 1, MPI_INT, PETSC_COMM_WORLD);
  for (int r = 0; r < ranks; ++r) receive_at[r + 1] = receive_at[r] + receive_count[r];
  std::vector<Index> incoming(receive_at[ranks]);
  MPI_Alltoallv(request.data(), send_count.data(), send_at.data(), MPI_INT64_T, incoming.data(),
                receive_count.data(), receive_at.data(), MPI_INT64_T, PETSC_COMM_WORLD);
  // Answers: root and image (4 words) of each asked sphere, one of this rank's own.
  std::vector<Index> answer(4 * incoming.size());
  for (std::size_t k = 0; k < incoming.size(); ++k) {
    const auto at = std::lower_bound(g.original.begin(), g.original.end(), incoming[k]);
    const std::size_t l = static_cast<std::size_t>(at - g.original.begin());
    answer[4 * k] = c.root[l];
    for (int a = 0; a < 3; ++a) answer[4 * k + 1 + a] = c.offset[l][a];
  }
  std::vector<Index> reply(4 * request.size());
  for (int r = 0; r <= ranks; ++r) {
    send_at[r] *= 4;
    receive_at[r] *= 4;
  }
  for (int r = 0; r < ranks; ++r) {
    send_count[r] *= 4;
    receive_count[r] *= 4;
  }
  MPI_Alltoallv(answer.data(), receive_count.data(), receive_at.data(), MPI_INT64_T, reply.data(),
                send_count.data(), send_at.data(), MPI_INT64_T, PETSC_COMM_WORLD);
  std::size_t k = 0;
  for (int r = 0; r < ranks; ++r)
    for (std::size_t l : asked[r]) {
      c.root[l] = reply[4 * k];
      c.offset[l] =
          Eigen::Vector3i(int(reply[4 * k + 1]), int(reply[4 * k + 2]), int(reply[4 * k + 3]));
      ++k;
    }
}

// Distinct edges between clusters of the bonds this rank reports (those whose end i it owns).
std::vector<Index> cluster_edges(const PartGraph& g, const Clusters& c) {
  std::vector<std::array<Index, kEdgeWords>> edges;
  for (const Bond& b : g.bonds) {
    if (!g.own[b.i] || g.own[b.j]) continue;
    const Eigen::Vector3i image = c.offset[b.i] + b.image - c.offset[b.j];
    edges.push_back({c.root[b.i], c.root[b.j], image[0], image[1], image[2]});
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<Index> flat;
  flat.reserve(kEdgeWords * edges.size());
  for (const auto& e : edges) flat.insert(flat.end(), e.begin(), e.end());
  return flat;
}

std::vector<Index> gather_on_zero(const std::vector<Index>& mine, int rank, int ranks) {
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(ranks), at(ranks + 1, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, PETSC_COMM_WORLD);
  for (int r = 0; r < ranks; ++r) at[r + 1] = at[r] + counts[r];
  std::vector<Index> all(rank == 0 ? at[ranks] : 0);
  MPI_Gatherv(mine.data(), count, MPI_INT64_T, all.data(), counts.data(), at.data(), MPI_INT64_T, 0,
              PETSC_COMM_WORLD);
  return all;
}

// Rank 0: components of the contracted graph, as analyse_topology numbers them. Returns the
// component of each node (nodes sorted by root: `roots`); counts in `t`.
std::vector<Index> join(const std::vector<Index>& nodes, const std::vector<Index>& edges,
                        std::vector<Index>& roots, NetworkTopology& t) {
  const std::size_t m = nodes.size() / kNodeWords;
  std::vector<std::size_t> order(m);
  for (std::size_t k = 0; k < m; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return nodes[kNodeWords * a] < nodes[kNodeWords * b];
  });
  roots.resize(m);
  for (std::size_t k = 0; k < m; ++k) roots[k] = nodes[kNodeWords * order[k]];
  auto node_of = [&](Index root) {
    return static_cast<std::size_t>(std::lower_bound(roots.begin(), roots.end(), root) -
                                    roots.begin());
  };
  const std::size_t e = edges.size() / kEdgeWords;
  const ImageGraph graph = image_graph(m, [&](auto&& add) {
    for (std::size_t k = 0; k < e; ++k) {
      const Index* w = &edges[kEdgeWords * k];
      add(node_of(w[0]), node_of(w[1]),
          Eigen::Vector3i(static_cast<int>(w[2]), static_cast<int>(w[3]), static_cast<int>(w[4])));
    }
  });
  const std::vector<std::size_t>& start = graph.start;
  const std::vector<ImageGraph::Edge>& links = graph.edges;
  std::vector<Index> component(m, -1);
  std::vector<char> visited(m, 0);
  std::vector<Eigen::Vector3i> offset(m, Eigen::Vector3i::Zero());
  std::vector<std::size_t> queue;
  for (std::size_t first = 0; first < m; ++first) {
    if (visited[first]) continue;
    visited[first] = 1;
    queue.assign(1, first);
    WindingRank winding;
    Index spheres = 0;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::size_t p = queue[head];
      const Index* node = &nodes[kNodeWords * order[p]];
      spheres += node[1];
      for (Index k = 0; k < node[2] && winding.rank() < 3; ++k)
        winding.add(Eigen::Vector3d(double(node[3 + 3 * k]), double(node[4 + 3 * k]),
                                    double(node[5 + 3 * k])));
      for (std::size_t l = start[p]; l < start[p + 1]; ++l) {
        const Eigen::Vector3i reached = offset[p] + links[l].image;
        const std::size_t q = links[l].to;
        if (!visited[q]) {
          visited[q] = 1;
          offset[q] = reached;
          queue.push_back(q);
        } else if (winding.rank() < 3) {
          winding.add((reached - offset[q]).cast<double>());
        }
      }
    }
    if (winding.rank() == 3) {
      for (std::size_t p : queue) component[p] = Index(t.spanning_components);
      ++t.spanning_components;
      t.loaded_spheres += std::size_t(spheres);
    } else {
      ++t.floating_clusters;
      t.floating_spheres += std::size_t(spheres);
    }
  }
  return component;
}

}  // namespace

PartTopology distributed_topology(const PartGraph& part, int rank, int ranks) {
  Clusters c = contract(part);
  ask_ghost_roots(part, c, ranks);
  const std::vector<Index> nodes = gather_on_zero(c.nodes, rank, ranks);
  const std::vector<Index> edges = gather_on_zero(cluster_edges(part, c), rank, ranks);
  PartTopology result;
  std::vector<Index> roots, component;
  std::uint64_t counts[6] = {};
  if (rank == 0) {
    component = join(nodes, edges, roots, result.counts);
    counts[0] = result.counts.spanning_components;
    counts[1] = result.counts.loaded_spheres;
    counts[2] = result.counts.floating_clusters;
    counts[3] = result.counts.floating_spheres;
    counts[4] = nodes.size() / kNodeWords;
    counts[5] = edges.size() / kEdgeWords;
  }
  // Every rank learns the component of every cluster (2 words per cluster).
  std::uint64_t m = roots.size();
  MPI_Bcast(&m, 1, MPI_UINT64_T, 0, PETSC_COMM_WORLD);
  roots.resize(m);
  component.resize(m);
  MPI_Bcast(roots.data(), static_cast<int>(m), MPI_INT64_T, 0, PETSC_COMM_WORLD);
  MPI_Bcast(component.data(), static_cast<int>(m), MPI_INT64_T, 0, PETSC_COMM_WORLD);
  MPI_Bcast(counts, 6, MPI_UINT64_T, 0, PETSC_COMM_WORLD);
  result.clusters = counts[4];
  result.edges = counts[5];
  result.counts.spanning_components = counts[0];
  result.counts.loaded_spheres = counts[1];
  result.counts.floating_clusters = counts[2];
  result.counts.floating_spheres = counts[3];
  const std::size_t n = part.original.size();
  result.component.assign(n, -1);
  for (std::size_t l = 0; l < n; ++l) {
    if (c.root[l] < 0) continue;  // rattler, or a ghost without a bond to an own sphere
    const auto at = std::lower_bound(roots.begin(), roots.end(), c.root[l]);
    result.component[l] = static_cast<int>(component[at - roots.begin()]);
  }
  std::uint64_t mine[2] = {c.rattlers, 0}, total[2];
  for (const Bond& b : part.bonds) mine[1] += part.own[b.i] && result.component[b.i] >= 0;
  MPI_Allreduce(mine, total, 2, MPI_UINT64_T, MPI_SUM, PETSC_COMM_WORLD);
  result.counts.rattlers = total[0];
  result.loaded_bonds = total[1];
  return result;
}

}  // namespace dem
