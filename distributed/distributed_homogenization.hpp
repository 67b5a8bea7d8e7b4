// dem::homogenize with the set-up distributed over the ranks: each rank builds only its part of
// the network, and PETSc solves on the parts.
// SPDX-License-Identifier: MIT
#pragma once
#include "core/statics/homogenization.hpp"

namespace dem {

/// The homogenization of `sample` by the PETSc solver chosen with set_petsc_method, each rank
/// setting up only its part of the network (set_up_distributed; `sample`'s packing is freed
/// once the rank has taken its part). C, the lab tests and the network counts are those of
/// dem::homogenize (C to the solver tolerance; the counts exactly); the solution carries no
/// fields (w, theta). Falls back to dem::homogenize (every rank building the whole network, PETSc
/// solving) for a cell a few bonds wide (distributed_tile_grid) and for the Yade kinematics
/// (yade_cohfrict avoiding granular ratcheting), which solve on the whole network. Collective.
/// @throws as dem::homogenize.
Homogenization homogenize_distributed(Sample sample, const StaticSolverOptions& solver);

}  // namespace dem
