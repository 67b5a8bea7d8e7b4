// Evaluators of one packing on parallel threads, for work made of many independent evaluations.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "calibrate/evaluator.hpp"

namespace dem::calibrate {

/// `jobs` evaluators of the same packing, each with its own run-cache connection (RunCache is
/// one connection per thread), used by for_each() on `jobs` threads. The OpenMP threads are
/// split between the jobs: a job's solves use max(1, omp_get_max_threads() / jobs) threads,
/// so jobs x solver threads stays within the machine. Results do not depend on `jobs`: every
/// evaluation is bitwise the same whatever thread runs it (the solver is thread-count
/// independent) and the cache stores each at most once. On MPI ranks other than 0 the pool has
/// no run cache (rank 0 is the job's single writer, see farm/rank_farm.hpp).
class EvaluatorPool {
 public:
  /// @param jobs number of parallel evaluators, >= 1.
  /// @throws InputError if the cache cannot be opened or jobs < 1.
  EvaluatorPool(PackingSource packing, EvaluatorOptions options, int jobs);
  ~EvaluatorPool();

  int jobs() const { return static_cast<int>(evaluators_.size()); }
  /// The first evaluator (for serial work: packing, cache, options).
  Evaluator& primary() { return *evaluators_.front(); }
  const Evaluator& primary() const { return *evaluators_.front(); }

  /// Runs task(evaluator, i) for every i in [0, count) on up to `jobs` threads, handing out the
  /// indices in increasing order. Progress lines of all jobs go through one lock. If tasks throw, the remaining
  /// indices are skipped and the exception of the lowest index is rethrown.
  void for_each(std::size_t count, const std::function<void(Evaluator&, std::size_t)>& task);

  /// The evaluators' progress callback, behind the pool's lock: safe from any job, and lines
  /// sent through it never interleave with the evaluators' own.
  const Progress& progress() const { return options_.progress; }

  /// Counts summed over the evaluators.
  EvaluatorStats stats() const;

 private:
  PackingSource packing_;
  EvaluatorOptions options_;
  std::vector<std::unique_ptr<Evaluator>> evaluators_;
  bool is_spread_ = false;  // the other evaluators share the primary's loaded packing
};

}  // namespace dem::calibrate
