// Cached DEM evaluations: canonical keys, claim-compute-store, and the one static solve.
// SPDX-License-Identifier: MIT
#include "calibrate/evaluator.hpp"

#include <chrono>
#include <sstream>

#include "calibrate/fnv_hash.hpp"
#include "core/error.hpp"
#include "core/packing/generator.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/timing.hpp"

namespace dem::calibrate {

const std::string& core_fingerprint() {
  static const std::string value = [] {
    PackingSpec spec;
    spec.particles = 200;
    spec.seed = 7;
    Sample sample;
    sample.packing = generate_packing(spec);
    sample.phase.assign(spec.particles, 0);
    sample.materials = {{1.0e9, 3.0, 1.0}};
    sample.bonding.gap_ratio = 0.6;
    const Homogenization h = homogenize(sample, StaticSolverOptions{});
    Fnv1a64 f;
    f.update(packing_content_hash(sample.packing));
    f.update(h.solution.C.data(), sizeof(double) * 36);
    return f.hex();
  }();
  return value;
}

Evaluator::Evaluator(PackingSource packing, EvaluatorOptions options)
    : packing_(std::move(packing)), options_(std::move(options)) {
  if (!(options_.solver_tolerance > 0.0) || options_.max_iterations < 1) {
    throw std::invalid_argument("Evaluator: solver tolerance must be > 0, max_iterations >= 1");
  }
  validate(options_.law, "law");
  if (!options_.cache_path.empty()) {
    cache_ = std::make_unique<RunCache>(options_.cache_path, kEvaluationFormat);
    for (const std::string& note : cache_->notes())
      if (options_.progress) options_.progress(note);
  }
}

Evaluator::~Evaluator() = default;

std::string Evaluator::key_text(const EvaluationPoint& p, bool with_moduli) const {
  std::ostringstream s;
  s << "dempc-evaluation v" << kEvaluationFormat << " dempc=" << DEM_VERSION
    << " core=" << core_fingerprint() << " packing=" << packing_.identity() << " phases=1"
    << " gap_ratio=" << exact(p.gap_ratio) << " interface_rule=" << dem::to_string(p.interface_rule)
    << " radius_factor=" << exact(p.material.radius_factor);
  if (options_.law.name != ContactLawName::flat_joint) s << " " << dem::key_text(options_.law);
  if (with_moduli) {
    s << " E_star=" << exact(p.material.E_star) << " K_star=" << exact(p.material.K_star);
  }
  s << " solver=static tolerance=" << exact(options_.solver_tolerance)
    << " max_iterations=" << options_.max_iterations << " cases=" << to_string(p.cases);
  return s.str();
}

CacheKey Evaluator::key(const EvaluationPoint& point) const {
  return {key_text(point, true), key_text(point, false)};
}

const Packing& Evaluator::packing() { return packing_.get(cache_.get(), options_.progress); }

Evaluation Evaluator::compute(const EvaluationPoint& point) {
  if (!sample_) {
    sample_ = std::make_unique<Sample>();
    sample_->packing = packing();
    sample_->phase.assign(sample_->packing.x.size(), 0);
    sample_->phase_names = {"phase"};
    sample_->bonding.law = options_.law;
  }
  // The bond list depends only on the packing and the gap (and the rule, which one phase does not
  // use): kept while they stay, a new point only restiffens it. A restiffened network solves
  // bitwise as a fresh one, so results do not depend on which evaluations came before.
  double seconds_search = 0.0;  // neighbour search, outside the network's own timings [s]
  const bool is_same_network = network_ && sample_->bonding.gap_ratio == point.gap_ratio &&
                               sample_->bonding.interface_rule == point.interface_rule;
  if (is_same_network) {
    network_->restiffen(std::vector<BondMaterial>{point.material});
  } else {
    network_.reset();  // a failed build leaves none behind
    sample_->materials = {point.material};
    sample_->bonding.gap_ratio = point.gap_ratio;
    sample_->bonding.interface_rule = point.interface_rule;
    const auto start = std::chrono::steady_clock::now();
    const double search = bond_search_gap(sample_->packing, sample_->bonding);
    if (search > pairs_search_gap_) {
      pairs_ = find_neighbour_pairs(sample_->packing.cell, sample_->packing.x,
                                    sample_->packing.radius, search);
      pairs_search_gap_ = search;
    }
    seconds_search = seconds_since(start);
    network_ = std::make_unique<StaticNetwork>(*sample_, pairs_);
  }
  StaticSolverOptions solver;
  solver.tolerance = options_.solver_tolerance;
  solver.max_iterations = options_.max_iterations;
  solver.cases = point.cases;
  solver.keep_fields = false;  // an evaluation keeps C and scalars only
  const Homogenization h = network_->homogenize(solver);
  if (!h.solution.converged) {
    std::ostringstream msg;
    msg << "static solver did not converge in " << h.solution.iterations
        << " iterations (estimated error " << h.solution.estimated_error << ", tolerance "
        << options_.solver_tolerance << ") at K* = " << point.material.K_star << ", gap ratio "
        << point.gap_ratio;
    throw NumericalError(msg.str());
  }
  Evaluation e;
  e.point = point;
  e.C = h.solution.C;
  e.E = h.isotropic.E;
  e.nu = h.isotropic.nu;
  e.G = point.cases == LoadCases::all ? h.isotropic.G : 0.0;
  e.coordination = h.coordination;
  e.bonds = h.bonds;
  e.loaded_bonds = h.loaded_bonds;
  e.iterations = h.solution.iterations;
  e.is_converged = h.solution.converged;
  e.estimated_error = h.solution.estimated_error;
  e.seconds = seconds_search + h.seconds_bonding + h.seconds_setup + h.seconds_solve;
  stats_.seconds_computing += e.seconds;
  return e;
}

Evaluation Evaluator::evaluate(const EvaluationPoint& point) {
  validate(point.material, "evaluation");
  ++stats_.evaluations;
  if (!cache_) {
    ++stats_.computed;
    return compute(point);
  }
  bool is_computed_here = false;
  Evaluation result;
  const std::string text = cache_->get_or_compute(
      key(point),
      [&]() {
        result = compute(point);
        is_computed_here = true;
        return evaluation_to_json(result);
      },
      [&](const std::string& value) {
        try {
          result = evaluation_from_json(value);
          return true;
        } catch (const InputError&) {
          return false;  // damaged or of another layout: recompute
        }
      });
  if (is_computed_here) {
    ++stats_.computed;
  } else {
    ++stats_.cache_hits;
    result.is_cache_hit = true;
  }
  return result;
}

}  // namespace dem::calibrate
