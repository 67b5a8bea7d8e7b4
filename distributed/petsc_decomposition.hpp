// Which rank owns which loaded sphere, and its PETSc number: the operator's spatial tiles split
// into a grid of sub-boxes, one per rank.
// SPDX-License-Identifier: MIT
#pragma once
#include <petscsys.h>

#include <vector>

#include "core/statics/operator_layout.hpp"

namespace dem {

/// Owner rank of every loaded sphere and the global (PETSc) block row of each: by rank, then in
/// operator order, so a rank's rows are its spheres in operator order. A tile (tx, ty, tz) of an
/// n-tile axis goes to sub-box floor(t p / n) of p (the px x py x pz grid of MPI_Dims_create):
/// every tile belongs to exactly one rank.
struct Decomposition {
  std::vector<int> owner;
  std::vector<PetscInt> global;  ///< global block row of loaded sphere s
  std::vector<PetscInt> first;   ///< first global block row of each rank, and the total
};

Decomposition decompose(const detail::OperatorLayout& layout, int ranks);

}  // namespace dem
