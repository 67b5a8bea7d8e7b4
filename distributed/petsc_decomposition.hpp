// Which rank owns which loaded sphere, and its PETSc number: the operator's spatial tiles split
// into a grid of sub-boxes, one per rank.
// SPDX-License-Identifier: MIT
#pragma once
#include <petscsys.h>

#include <array>
#include <vector>

#include "core/statics/operator_layout.hpp"

namespace dem {

/// Owner rank of every loaded sphere and the global (PETSc) block row of each: by rank, then in
/// operator order, so a rank's rows are its spheres in operator order. A tile (tx, ty, tz) of an
/// n-tile axis goes to sub-box floor(t p / n) of p (the px x py x pz grid of MPI_Dims_create):
/// every tile belongs to exactly one rank.
/// The px x py x pz grid of sub-boxes of `ranks` ranks (MPI_Dims_create) over a tile grid.
struct SubBoxes {
  explicit SubBoxes(int ranks);
  /// Rank owning tile coordinates c of an n-tile grid: sub-box floor(c_a p_a / n_a) per axis,
  /// sub-box (bx, by, bz) being rank (bz py + by) px + bx.
  int owner(const std::array<int, 3>& c, const std::array<int, 3>& n) const;
  /// Tiles [first, last) along axis a of an n-tile axis owned by sub-box coordinate b.
  std::array<int, 2> tile_range(int a, int b, int n) const;
  /// Sub-box coordinates of `rank`.
  std::array<int, 3> box_of(int rank) const;
  int dims[3] = {0, 0, 0};
};

struct Decomposition {
  std::vector<int> owner;
  std::vector<PetscInt> global;  ///< global block row of loaded sphere s
  std::vector<PetscInt> first;   ///< first global block row of each rank, and the total
};

Decomposition decompose(const detail::OperatorLayout& layout, int ranks);

/// The decomposition of a rank's part of a distributed operator (a BondOperator on the rank's own
/// spheres and their ghosts, on the tile grid all ranks share): the owner of each sphere from its
/// tile, global rows as decompose() numbers them (by rank, then in operator order), those of the
/// ghosts asked of their owners by the spheres' indices in the whole packing (`original`, per
/// operator sphere; PETSc's memory-scalable AO, which maps all spheres: `excluded` lists the
/// rank's spheres left out of the operator, rattlers and floating clusters). Collective.
Decomposition decompose_part(const detail::OperatorLayout& layout,
                             const std::vector<PetscInt>& original,
                             const std::vector<PetscInt>& excluded, int rank, int ranks);

}  // namespace dem
