// Exact quasi-static homogenization: the stiffness tensor of a linear bond network in a periodic
// cell from the equilibrium under the six unit macro strains, with no time stepping.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/statics/bond_operator.hpp"

namespace dem {

/// Which macro strains to impose.
enum class LoadCases {
  all,     ///< the six Voigt cases: the full 6x6 C
  normal,  ///< eps_11, eps_22, eps_33 only: the normal 3x3 block (enough for E and nu), half cost
};

/// Preconditioner of the conjugate gradients.
enum class Preconditioner {
  /// Symmetric Gauss-Seidel (SSOR) over the operator's tiles, applied with Eisenstat's trick so an
  /// iteration costs about one product; block Jacobi where a sphere's 6x6 block is singular (a
  /// sphere bonded only to its own images). About 2.4x fewer iterations than block Jacobi.
  automatic,
  ssor,          ///< as automatic, but throws std::invalid_argument if a block is singular
  block_jacobi,  ///< 6x6 block Jacobi (the pseudo-inverse of singular blocks)
};

struct StaticSolution;
struct StaticSolverOptions;

/// A solver that replaces the threaded one (the PETSc engine of distributed/, set by the program
/// when it is built with MPI and asked for it): solve_static then hands the operator to it.
using StaticSolverBackend = StaticSolution (*)(const BondOperator& op,
                                               const StaticSolverOptions& options);

struct StaticSolverOptions {
  /// Stop when the estimated remaining error of every computed diagonal entry of C, relative to
  /// the largest one, is below this [-]. The off-diagonal error is bounded by the diagonal ones.
  double tolerance = 1.0e-5;
  int max_iterations = 20000;
  LoadCases cases = LoadCases::all;
  Preconditioner preconditioner = Preconditioner::automatic;
  /// SSOR relaxation factor omega in (0, 2) [-]; 1 is symmetric Gauss-Seidel. The default saved
  /// ~0.6 of 9-16 iterations to C at 1e-5 over omega = 1 on random packings (5k-68k spheres).
  double relaxation = 1.3;
  /// Optional initial guess: the fields of an earlier solution on an operator with the same
  /// loaded spheres (e.g. the same packing at a neighbouring K*), same number of cases. Not owned;
  /// must outlive the call. Null: start from zero fluctuation.
  const StaticSolution* initial_guess = nullptr;
  /// false: the caller needs no fields (an evaluation needs only C), and the threaded solver
  /// leaves StaticSolution::w and theta empty. Not part of a run's identity: C is the same.
  bool keep_fields = true;
  /// Null: the threaded SSOR-CG of this file. Not part of a run's identity: a backend must give
  /// C to the same tolerance.
  StaticSolverBackend backend = nullptr;
};

/// Equilibrium of the network under unit macro strains.
struct StaticSolution {
  /// Stiffness in Voigt order 11, 22, 33, 23, 13, 12 with engineering shear strains, stress
  /// tension positive [Pa]. With LoadCases::normal only the top-left 3x3 block is set, the rest 0.
  Matrix6d C = Matrix6d::Zero();
  int cases = 6;                   ///< load cases computed (6 or 3)
  bool converged = false;          ///< the error estimate met the tolerance
  int iterations = 0;              ///< conjugate-gradient iterations (all cases run in lockstep)
  double estimated_error = 0.0;    ///< estimated relative error of C at exit [-]
  double relative_residual = 0.0;  ///< max over cases of |K q + f| / |f| at exit [-]
  double asymmetry = 0.0;          ///< max |C - C^T| / max |C| before symmetrisation [-]
  /// Fluctuation w [m] and rotation theta [rad] of each loaded sphere per load case, with the
  /// mean translation of every spanning component removed. Empty from the
  /// threaded solver without StaticSolverOptions::keep_fields.
  std::vector<std::vector<Eigen::Vector3d>> w, theta;
};

/// Solves K q = -f for every load case by preconditioned conjugate gradients (symmetric
/// Gauss-Seidel by default, see Preconditioner), the cases run in lockstep so each sweep over the
/// bonds serves all of them. Results are bitwise identical for any thread count.
/// C is the energy of the equilibrium state, C_kl = (1/V)(A_kl + f_k.q_l + q_k.f_l + q_k.K q_l),
/// which equals the Love-Weber stress of the equilibrium (paper Eq. 1) and whose error is
/// quadratic in the solver error. The stopping test estimates the remaining energy decrease
/// from the observed convergence rate. The translations of each spanning component (the null
/// space of K) are harmless: the loads are orthogonal to them.
/// @throws std::invalid_argument for a tolerance <= 0, max_iterations < 1, a relaxation outside
/// (0, 2), or an initial guess of the wrong size.
StaticSolution solve_static(const BondOperator& op, const StaticSolverOptions& options = {});

}  // namespace dem
