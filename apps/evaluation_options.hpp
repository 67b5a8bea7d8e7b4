// Command-line options shared by the commands that run DEM evaluations of one packing:
// the packing (generated or a file), the run cache and the solver tolerance.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "calibrate/evaluator.hpp"
#include "core/statics/static_solver.hpp"

namespace dem::app {

struct EvaluationChoice {
  std::size_t particles = 20000;
  std::uint64_t seed = 1;
  std::string packing;  ///< packing file instead of generating one
  std::string cache;    ///< run-cache file; empty = the default path
  bool is_cache_off = false;
  double solver_tolerance = StaticSolverOptions{}.tolerance;
  std::string law = "flat_joint";  ///< --law: contact law name (contact_law.hpp)
  std::string law_parameters;      ///< --law-parameters: JSON object of the law's common keys
};

/// Adds --particles, --seed, --packing, --cache, --no-cache, --solver-tolerance, --law and
/// --law-parameters.
void add_evaluation_options(CLI::App* cmd, EvaluationChoice& choice);

/// The packing the options name.
calibrate::PackingSource packing_source(const EvaluationChoice& choice);

/// The law --law and --law-parameters name.
/// @throws InputError naming the option and the key.
ContactLaw contact_law(const EvaluationChoice& choice);

/// Evaluator options (cache path resolved, law read) with progress lines to stderr.
/// @throws InputError naming --law or --law-parameters for a bad law.
calibrate::EvaluatorOptions evaluator_options(const EvaluationChoice& choice);

/// Folder for files derived from the cache (surrogates): the cache's folder, or the current
/// folder with --no-cache.
std::string cache_folder(const EvaluationChoice& choice);

}  // namespace dem::app
