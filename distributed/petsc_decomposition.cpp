// Sub-box decomposition of the operator's tiles over the ranks.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_decomposition.hpp"

#include <mpi.h>
#include <petscao.h>

#include "distributed/petsc_session.hpp"

namespace dem {
namespace {

// Global block rows of the owned spheres: by rank, then in operator order.
void number_rows(Decomposition& d, int ranks) {
  d.first.assign(ranks + 1, 0);
  for (int o : d.owner) ++d.first[o + 1];
  for (int r = 0; r < ranks; ++r) d.first[r + 1] += d.first[r];
  std::vector<PetscInt> fill(d.first.begin(), d.first.end() - 1);
  d.global.resize(d.owner.size());
  for (std::size_t s = 0; s < d.owner.size(); ++s) d.global[s] = fill[d.owner[s]]++;
}

// Owner of every sphere of `layout`, from its tile.
std::vector<int> tile_owners(const detail::OperatorLayout& layout, const SubBoxes& boxes) {
  std::vector<int> owner(layout.spheres);
  for (std::size_t t = 0; t < layout.tile_count(); ++t) {
    const int o = boxes.owner(layout.tile_coord[t], layout.tiles_per_axis);
    for (std::uint32_t s = layout.tile_first[t]; s < layout.tile_first[t + 1]; ++s) owner[s] = o;
  }
  return owner;
}

}  // namespace

SubBoxes::SubBoxes(int ranks) { MPI_Dims_create(ranks, 3, dims); }

int SubBoxes::owner(const std::array<int, 3>& c, const std::array<int, 3>& n) const {
  return ((c[2] * dims[2] / n[2]) * dims[1] + c[1] * dims[1] / n[1]) * dims[0] +
         c[0] * dims[0] / n[0];
}

std::array<int, 2> SubBoxes::tile_range(int a, int b, int n) const {
  // The tiles t with floor(t p / n) == b: ceil(b n / p) <= t < ceil((b + 1) n / p).
  const int p = dims[a];
  return {{(b * n + p - 1) / p, ((b + 1) * n + p - 1) / p}};
}

std::array<int, 3> SubBoxes::box_of(int rank) const {
  return {{rank % dims[0], (rank / dims[0]) % dims[1], rank / (dims[0] * dims[1])}};
}

Decomposition decompose(const detail::OperatorLayout& layout, int ranks) {
  Decomposition d;
  d.owner = tile_owners(layout, SubBoxes(ranks));
  number_rows(d, ranks);
  return d;
}

Decomposition decompose_part(const detail::OperatorLayout& layout,
                             const std::vector<PetscInt>& original,
                             const std::vector<PetscInt>& excluded, int rank, int ranks) {
  Decomposition d;
  d.owner = tile_owners(layout, SubBoxes(ranks));
  std::vector<PetscInt> own_original, own_row, ghost;
  PetscInt own = 0;
  for (int o : d.owner) own += o == rank;
  d.first.assign(ranks + 1, 0);
  MPI_Allgather(&own, 1, MPIU_INT, d.first.data() + 1, 1, MPIU_INT, PETSC_COMM_WORLD);
  for (int r = 0; r < ranks; ++r) d.first[r + 1] += d.first[r];
  d.global.assign(layout.spheres, 0);
  PetscInt next = d.first[rank];
  for (std::size_t s = 0; s < layout.spheres; ++s) {
    if (d.owner[s] == rank) {
      d.global[s] = next++;
      own_original.push_back(original[s]);
      own_row.push_back(d.global[s]);
    } else {
      ghost.push_back(original[s]);
    }
  }
  // An AO maps a permutation of 0 .. N - 1: the spheres left out of the operator are numbered
  // after the loaded ones, by rank.
  PetscInt left_out = PetscInt(excluded.size()), before = 0;
  MPI_Exscan(&left_out, &before, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  if (rank == 0) before = 0;
  for (std::size_t k = 0; k < excluded.size(); ++k) {
    own_original.push_back(excluded[k]);
    own_row.push_back(d.first.back() + before + PetscInt(k));
  }
  // Never null, even on a rank without spheres: a null petsc array means "natural ordering".
  own_original.reserve(1);
  own_row.reserve(1);
  AO ao;
  petsc_check(AOCreateMemoryScalable(PETSC_COMM_WORLD, PetscInt(own_row.size()),
                                     own_original.data(), own_row.data(), &ao),
              "AOCreateMemoryScalable");
  petsc_check(AOApplicationToPetsc(ao, PetscInt(ghost.size()), ghost.data()),
              "AOApplicationToPetsc");
  AODestroy(&ao);
  std::size_t g = 0;
  for (std::size_t s = 0; s < layout.spheres; ++s)
    if (d.owner[s] != rank) d.global[s] = ghost[g++];
  return d;
}

}  // namespace dem
