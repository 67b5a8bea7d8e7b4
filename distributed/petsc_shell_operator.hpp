// The bond operator as a PETSc MATSHELL (the threaded solver's matrix-free kernel on the rank's
// spheres) and its rank-local SSOR as a PCSHELL: CG on PETSc without an assembled matrix.
// SPDX-License-Identifier: MIT
#pragma once
#include <petscksp.h>

#include <array>
#include <cstdint>
#include <vector>

#include "core/statics/operator_layout.hpp"
#include "core/statics/solver_kernels.hpp"
#include "distributed/petsc_decomposition.hpp"

namespace dem {

/// K of the rank's rows, applied by the operator's own kernel (one load case per product): the
/// rank scatters the values of its ghosts (far ends of its bonds owned by other ranks) into a
/// full-length work vector and runs the kernel over its tiles. Preconditioner: symmetric block
/// Gauss-Seidel with the solver's relaxation (SSOR, the threaded solver's, without Eisenstat's
/// trick) over the rank's own spheres, in sweep order, the couplings to other ranks' spheres left
/// out: block Jacobi over the ranks, so it needs no communication. If a diagonal block is not
/// definite (a sphere bonded only to its own images), 6x6 block Jacobi with pseudo-inverses
/// instead, as the threaded solver falls back. The operator (and `d`) must outlive this object.
class PetscShellOperator {
 public:
  PetscShellOperator(const detail::OperatorLayout& layout, const Decomposition& d, int rank,
                     double relaxation);
  ~PetscShellOperator();
  PetscShellOperator(const PetscShellOperator&) = delete;
  PetscShellOperator& operator=(const PetscShellOperator&) = delete;

  Mat matrix() const { return matrix_; }
  /// Makes `pc` a PCSHELL applying the preconditioner above.
  void use_as_preconditioner(PC pc);
  /// Whether the preconditioner is the SSOR (false: the block-Jacobi fallback).
  bool uses_ssor() const { return ssor_; }
  /// in.K in of the last product (all ranks), for the energy stopping rule (EnergyStop).
  const double* curvature() const { return &curvature_; }

 private:
  static PetscErrorCode multiply(Mat matrix, Vec in, Vec out);
  static PetscErrorCode precondition(PC pc, Vec in, Vec out);
  void scatter_in(const double* local, double* full) const;
  void gather_out(const double* full, double* local) const;
  template <typename Visit>
  void for_own_tiles(int colour, Visit visit) const;

  const detail::OperatorLayout& layout_;
  const detail::SweepKernels<1>& kernel_;
  std::vector<std::uint32_t> own_;                   // own spheres in local row order
  std::array<std::vector<std::uint32_t>, 8> tiles_;  // own non-empty tiles of each colour
  std::vector<std::uint32_t> ghost_;                 // in the order of ghost_values_
  bool ssor_ = true;
  double curvature_ = 0.0;
  Buffer<double> inverse_;  // omega D_s^-1 per sphere (packed), or D_s^+ (block Jacobi)
  // Full-length work vectors, 6 entries per loaded sphere; only the rank's own entries (and the
  // ghosts' in `in_`) are written, the others stay 0, so the sweeps see no other rank's values.
  Buffer<double> in_, out_, forward_, scaled_, backward_;
  Mat matrix_ = nullptr;
  Vec ghost_values_ = nullptr;
  VecScatter to_ghosts_ = nullptr;
};

}  // namespace dem
