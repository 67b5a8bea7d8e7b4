// Energy-decrease stopping rule of the static CG solvers.
// SPDX-License-Identifier: MIT
#include "core/statics/energy_stop_rule.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace dem::detail {

double ErrorEstimate::remaining() const {
  const std::size_t n = decreases.size();
  if (n < 3) return INFINITY;
  auto ratio = [&](std::size_t k) {
    return decreases[k - 1] > 0.0 ? decreases[k] / decreases[k - 1] : 0.99;
  };
  const double last = ratio(n - 1), before = ratio(n - 2);
  const double rho = std::min(std::max(last, before) + std::max(0.0, last - before), 0.99);
  return decreases.back() * rho / (1.0 - rho);
}

int persistence_for_contrast(double contrast) {
  if (!(contrast > 10.0)) return 1;
  return 2 + static_cast<int>(std::ceil(2.0 * std::log10(std::min(contrast, 1e12))));
}

double translational_trace(const OperatorLayout& layout, std::size_t s) {
  const double* block = &layout.block[kBlockStride * s];
  return block[packed_index(0, 0)] + block[packed_index(1, 1)] + block[packed_index(2, 2)];
}

int stop_persistence(const OperatorLayout& layout) {
  std::vector<double> trace(layout.spheres);
  for (std::size_t b = 0; b < layout.spheres; ++b) trace[b] = translational_trace(layout, b);
  return stop_persistence(std::move(trace));
}

int stop_persistence(std::vector<double> trace) {
  if (trace.empty()) return 1;
  const double largest = *std::max_element(trace.begin(), trace.end());
  std::nth_element(trace.begin(), trace.begin() + trace.size() / 2, trace.end());
  const double median = trace[trace.size() / 2];
  return persistence_for_contrast(median > 0.0 ? largest / median : INFINITY);
}

}  // namespace dem::detail
