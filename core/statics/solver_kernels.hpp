// Per-sphere kernels of the bond operator (products, Gauss-Seidel sweeps, CG updates), compiled
// for several instruction sets and chosen once at run time, so the binary stays portable.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>

#include "core/statics/operator_layout.hpp"

namespace dem::detail {

/// Arguments of SweepKernels::backward; the optional parts are null when unused.
struct BackwardArgs {
  const double* inverse = nullptr;
  const double* alpha = nullptr;  ///< R step lengths: x += alpha v, r -= alpha p first
  const double* p = nullptr;
  double* x = nullptr;
  double* r = nullptr;           ///< v <- D r + beta v
  const double* beta = nullptr;  ///< R weights
  double* dot = nullptr;         ///< R sums of r . D r (with r)
  double* v = nullptr;
  double* t = nullptr;
};

/// Arguments of SweepKernels::forward; the optional parts are null when unused.
struct ForwardArgs {
  const double* inverse = nullptr;
  double c = 1.0;
  const double* v = nullptr;
  const double* t = nullptr;
  double* y = nullptr;
  double* s = nullptr;
  const double* r = nullptr;
  double* dot = nullptr;  ///< R sums (3 R with r)
};

/// Kernels over a range of loaded spheres [begin, end) for R right-hand sides. Vectors are R-wide
/// per-sphere arrays, entry (s, d, r) at [(6 s + d) R + r]; `inverse` holds one packed symmetric
/// block per sphere at [kBlockStride s] (the solver passes omega D_s^-1); D_s is
/// OperatorLayout::block.
/// Every kernel visits its spheres in a fixed order and touches only the spheres of its range
/// (it reads neighbours), so tiles of one colour may run in parallel (OperatorLayout).
template <int R>
struct SweepKernels {
  /// out_s = diagonal_scale D_s in_s + sum_o K_so in_o, the sum over all neighbours o, or with
  /// upper_only over those after s (then out = (diagonal_scale D + L^T) in, L the strictly lower
  /// block triangle of K in sweep order).
  void (*apply)(const OperatorLayout& layout, std::size_t begin, std::size_t end,
                double diagonal_scale, bool upper_only, const double* in, double* out);
  /// Backward Gauss-Seidel step, s = end-1 down to begin (BackwardArgs):
  ///   [x_s += alpha v_s, r_s -= alpha p_s]  (if alpha: the previous CG step, folded in)
  ///   [v_s <- D_s r_s + beta v_s, dot += r_s . D_s r_s]  (if r: the CG direction update; with
  ///                                         beta = 0 the old v_s is not read)
  ///   t_s = inverse_s (v_s - sum_{o > s} K_so t_o).
  void (*backward)(const OperatorLayout& layout, std::size_t begin, std::size_t end,
                   const BackwardArgs& args);
  /// Forward Gauss-Seidel step, s = begin up to end-1 (ForwardArgs):
  ///   y_s = inverse_s (v_s - c D_s t_s - sum_{o < s} K_so y_o)
  /// (no t term if t is null); y may be t. If s is given, s_s = t_s + y_s and dot[k] += v_s . s_s,
  /// and if r is given too, dot[R + k] += r_s . D_s s_s and dot[2 R + k] += s_s . D_s s_s.
  void (*forward)(const OperatorLayout& layout, std::size_t begin, std::size_t end,
                  const ForwardArgs& args);
  /// x += alpha p, r -= alpha s, then dot[r] += r_s . D_s r_s.
  void (*update)(const OperatorLayout& layout, std::size_t begin, std::size_t end,
                 const double* alpha, const double* p, const double* s, double* x, double* r,
                 double* dot);
  /// out_s = gradient at s of the bond energy of the affine relative displacements
  /// du = G_r l of its bonds (no rotation), G_r(a, b) at G[(3 a + b) R + r]; bonds to a sphere's
  /// own image are not half-bonds and are left out.
  void (*macro)(const OperatorLayout& layout, std::size_t begin, std::size_t end, const double* G,
                double* out);
  const char* isa;  ///< instruction set the kernels were compiled for
};

/// The fastest kernels this CPU runs (AVX-512, AVX2+FMA or the portable baseline). The
/// environment variable DEM_KERNEL_ISA = generic | avx2 | avx512 forces a variant (for
/// benchmarks); an unsupported request falls back to the best supported one.
template <int R>
const SweepKernels<R>& sweep_kernels();

/// The kernels compiled for one instruction set ("generic", "avx2", "avx512"), or null if this
/// CPU or build lacks it (for tests that compare the variants).
template <int R>
const SweepKernels<R>* sweep_kernels_for(const char* isa);

/// The coupling block K_so of half-bond h (own sphere s, far end o), row-major 6x6 in `block`:
/// the columns are the portable kernel's products with the unit vectors, so an assembled matrix
/// (the PETSc engine) and the matrix-free products share one bond law.
void coupling_block(const HalfBond& h, double* block);

}  // namespace dem::detail
