// dempc bench --peer yade: the same network in dempc and in Yade, time at equal accuracy.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "apps/peer_yade.hpp"

namespace dem::app {

/// Exit status of `bench --peer yade` where Yade is not installed (the ctest/automake skip code).
constexpr int kPeerUnavailableExit = 77;

struct PeerBenchOptions {
  std::string peer;  ///< "yade", or empty: no peer run
  std::string scene = "data/scenes/glass_20k.json";
  std::string columns = "all";  ///< "all" or Voigt columns 1..6, e.g. "1" or "1,4"
  int runs = 3;                 ///< Yade runs (medians), dempc repeats per tolerance
  std::string out = "peer_bench.json";
  /// > 0: fail (exit 3) if any converged entry of Yade and dempc differs by more than this,
  /// relative to the largest diagonal entry of C [-].
  double max_difference = 0.0;
  YadeSettings yade;
};

/// Adds --peer and its --peer-* options to `bench`.
void add_peer_options(CLI::App* cmd, PeerBenchOptions& options);

/// Runs the comparison: dempc's exact C (tolerance 1e-10) is the reference; Yade runs each
/// column `runs` times; dempc runs a ladder of tolerances and the loosest one reaching the band
/// is timed. Prints the table, writes options.out (format "dempc-peer-bench", version 1).
/// Where Yade is absent it says so on stderr and exits with kPeerUnavailableExit.
void run_peer_bench(const PeerBenchOptions& options);

}  // namespace dem::app
