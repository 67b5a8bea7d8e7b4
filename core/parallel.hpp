// Deterministic parallel helpers: reductions whose result does not depend on the thread count.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace dem {

/// Threads a parallel region may use: OpenMP's current limit, or 1 in a build without OpenMP.
inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Limits the parallel regions this thread starts to `threads` (no-op without OpenMP).
inline void set_max_threads(int threads) {
#ifdef _OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
}

/// Rows per chunk of a deterministic reduction: partial sums are formed per fixed chunk and then
/// added in chunk order, so the rounding is the same for any number of threads.
constexpr std::size_t kReductionChunk = 4096;

/// Sum over rows [0, rows) of `term(row)`, returning `width` sums; term writes into acc[0..width).
template <typename Term>
std::vector<double> deterministic_sum(std::size_t rows, std::size_t width, Term term) {
  const std::size_t chunks = (rows + kReductionChunk - 1) / kReductionChunk;
  std::vector<double> partial(chunks * width, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    double* acc = &partial[c * width];
    const std::size_t end = (c + 1) * kReductionChunk < rows ? (c + 1) * kReductionChunk : rows;
    for (std::size_t row = c * kReductionChunk; row < end; ++row) term(row, acc);
  }
  std::vector<double> total(width, 0.0);
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t k = 0; k < width; ++k) total[k] += partial[c * width + k];
  return total;
}

}  // namespace dem
