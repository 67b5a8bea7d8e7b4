// Evaluations farmed over ranks: rank 0 reads and writes the cache, every rank computes misses.
// SPDX-License-Identifier: MIT
#include "calibrate/farmed_evaluations.hpp"

#include <atomic>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "farm/rank_farm.hpp"

namespace dem::calibrate {
namespace {

// The evaluations of points[items[k]] on this rank's threads, counted for `progress`.
std::vector<Evaluation> evaluate_share(EvaluatorPool& pool,
                                       const std::vector<EvaluationPoint>& points,
                                       const std::vector<std::size_t>& items,
                                       const ShareProgress& progress) {
  std::vector<Evaluation> out(items.size());
  std::atomic<std::size_t> done{0};
  pool.for_each(items.size(), [&](Evaluator& evaluator, std::size_t k) {
    out[k] = evaluator.evaluate(points[items[k]]);
    const std::size_t n = ++done;
    if (progress) progress(n, items.size());
  });
  return out;
}

// Rank 0's cached values of every point ("" = not cached), on every rank.
std::vector<std::string> cached_values(EvaluatorPool& pool,
                                       const std::vector<EvaluationPoint>& points) {
  nlohmann::json hits = nlohmann::json::array();
  if (farm::is_writer()) {
    Evaluator& evaluator = pool.primary();
    for (const EvaluationPoint& p : points) {
      std::string value;
      if (RunCache* cache = evaluator.cache()) {
        if (auto found = cache->find(evaluator.key(p))) {
          try {
            (void)evaluation_from_json(*found);
            value = *found;
          } catch (const InputError&) {
            // of another layout: a miss, recomputed and stored again
          }
        }
      }
      hits.push_back(value);
    }
  }
  return nlohmann::json::parse(farm::broadcast(hits.dump())).get<std::vector<std::string>>();
}

}  // namespace

std::vector<Evaluation> evaluate_farmed(EvaluatorPool& pool,
                                        const std::vector<EvaluationPoint>& points,
                                        const ShareProgress& progress) {
  if (farm::size() == 1) {
    std::vector<std::size_t> all(points.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return evaluate_share(pool, points, all, progress);
  }
  const std::vector<std::string> cached = cached_values(pool, points);
  std::vector<std::size_t> misses;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (cached[i].empty()) misses.push_back(i);

  const std::vector<std::string> computed =
      farm::map(misses.size(), [&](const std::vector<std::size_t>& share) {
        std::vector<std::size_t> items;
        for (std::size_t k : share) items.push_back(misses[k]);
        std::vector<std::string> texts;
        for (const Evaluation& e : evaluate_share(pool, points, items, progress))
          texts.push_back(evaluation_to_json(e));
        return texts;
      });

  std::vector<Evaluation> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (cached[i].empty()) continue;
    out[i] = evaluation_from_json(cached[i]);
    out[i].is_cache_hit = true;
  }
  Evaluator& writer = pool.primary();
  for (std::size_t k = 0; k < misses.size(); ++k) {
    out[misses[k]] = evaluation_from_json(computed[k]);
    // Rank 0 stores the other ranks' results (its own are stored already: then a no-op).
    if (RunCache* cache = writer.cache()) {
      cache->get_or_compute(writer.key(points[misses[k]]), [&]() { return computed[k]; });
    }
  }
  return out;
}

}  // namespace dem::calibrate
