// dempc bench --explicit: time per step, bond updates per second and time to the static answer of
// the explicit path's uniaxial-strain and servo-controlled tension tests.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

#include "core/network/bond_network.hpp"
#include "core/network/sample.hpp"

namespace dem::app {

/// E* of the timing benches' one-phase bond material [Pa]; their moduli are reported over it.
constexpr double kBenchEStar = 1.0e11;

/// The one-phase cell the timing benches (`bench`, `bench --explicit`) run on: `packing` with
/// bond material E* = kBenchEStar and `K_star`, bonded at `gap_ratio` of the mean radius.
Sample bench_cell(Packing packing, double K_star, double gap_ratio);

/// Solver tolerance of the static answer the explicit benches measure against: converged far
/// below the 0.1 % asked of the explicit path [-].
constexpr double kStaticReferenceTolerance = 1e-10;

/// max(|E / E_ref - 1|, |nu / nu_ref - 1|) of one measurement; infinity where not finite [-].
double moduli_error(double E, double nu, double E_ref, double nu_ref);

/// First index from which `error` stays within `level` to the end, or -1 (an oracle stop: the
/// explicit test itself cannot know that moment).
long settled_within(const std::vector<double>& error, double level);

struct ExplicitBenchOptions {
  std::vector<std::size_t> sizes{5000, 20000};
  int repeats = 3;      ///< wall times are medians of this many runs
  double K_star = 5.6;  ///< bond material: E* = kBenchEStar and this K*
  double gap_ratio = BondingOptions{}.gap_ratio;
  int stepping_steps = 100;  ///< steps of the plain stepping measurement
};

/// One row per size and damping profile ("paper": local 0.7; "fast": viscous 0.3 per step; both
/// with density scaling; "physical": local 0.7 with solid-sphere masses). Each row has the step
/// time and bond updates per second, and per test (uniaxial strain along x; servo-controlled
/// tension along x) the steps and wall time until E and nu stay within 1 % and 0.1 % of the static
/// answer, and until the test's own stop criterion.
nlohmann::json bench_explicit(const ExplicitBenchOptions& options);

}  // namespace dem::app
