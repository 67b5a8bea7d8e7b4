// Options of the commands that use a phase surrogate: its design and where its file lives.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "apps/evaluation_options.hpp"
#include "calibrate/phase_surrogate.hpp"

namespace dem::app {

struct SurrogateChoice {
  calibrate::SurrogateDesign design;
  std::string path;  ///< explicit surrogate file; empty = the default path
  bool is_rebuild = false;
  int jobs = 0;  ///< parallel evaluations; 0 = one per OpenMP thread
};

/// Adds --samples, --max-degree, --surrogate-K, --surrogate-gap, --gap-nodes, --node-K-samples,
/// --surrogate, --rebuild-surrogate and --jobs.
void add_surrogate_options(CLI::App* cmd, SurrogateChoice& choice);

/// The surrogate file: --surrogate, else phase_surrogate_path() in `folder`.
std::string surrogate_path(const SurrogateChoice& choice, const std::string& folder,
                           const calibrate::EvaluatorPool& pool);

/// --jobs, or the number of OpenMP threads.
int job_count(const SurrogateChoice& choice);

/// One line per output: chosen degree, CV RMS and max error (relative for E/E* and G/E*); for a
/// gap-node surrogate one line per node (gap, Z, CV max errors) and the max over nodes.
void print_surrogate_report(const calibrate::PhaseSurrogate& surrogate, std::ostream& os);

}  // namespace dem::app
