// DEM evaluations of one packing through the run cache: the single place calibration runs DEM.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "calibrate/evaluation.hpp"
#include "calibrate/packing_source.hpp"
#include "calibrate/run_cache.hpp"
#include "core/statics/homogenization.hpp"
#include "core/statics/static_network.hpp"

namespace dem::calibrate {

/// Receives one human-readable progress line (no trailing newline).
using Progress = std::function<void(const std::string&)>;

struct EvaluatorOptions {
  /// Run-cache file; empty = no cache (every evaluation is computed, nothing is written).
  std::string cache_path;
  /// Static solver tolerance (StaticSolverOptions::tolerance) of every evaluation [-]. Part of
  /// every cache key.
  double solver_tolerance = StaticSolverOptions{}.tolerance;
  int max_iterations = 20000;  ///< StaticSolverOptions::max_iterations, keyed as well
  /// Contact law of every evaluation (EvaluationPoint's E* and K* are the law's modulus and
  /// ratio, contact_law.hpp); keyed when it is not flat_joint, so flat-joint keys stay as before.
  ContactLaw law;
  Progress progress;           ///< packing generation and cache notes
};

/// Fingerprint of the core's numerics (16 hex digits): FNV-1a 64 of a 200-sphere packing
/// generated with a fixed spec and of its stiffness from homogenize() with default solver
/// options, computed once per process (about 10 ms). Cache keys carry it with DEM_VERSION, so
/// a change to the generator, the bond law or the solver (its preconditioner, say) that moves
/// results invalidates cached evaluations even when nobody bumps the version.
const std::string& core_fingerprint();

/// Counts over the life of an Evaluator.
struct EvaluatorStats {
  std::size_t evaluations = 0;     ///< evaluate() calls [-]
  std::size_t computed = 0;        ///< of those, solved here [-]
  std::size_t cache_hits = 0;      ///< of those, read from the run cache [-]
  double seconds_computing = 0.0;  ///< wall time of bonding, set-up and solve [s]
};

/// Runs DEM evaluations (the static solve of dem::homogenize on a one-phase sample) of one
/// packing, each at most once. The bond network of the last gap is kept (StaticNetwork): an
/// evaluation at the same gap only restiffens it and solves, bitwise as a fresh build would; one
/// at another gap reuses the neighbour pairs of the widest gap searched so far.
/// Results are looked up in, and stored to, the run cache under a key of everything that changes
/// them (packing identity, every EvaluationPoint field, solver tolerance and iteration
/// limit, load cases, DEM_VERSION, core_fingerprint() and kEvaluationFormat). The packing is
/// obtained only when an evaluation has to be computed, so a fully cached calibration never
/// generates or loads it. A failed evaluation (exception, or a solver that did not converge) is
/// never stored.
class Evaluator {
 public:
  /// @throws InputError if the cache cannot be opened.
  Evaluator(PackingSource packing, EvaluatorOptions options);
  ~Evaluator();

  /// One evaluation (cached or computed).
  /// @throws InputError for bad parameters or a gap that bonds nothing; NumericalError if the
  /// network does not span the cell or the solver does not converge.
  Evaluation evaluate(const EvaluationPoint& point);

  /// The canonical cache key of an evaluation.
  CacheKey key(const EvaluationPoint& point) const;

  /// The packing (generating or loading it if needed).
  const Packing& packing();
  PackingSource& packing_source() { return packing_; }
  const PackingSource& packing_source() const { return packing_; }

  bool has_cache() const { return cache_ != nullptr; }
  /// The run cache, or nullptr with --no-cache.
  RunCache* cache() { return cache_.get(); }
  const EvaluatorStats& stats() const { return stats_; }
  const EvaluatorOptions& options() const { return options_; }

 private:
  Evaluation compute(const EvaluationPoint& point);
  std::string key_text(const EvaluationPoint& point, bool with_moduli) const;
  PackingSource packing_;
  std::unique_ptr<Sample> sample_;          // built on the first computation
  std::unique_ptr<StaticNetwork> network_;  // bonds and operator of sample_'s gap and rule
  // Neighbour pairs of the widest search so far: a smaller gap filters them (bitwise the same
  // bonds), so a design over gaps searches the packing about once.
  std::vector<NeighbourPair> pairs_;
  double pairs_search_gap_ = -1.0;  // [m]; < 0: none yet
  EvaluatorOptions options_;
  std::unique_ptr<RunCache> cache_;
  EvaluatorStats stats_;
};

}  // namespace dem::calibrate
