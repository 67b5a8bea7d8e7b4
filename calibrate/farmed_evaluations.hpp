// Many independent DEM evaluations of one packing over the job's MPI ranks and the pool's threads.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <functional>
#include <vector>

#include "calibrate/evaluation.hpp"
#include "calibrate/evaluator_pool.hpp"

namespace dem::calibrate {

/// Called after each evaluation this rank computed or read: (done, of) for this rank's share.
using ShareProgress = std::function<void(std::size_t done, std::size_t of)>;

/// The evaluations of `points`, in point order, on every rank of the job (farm/rank_farm.hpp).
/// One rank: pool.for_each() of Evaluator::evaluate(), as before. Several: rank 0, the single
/// writer, looks every point up in its run cache and broadcasts the hits; the misses are shared
/// round-robin over the ranks and, within a rank, over the pool's jobs; rank 0 stores what the
/// other ranks computed. The values are bitwise those of one rank: an evaluation does not depend
/// on the thread or rank that computes it and its JSON form round-trips exactly.
/// @throws as Evaluator::evaluate(), the error of the lowest failing point of the lowest rank.
std::vector<Evaluation> evaluate_farmed(EvaluatorPool& pool,
                                        const std::vector<EvaluationPoint>& points,
                                        const ShareProgress& progress = {});

}  // namespace dem::calibrate
