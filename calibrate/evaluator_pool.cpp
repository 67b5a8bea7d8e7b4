// A pool of evaluators: one per thread, sharing one loaded packing.
// SPDX-License-Identifier: MIT
#include "calibrate/evaluator_pool.hpp"

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "farm/rank_farm.hpp"

namespace dem::calibrate {
namespace {

int solver_threads_per_job(int jobs) {
  const int total = max_threads();
  return total / jobs > 1 ? total / jobs : 1;
}

}  // namespace

EvaluatorPool::EvaluatorPool(PackingSource packing, EvaluatorOptions options, int jobs)
    : packing_(std::move(packing)), options_(std::move(options)) {
  if (jobs < 1) throw InputError("jobs must be >= 1, got " + std::to_string(jobs));
  // Single writer: ranks other than 0 never open the run cache (evaluate_farmed() gives them
  // rank 0's hits and has rank 0 store their results).
  if (!farm::is_writer()) options_.cache_path.clear();
  if (options_.progress) {
    // One lock for the progress lines of every job.
    auto lock = std::make_shared<std::mutex>();
    options_.progress = [lock, inner = options_.progress](const std::string& line) {
      std::lock_guard<std::mutex> guard(*lock);
      inner(line);
    };
  }
  evaluators_.push_back(std::make_unique<Evaluator>(packing_, options_));
  evaluators_.resize(static_cast<std::size_t>(jobs));
}

EvaluatorPool::~EvaluatorPool() = default;

void EvaluatorPool::for_each(std::size_t count,
                             const std::function<void(Evaluator&, std::size_t)>& task) {
  if (count == 0) return;
  const std::size_t workers = std::min<std::size_t>(evaluators_.size(), count);
  if (workers > 1 && !is_spread_) {
    // Obtain the packing once (generation or a file read), then give every job a copy.
    primary().packing();
    for (std::size_t w = 1; w < evaluators_.size(); ++w) {
      evaluators_[w] = std::make_unique<Evaluator>(primary().packing_source(), options_);
    }
    is_spread_ = true;
  }
  std::atomic<std::size_t> next{0};
  std::mutex error_lock;
  std::exception_ptr error;
  std::size_t error_index = count;
  const int threads = solver_threads_per_job(static_cast<int>(workers));
  auto work = [&](std::size_t w) {
    set_max_threads(threads);
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        task(*evaluators_[w], i);
      } catch (...) {
        std::lock_guard<std::mutex> guard(error_lock);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        next = count;  // skip what is left
      }
    }
  };
  if (workers == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(work, w);
    for (std::thread& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

EvaluatorStats EvaluatorPool::stats() const {
  EvaluatorStats total;
  for (const auto& e : evaluators_) {
    if (!e) continue;
    total.evaluations += e->stats().evaluations;
    total.computed += e->stats().computed;
    total.cache_hits += e->stats().cache_hits;
    total.seconds_computing += e->stats().seconds_computing;
  }
  return total;
}

}  // namespace dem::calibrate
