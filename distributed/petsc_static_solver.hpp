// The static solve on PETSc over MPI: the bond stiffness as a distributed block matrix with
// algebraic multigrid, or matrix-free with per-rank SSOR; CG; C from the energy formula of the
// threaded solver.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "core/statics/static_solver.hpp"
#include "distributed/petsc_decomposition.hpp"

namespace dem {

/// Operator and preconditioner of the PETSc CG.
enum class PetscMethod {
  gamg,   ///< assembled MATAIJ, PCGAMG (smoothed aggregation)
  hypre,  ///< assembled MATAIJ, hypre BoomerAMG, nodal coarsening over the 6 dofs of a sphere
  /// MATSHELL: the threaded solver's matrix-free kernel; PCSHELL: SSOR over each rank's spheres,
  /// block Jacobi over the ranks (PetscShellOperator)
  shell,
};

/// Selects the method of every later solve_static_petsc (the program sets it once from --solver;
/// a function pointer backend carries no state).
void set_petsc_method(PetscMethod method);

/// Solves the load cases of `op` on PETSC_COMM_WORLD (PetscInitialize must have run; every rank
/// passes the same operator), the stiffness assembled as a MATAIJ of block size 6 (3.18's GAMG
/// refuses MATMPIBAIJ) and solved case after case, or applied matrix-free (PetscMethod::shell) to
/// all cases side by side in one CG.
/// Decomposition: the operator's spatial tiles are split into a px x py x pz grid of sub-boxes
/// (MPI_Dims_create), each rank owns the rows of the spheres of its sub-box, and the columns of the
/// far ends in other sub-boxes (across sub-box and periodic faces) are its ghosts; each rank
/// inserts only its own rows, so assembly sends nothing. Stopping rule: with an AMG,
/// unpreconditioned relative residual |K q + f| / |f| <= sqrt(tolerance) / 30 per case (see README
/// "Running on a cluster" for why that bounds the C error by tolerance); matrix-free, the threaded
/// solver's energy rule per case (EnergyStop). Null space: the three translations of each spanning
/// component (set on the assembled K; matrix-free, CG runs without a projection, as the threaded
/// one, and they are removed from the solution); near-null space of an AMG: the constant vector of
/// each of the six dofs. Deterministic for a given rank count, not bitwise across rank counts.
StaticSolution solve_static_petsc(const BondOperator& op, const StaticSolverOptions& options);

/// A rank's part of a distributed operator: `op` holds the rank's own spheres and the ghosts its
/// bonds reach (or, replicated, every sphere), `decomposition` the owner and global row of each
/// of op's spheres.
struct PetscOperatorPart {
  const BondOperator& op;
  const Decomposition& decomposition;
  Matrix6d affine;  ///< affine stiffness of the whole network [Pa]
  int persistence;  ///< the energy rule's persistence for the whole network (stop_persistence)
  /// Whether the solution's fields (w, theta of every loaded sphere) are gathered on every rank.
  bool gather_fields;
  double seconds_decomposition;  ///< reported with the assembly [s]
};

/// The same solve on the ranks' parts (all ranks call it with their own part): only the rank's
/// rows are touched.
StaticSolution solve_static_petsc_part(const PetscOperatorPart& part,
                                       const StaticSolverOptions& options);

}  // namespace dem
