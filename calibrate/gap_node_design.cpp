// Where a gap-node surrogate samples: its gap nodes and the K* values at each node.
// SPDX-License-Identifier: MIT
#include "calibrate/gap_node_design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "calibrate/text_format.hpp"
#include "core/error.hpp"

namespace dem::calibrate {
namespace {

double three_digits(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return std::strtod(text, nullptr);
}

// `intervals` steps uniform in ln gap from lo to hi; lo included, hi not.
void append_geometric(double lo, double hi, std::size_t intervals, std::vector<double>& out) {
  if (intervals == 0) return;
  out.push_back(lo);
  const double step = std::log(hi / lo) / static_cast<double>(intervals);
  for (std::size_t k = 1; k < intervals; ++k) {
    out.push_back(three_digits(lo * std::exp(step * static_cast<double>(k))));
  }
}

}  // namespace

std::vector<double> gap_node_values(const SurrogateDesign& d) {
  if (!(d.node_gap >= d.gap_min && d.node_gap <= d.gap_max)) {
    throw InputError(fmt("surrogate design: node_gap %g must lie in the gap range [%g, %g]",
                         d.node_gap, d.gap_min, d.gap_max));
  }
  const std::size_t intervals = d.gap_nodes - 1;
  const double low = std::log(d.node_gap / d.gap_min), high = std::log(d.gap_max / d.node_gap);
  // Each side that has a length gets at least one interval.
  std::size_t below =
      static_cast<std::size_t>(std::lround(static_cast<double>(intervals) * low / (low + high)));
  if (low > 0.0) below = std::max<std::size_t>(below, 1);
  if (high > 0.0) below = std::min(below, intervals - 1);
  std::vector<double> nodes;
  append_geometric(d.gap_min, d.node_gap, below, nodes);
  append_geometric(d.node_gap, d.gap_max, intervals - below, nodes);
  nodes.push_back(d.gap_max);
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    if (!(nodes[i] > nodes[i - 1])) {
      throw InputError(
          fmt("surrogate design: %zu gap nodes over [%g, %g] collide at 3 "
              "significant digits (gap %g); use fewer nodes",
              d.gap_nodes, d.gap_min, d.gap_max, nodes[i]));
    }
  }
  return nodes;
}

std::vector<double> node_K_values(const SurrogateDesign& d) {
  const double t0 = std::log(d.K_min), t1 = std::log(d.K_max);
  const std::size_t n = d.node_K_samples;
  std::vector<double> K(n);
  for (std::size_t i = 0; i < n; ++i) {
    // cos from pi to 0: increasing; the ends exact so that the box ends are sampled.
    const double u =
        0.5 * (1.0 - std::cos(M_PI * static_cast<double>(i) / static_cast<double>(n - 1)));
    K[i] = std::clamp(std::exp(t0 + u * (t1 - t0)), d.K_min, d.K_max);
  }
  K.front() = d.K_min;
  K.back() = d.K_max;
  return K;
}

}  // namespace dem::calibrate
