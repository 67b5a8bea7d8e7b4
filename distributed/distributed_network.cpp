// Distributed set-up of the bond network: sub-box with a one-bond ghost layer, local bond
// search, topology from the contracted parts, the rank's operator part.
// SPDX-License-Identifier: MIT
#include "distributed/distributed_network.hpp"

#include <mpi.h>
#include <petscsys.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/network/bond_network.hpp"
#include "core/network/contact_law.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/statics/energy_stop_rule.hpp"
#include "core/timing.hpp"
#include "distributed/distributed_topology.hpp"

namespace dem {
namespace {

// Wrapped fractional coordinates of x, as the operator places spheres in tiles.
Eigen::Vector3d wrapped_fractional(const Cell& cell, const Eigen::Vector3d& x) {
  const Eigen::Vector3d f = cell.h_inverse() * x;
  return Eigen::Vector3d(f[0] - std::floor(f[0]), f[1] - std::floor(f[1]), f[2] - std::floor(f[2]));
}

// Upper bound on the fractional extent of any bond along each axis: |(h^-1 l)_a| <= |row a| |l|.
Eigen::Vector3d extent_bound(const Packing& packing, const BondGaps& gaps) {
  const double r_max = *std::max_element(packing.radius.begin(), packing.radius.end());
  const double length = 2.0 * r_max + gaps.search;
  Eigen::Vector3d e;
  for (int a = 0; a < 3; ++a) e[a] = length * packing.cell.h_inverse().row(a).norm();
  return e;
}

// The rank's spheres and their ghosts, in packing order.
struct Part {
  Packing packing;
  std::vector<int> phase;
  std::vector<PetscInt> original;  // index in the whole packing
  std::vector<char> own;
  std::vector<int> owner;
};

// Own spheres (of the rank's tiles) and every other sphere within `reach` (fractional, per axis,
// periodic) of the rank's sub-box: all far ends of own bonds.
Part take_part(const Sample& sample, const std::array<int, 3>& tiles, const Eigen::Vector3d& reach,
               int rank, int ranks) {
  const SubBoxes boxes(ranks);
  const std::array<int, 3> box = boxes.box_of(rank);
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const std::array<int, 2> range = boxes.tile_range(a, box[a], tiles[a]);
    lo[a] = double(range[0]) / tiles[a];
    hi[a] = double(range[1]) / tiles[a];
  }
  const Packing& whole = sample.packing;
  Part part;
  part.packing.cell = whole.cell;
  part.packing.spec = whole.spec;
  for (std::size_t p = 0; p < whole.x.size(); ++p) {
    const Eigen::Vector3d f = wrapped_fractional(whole.cell, whole.x[p]);
    std::array<int, 3> c;
    for (int a = 0; a < 3; ++a) c[a] = std::min(tiles[a] - 1, static_cast<int>(f[a] * tiles[a]));
    const int owner = boxes.owner(c, tiles);
    const bool own = owner == rank;
    bool near = true;
    for (int a = 0; a < 3 && near && !own; ++a) {
      if (boxes.dims[a] == 1 || (f[a] >= lo[a] && f[a] < hi[a])) continue;
      const double below = lo[a] - f[a], above = f[a] - hi[a];
      const double distance =
          std::min(below - std::floor(below), above - std::floor(above));
      near = distance <= reach[a] * (1.0 + 1e-9) + 1e-12;
    }
    if (!own && !near) continue;
    part.packing.x.push_back(whole.x[p]);
    part.packing.radius.push_back(whole.radius[p]);
    part.phase.push_back(sample.phase[p]);
    part.original.push_back(static_cast<PetscInt>(p));
    part.own.push_back(own ? 1 : 0);
    part.owner.push_back(owner);
  }
  return part;
}

// persistence of the whole network from the traces of every rank's own spheres.
int whole_persistence(const BondOperator& op, const std::vector<std::uint32_t>& own, int rank,
                      int ranks) {
  std::vector<double> traces(own.size());
  for (std::size_t k = 0; k < own.size(); ++k)
    traces[k] = detail::translational_trace(op.layout(), own[k]);
  const int count = static_cast<int>(traces.size());
  std::vector<int> counts(ranks), offsets(ranks + 1, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, PETSC_COMM_WORLD);
  for (int r = 0; r < ranks; ++r) offsets[r + 1] = offsets[r] + counts[r];
  std::vector<double> all(rank == 0 ? offsets[ranks] : 0);
  MPI_Gatherv(traces.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
              MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  int persistence = rank == 0 ? detail::stop_persistence(std::move(all)) : 1;
  MPI_Bcast(&persistence, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  return persistence;
}

double peak_megabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

}  // namespace

std::optional<std::array<int, 3>> distributed_tile_grid(const Packing& packing,
                                                        const BondGaps& gaps) {
  if (packing.radius.empty()) return std::nullopt;
  const std::array<int, 3> tiles =
      BondOperator::tile_grid(extent_bound(packing, gaps), packing.x.size());
  for (int n : tiles)
    if (n < 2) return std::nullopt;
  return tiles;
}

DistributedNetwork set_up_distributed(Sample& sample, const BondGaps& gaps,
                                      const std::array<int, 3>& tiles) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &ranks);
  auto start = std::chrono::steady_clock::now();
  const std::size_t spheres = sample.packing.x.size();
  Part part = take_part(sample, tiles, extent_bound(sample.packing, gaps), rank, ranks);
  // The whole packing is not kept: from here on a rank holds its part only.
  std::vector<Eigen::Vector3d>().swap(sample.packing.x);
  std::vector<double>().swap(sample.packing.radius);
  std::vector<int>().swap(sample.phase);

  std::vector<Bond> bonds;
  if (!part.packing.x.empty()) {
    const std::vector<NeighbourPair> pairs =
        find_neighbour_pairs(part.packing.cell, part.packing.x, part.packing.radius, gaps.search);
    bonds = build_bonds_of_part(part.packing, part.phase, sample.materials, sample.bonding, gaps,
                                pairs);
  }
  // The bonds of own spheres (a bond counted by the rank of its end i).
  std::size_t kept = 0;
  std::uint64_t own_bonds = 0, total = 0;
  for (const Bond& b : bonds) {
    if (!part.own[b.i] && !part.own[b.j]) continue;
    own_bonds += part.own[b.i];
    bonds[kept++] = b;
  }
  bonds.resize(kept);
  MPI_Allreduce(&own_bonds, &total, 1, MPI_UINT64_T, MPI_SUM, PETSC_COMM_WORLD);
  if (total == 0) throw no_bonds_error(sample.bonding, gaps.max_gap);
  const double seconds_bonds = seconds_since(start);
  start = std::chrono::steady_clock::now();
  PartTopology topology =
      distributed_topology({part.original, part.own, part.owner, bonds}, rank, ranks);
  NetworkTopology local = topology.counts;
  local.component = std::move(topology.component);
  std::vector<PetscInt> excluded;  // own spheres not loaded
  for (std::size_t l = 0; l < part.original.size(); ++l)
    if (part.own[l] && local.component[l] < 0) excluded.push_back(part.original[l]);
  const double seconds_topology = seconds_since(start);
  const double peak_topology = peak_megabytes();

  start = std::chrono::steady_clock::now();
  DistributedNetwork net;
  net.op = std::make_unique<BondOperator>(part.packing.cell, part.packing.x, part.packing.radius,
                                          bonds, local, contact_point(sample.bonding.law), tiles);
  std::vector<PetscInt> original(net.op->sphere_count());
  for (std::size_t s = 0; s < original.size(); ++s)
    original[s] = part.original[net.op->sphere_of(s)];
  part = Part();
  std::vector<Bond>().swap(bonds);
  net.decomposition = decompose_part(net.op->layout(), original, excluded, rank, ranks);
  for (std::size_t s = 0; s < original.size(); ++s)
    if (net.decomposition.owner[s] == rank) net.own.push_back(static_cast<std::uint32_t>(s));
  const Matrix6d affine = net.op->affine_stiffness_of(net.own);
  MPI_Allreduce(affine.data(), net.affine.data(), 36, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  net.persistence = whole_persistence(*net.op, net.own, rank, ranks);
  net.bonds = total;
  net.loaded_bonds = topology.loaded_bonds;
  net.topology = topology.counts;
  net.seconds_bonding = seconds_bonds + seconds_topology;
  net.seconds_setup = seconds_since(start);

  // Per rank: own and ghost spheres, peak memory so far; rank 0 reports the extremes.
  const std::size_t ghosts = original.size() - net.own.size();
  double figures[4] = {double(net.own.size()), double(ghosts), peak_topology, peak_megabytes()};
  double largest[4], smallest[4];
  MPI_Reduce(figures, largest, 4, MPI_DOUBLE, MPI_MAX, 0, PETSC_COMM_WORLD);
  MPI_Reduce(figures, smallest, 4, MPI_DOUBLE, MPI_MIN, 0, PETSC_COMM_WORLD);
  if (rank == 0) {
    std::fprintf(stderr,
                 "petsc set-up: %d ranks, %zu spheres, tiles %d x %d x %d: own %.0f-%.0f, ghosts "
                 "%.0f-%.0f per rank; sub-box and bonds %.3f s, topology %.3f s (%zu clusters, %zu "
                 "edges joined on rank 0), "
                 "operator part %.3f s; peak RSS %.1f MB on rank 0 after the topology, %.1f MB "
                 "max per rank after the set-up\n",
                 ranks, spheres, tiles[0], tiles[1], tiles[2], smallest[0], largest[0],
                 smallest[1], largest[1], seconds_bonds, seconds_topology, topology.clusters,
                 topology.edges, net.seconds_setup,
                 peak_topology, largest[3]);
  }
  return net;
}

}  // namespace dem
