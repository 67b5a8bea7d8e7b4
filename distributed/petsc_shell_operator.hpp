// The bond operator as PETSc MATSHELLs (the threaded solver's matrix-free kernels on the rank's
// spheres) with the threaded solver's SSOR per rank: CG on PETSc without an assembled matrix.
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

/// K of the rank's rows for `cases` load cases side by side (I (x) K on vectors whose entry
/// (sphere i, dof d, case r) sits at (6 i + d) cases + r, the kernels' layout), applied by the
/// operator's kernels for that many cases, so one sweep over the bonds serves every case: the
/// rank scatters the values of its ghosts (far ends of its bonds owned by other ranks) into a
/// full-length work vector and runs the kernels over its own tiles.
///
/// Preconditioning, as the threaded solver: SSOR with its relaxation omega, applied with
/// Eisenstat's trick, but over each rank's own spheres (in sweep order), the couplings to other
/// ranks left out of the sweeps: block Jacobi over the ranks. With D the block diagonal, L the
/// strictly lower block triangle of the rank-local part of K, Lw = D / omega + L, U = Lw^T and
/// K_x the couplings between ranks, CG runs on
///   Ah = Lw^-1 K U^-1 (transformed()),  Ah v = t + Lw^-1 (v - c D t + K_x t),  t = U^-1 v,
/// c = (2 - omega) / omega, with the block preconditioner D (use_as_preconditioner), on
/// bh = Lw^-1 b (to_transformed), and q = U^-1 xh (from_transformed): PCG on K with the SSOR
/// preconditioner, each product one backward and one forward sweep plus, on several ranks, one
/// ghost exchange of t and the couplings K_x t on the tiles at a sub-box face. Ah is singular
/// where K is (translations), and bh is orthogonal to its null space, so CG needs no projection.
/// If a diagonal block is not definite (a sphere bonded only to its own images), CG runs on K
/// itself with 6x6 block Jacobi (pseudo-inverses), as the threaded solver falls back.
/// The operator's layout (and `d`) must outlive this object.
class PetscShellOperator {
 public:
  /// `cases`: 3 or 6.
  PetscShellOperator(const detail::OperatorLayout& layout, const Decomposition& d, int rank,
                     double relaxation, int cases);
  ~PetscShellOperator();
  PetscShellOperator(const PetscShellOperator&) = delete;
  PetscShellOperator& operator=(const PetscShellOperator&) = delete;

  Mat matrix() const { return matrix_; }  ///< K
  /// Whether CG runs on transformed() (SSOR); false: on matrix() with block Jacobi.
  bool uses_ssor() const { return ssor_; }
  Mat transformed() const { return transformed_; }  ///< Ah (uses_ssor() only)
  void to_transformed(Vec b, Vec bh);               ///< bh = Lw^-1 b
  void from_transformed(Vec xh, Vec q);             ///< q = U^-1 xh
  /// Makes `pc` a PCSHELL: D (with SSOR) or block Jacobi.
  void use_as_preconditioner(PC pc);
  int cases() const { return cases_; }
  /// Per case, v_r.(A v)_r and v_r.res_r of the last product A v by either matrix, res the
  /// input of the last preconditioner application (summed over the ranks), for EnergyStop.
  const std::vector<double>& curvature() const { return curvature_; }
  const std::vector<double>& descent() const { return descent_; }

 private:
  static PetscErrorCode multiply(Mat matrix, Vec in, Vec out);
  static PetscErrorCode multiply_transformed(Mat matrix, Vec in, Vec out);
  static PetscErrorCode precondition(PC pc, Vec in, Vec out);
  Mat create_shell(PetscErrorCode (*product)(Mat, Vec, Vec));
  void scatter_in(const double* local, double* full) const;
  void gather_out(const double* full, double* local) const;
  // Ghost values of the owned entries of `full` (all ranks take part) into `ghost_full`.
  PetscErrorCode exchange_ghosts(Vec owned, double* ghost_full);
  PetscErrorCode record_curvature(Vec in, Vec out, Mat matrix);
  template <typename Visit>
  void for_own_tiles(int colour, Visit visit) const;
  void forward_sweep(const detail::ForwardArgs& args) const;
  void backward_sweep(const detail::BackwardArgs& args) const;
  template <typename Sweep>
  void sweep_between(Vec in, Vec out, const double* swept, Sweep sweep);

  const detail::OperatorLayout& layout_;
  // The kernels for `cases_` cases (one signature for any case count).
  struct Kernels {
    decltype(detail::SweepKernels<1>::apply) apply;
    decltype(detail::SweepKernels<1>::forward) forward;
    decltype(detail::SweepKernels<1>::backward) backward;
  };
  static Kernels kernels_for(int cases);
  int cases_ = 6;
  int row_ = 36;  // entries per sphere, 6 cases_
  Kernels kernel_;
  bool distributed_ = false;                         // more than one rank
  std::vector<std::uint32_t> own_;                   // own spheres in local row order
  std::array<std::vector<std::uint32_t>, 8> tiles_;  // own non-empty tiles of each colour
  std::vector<std::uint32_t> face_tiles_;            // own tiles with a ghost neighbour
  std::vector<std::uint32_t> ghost_;                 // in the order of ghost_values_
  bool ssor_ = true;
  double omega_ = 1.0;
  Buffer<double> inverse_;  // omega D_s^-1 per sphere (packed), or D_s^+ (block Jacobi)
  // Full-length work vectors, 6 entries per loaded sphere. Only the rank's own entries are
  // written (ghosts' entries only in ghosts_), the others stay 0, so the sweeps see nothing of
  // other ranks.
  Buffer<double> in_, out_, forward_, backward_, ghosts_;
  Buffer<double> residual_;  // own entries of the last preconditioner input
  std::vector<double> curvature_, descent_;
  Mat matrix_ = nullptr, transformed_ = nullptr;
  Vec owned_ = nullptr;  // a vector of K's layout, for the ghost exchange of t
  Vec ghost_values_ = nullptr;
  VecScatter to_ghosts_ = nullptr;
};

}  // namespace dem
