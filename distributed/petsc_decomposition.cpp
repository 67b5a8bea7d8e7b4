// Sub-box decomposition of the operator's tiles over the ranks.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_decomposition.hpp"

#include <mpi.h>

namespace dem {

Decomposition decompose(const detail::OperatorLayout& layout, int ranks) {
  int dims[3] = {0, 0, 0};
  MPI_Dims_create(ranks, 3, dims);
  Decomposition d;
  d.owner.resize(layout.spheres);
  const std::array<int, 3>& n = layout.tiles_per_axis;
  for (std::size_t t = 0; t < layout.tile_count(); ++t) {
    const std::array<int, 3>& c = layout.tile_coord[t];
    const int box = ((c[2] * dims[2] / n[2]) * dims[1] + c[1] * dims[1] / n[1]) * dims[0] +
                    c[0] * dims[0] / n[0];
    for (std::uint32_t s = layout.tile_first[t]; s < layout.tile_first[t + 1]; ++s)
      d.owner[s] = box;
  }
  d.first.assign(ranks + 1, 0);
  for (int o : d.owner) ++d.first[o + 1];
  for (int r = 0; r < ranks; ++r) d.first[r + 1] += d.first[r];
  std::vector<PetscInt> fill(d.first.begin(), d.first.end() - 1);
  d.global.resize(layout.spheres);
  for (std::size_t s = 0; s < layout.spheres; ++s) d.global[s] = fill[d.owner[s]]++;
  return d;
}

}  // namespace dem
