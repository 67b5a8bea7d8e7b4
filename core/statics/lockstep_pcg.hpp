// Preconditioned conjugate gradients for R load cases in lockstep: one operator product and one
// fused update pass per iteration serve all cases (the periodic solver's block-Jacobi variant and
// the free-boundary tests).
// SPDX-License-Identifier: MIT
#pragma once
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "core/parallel.hpp"

namespace dem::detail {

/// Per-case dot products a_r . b_r of two R-wide per-sphere vectors (entry (s, d, r) at
/// [(6 s + d) R + r]), in a fixed summation order.
template <int R>
std::array<double, R> case_dots(const double* a, const double* b, std::size_t spheres) {
  const std::vector<double> s = deterministic_sum(spheres, R, [&](std::size_t p, double* acc) {
    const double* x = a + p * 6 * R;
    const double* y = b + p * 6 * R;
    for (int d = 0; d < 6; ++d)
      for (int r = 0; r < R; ++r) acc[r] += x[d * R + r] * y[d * R + r];
  });
  std::array<double, R> out;
  std::copy(s.begin(), s.end(), out.begin());
  return out;
}

/// The vectors of lockstep PCG, 6 R entries per sphere each.
struct LockstepVectors {
  double* q;    ///< the solution: the initial guess on entry
  double* res;  ///< the residual b - K q: the initial one on entry
  double* z;    ///< the preconditioned residual (scratch)
  double* p;    ///< the search directions (scratch)
  double* s;    ///< K p (scratch)
};

/// PCG on K q = b for R cases at once, starting from the residual in `v.res`; returns the
/// iterations done (at most `max_iterations`).
///   apply(p, s)      s = K p
///   precondition(b)  z = M^-1 res on the rows of sphere b (reads and writes only those)
///   control.converged(rz)              true to stop before the next iteration (rz = res . z)
///   control.step(rz, pKp)              the step lengths alpha
///   control.direction_weights(rz_new, rz)  the weights beta of the old directions
template <int R, class Apply, class Precondition, class Control>
int lockstep_pcg(std::size_t spheres, int max_iterations, const LockstepVectors& v, Apply apply,
                 Precondition precondition, Control& control) {
  const std::size_t entries = spheres * 6 * R;
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < spheres; ++b) precondition(b);
  std::copy(v.z, v.z + entries, v.p);
  std::array<double, R> rz = case_dots<R>(v.res, v.z, spheres);
  int it = 0;
  for (; it < max_iterations; ++it) {
    if (control.converged(rz)) break;
    apply(v.p, v.s);
    const std::array<double, R> alpha = control.step(rz, case_dots<R>(v.p, v.s, spheres));
    // One fused pass: update q and the residual, precondition, and form res . z per case (the
    // same sums, in the same order, as case_dots after the update).
    const std::vector<double> rz_sum =
        deterministic_sum(spheres, R, [&](std::size_t b, double* acc) {
          const std::size_t row = b * 6 * R;
          for (int d = 0; d < 6; ++d)
            for (int r = 0; r < R; ++r) {
              v.q[row + d * R + r] += alpha[r] * v.p[row + d * R + r];
              v.res[row + d * R + r] -= alpha[r] * v.s[row + d * R + r];
            }
          precondition(b);
          for (int d = 0; d < 6; ++d)
            for (int r = 0; r < R; ++r) acc[r] += v.res[row + d * R + r] * v.z[row + d * R + r];
        });
    std::array<double, R> rz_new;
    std::copy(rz_sum.begin(), rz_sum.end(), rz_new.begin());
    const std::array<double, R> beta = control.direction_weights(rz_new, rz);
    rz = rz_new;
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < spheres * 6; ++k)
      for (int r = 0; r < R; ++r) v.p[k * R + r] = v.z[k * R + r] + beta[r] * v.p[k * R + r];
  }
  return it;
}

}  // namespace dem::detail
