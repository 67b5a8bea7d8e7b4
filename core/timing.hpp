// Wall-clock helpers shared by the engines, the calibration and the benches.
// SPDX-License-Identifier: MIT
#pragma once
#include <chrono>
#include <string>
#include <vector>

namespace dem {

/// Wall time elapsed since `start` on the steady clock [s].
double seconds_since(std::chrono::steady_clock::time_point start);

/// Median of `values` (the mean of the two middle ones for an even count); `values` not empty.
double median(std::vector<double> values);

/// The current time in UTC as ISO 8601, e.g. "2026-01-31T12:00:00Z" (thread-safe).
std::string utc_now();

}  // namespace dem
