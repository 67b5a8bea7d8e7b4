// The packing, cache and solver options of evaluation commands.
// SPDX-License-Identifier: MIT
#include "apps/evaluation_options.hpp"

#include <filesystem>
#include <iostream>

#include "apps/preflight.hpp"
#include "apps/range_check.hpp"
#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/value_range.hpp"
#include "farm/rank_farm.hpp"

namespace dem::app {

void add_evaluation_options(CLI::App* cmd, EvaluationChoice& choice) {
  auto* particles = cmd->add_option("--particles", choice.particles,
                                    "Spheres of the generated packing")
                        ->capture_default_str()
                        ->check(CLI::Range(std::size_t{1},
                                           static_cast<std::size_t>(ranges::kMaxParticles)));
  auto* seed =
      cmd->add_option("--seed", choice.seed, "Seed of the generated packing")->capture_default_str();
  cmd->add_option("--packing", choice.packing, "Packing file to use instead of generating one")
      ->check(CLI::ExistingFile)
      ->excludes(particles)
      ->excludes(seed);
  auto* cache = cmd->add_option("--cache", choice.cache,
                                "Run cache file (default $XDG_CACHE_HOME/dempc/runs.sqlite)");
  cmd->add_flag("--no-cache", choice.is_cache_off, "Compute every evaluation, store nothing")
      ->excludes(cache);
  cmd->add_option("--solver-tolerance", choice.solver_tolerance, "Static solver tolerance [-]")
      ->capture_default_str()
      ->check(in_range(ranges::kSolverTolerance));
  cmd->add_option("--law", choice.law,
                  "Contact law: flat_joint, yade_cohfrict or lammps_bpm_rotational")
      ->capture_default_str();
  cmd->add_option("--law-parameters", choice.law_parameters,
                  "JSON object of the law's common parameters, e.g. "
                  "'{\"alphaKr\": 2, \"interactionDetectionFactor\": 1.2}' (README \"Contact "
                  "laws\")");
}

ContactLaw contact_law(const EvaluationChoice& choice) {
  contact_law_name_from_string(choice.law, "--law");  // names --law, not the JSON, if unknown
  nlohmann::json object = choice.law_parameters.empty()
                              ? nlohmann::json::object()
                              : parse_json_text(choice.law_parameters, "--law-parameters");
  if (!object.is_object() || object.contains("name")) {
    throw InputError("--law-parameters must be a JSON object without \"name\" (the law is --law)");
  }
  object["name"] = choice.law;
  return read_contact_law(object, "--law-parameters");
}

calibrate::PackingSource packing_source(const EvaluationChoice& choice) {
  if (!choice.packing.empty()) return calibrate::PackingSource::file(choice.packing);
  require_memory_for_spheres(choice.particles, "--particles");
  PackingSpec spec;
  spec.particles = choice.particles;
  spec.seed = choice.seed;
  return calibrate::PackingSource::generated(spec);
}

calibrate::EvaluatorOptions evaluator_options(const EvaluationChoice& choice) {
  calibrate::EvaluatorOptions options;
  if (!choice.is_cache_off) {
    options.cache_path =
        choice.cache.empty() ? calibrate::RunCache::default_path() : choice.cache;
  }
  options.solver_tolerance = choice.solver_tolerance;
  options.law = contact_law(choice);
  // Rank 0 reports for the job (the other ranks' lines would repeat its own).
  if (farm::is_writer()) {
    options.progress = [](const std::string& line) { std::cerr << line << "\n"; };
  }
  return options;
}

std::string cache_folder(const EvaluationChoice& choice) {
  if (choice.is_cache_off) return ".";
  const std::string path =
      choice.cache.empty() ? calibrate::RunCache::default_path() : choice.cache;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace dem::app
