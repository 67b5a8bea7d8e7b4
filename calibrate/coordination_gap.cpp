// Bisection over the sorted pair gaps for a target coordination number.
// SPDX-License-Identifier: MIT
#include "calibrate/coordination_gap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "calibrate/fnv_hash.hpp"
#include "core/error.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/packing/neighbour_search.hpp"

namespace dem::calibrate {
namespace {

// Z of the network made of the first `count` pairs.
double coordination_of(std::size_t spheres, const std::vector<Bond>& sorted, std::size_t count) {
  const std::vector<Bond> bonds(sorted.begin(), sorted.begin() + static_cast<long>(count));
  const NetworkTopology topology = analyse_topology(spheres, bonds);
  if (topology.loaded_spheres == 0) return 0.0;
  std::size_t loaded = 0;
  for (const Bond& b : bonds)
    if (topology.component[b.i] >= 0) ++loaded;  // both ends share a component
  return 2.0 * static_cast<double>(loaded) / static_cast<double>(topology.loaded_spheres);
}

struct SortedPairs {
  std::vector<Bond> bonds;   // topology only: i, j, image
  std::vector<double> gaps;  // surface gap / mean radius, ascending
};

SortedPairs sorted_pairs(const Packing& packing, double gap_max) {
  const double r = mean_radius(packing);
  std::vector<NeighbourPair> pairs =
      find_neighbour_pairs(packing.cell, packing.x, packing.radius, gap_max * r);
  std::stable_sort(pairs.begin(), pairs.end(), [](const NeighbourPair& a, const NeighbourPair& b) {
    return a.surface_gap < b.surface_gap;
  });
  SortedPairs out;
  out.bonds.reserve(pairs.size());
  out.gaps.reserve(pairs.size());
  for (const NeighbourPair& p : pairs) {
    Bond b;
    b.i = p.i;
    b.j = p.j;
    b.image = p.image;
    out.bonds.push_back(b);
    out.gaps.push_back(p.surface_gap / r);
  }
  return out;
}

}  // namespace

double coordination_at(const Packing& packing, double gap_ratio) {
  const SortedPairs pairs = sorted_pairs(packing, gap_ratio);
  return coordination_of(packing.x.size(), pairs.bonds, pairs.bonds.size());
}

CoordinationGap gap_for_coordination(const Packing& packing, double coordination, double gap_min,
                                     double gap_max) {
  if (!(gap_min >= 0.0) || !(gap_max > gap_min)) {
    throw std::invalid_argument("gap_for_coordination: need 0 <= gap_min < gap_max");
  }
  const SortedPairs pairs = sorted_pairs(packing, gap_max);
  const std::size_t n = packing.x.size();
  const std::size_t first = static_cast<std::size_t>(
      std::upper_bound(pairs.gaps.begin(), pairs.gaps.end(), gap_min) - pairs.gaps.begin());
  const std::size_t last = pairs.bonds.size();
  const double Z_min = coordination_of(n, pairs.bonds, first);
  const double Z_max = coordination_of(n, pairs.bonds, last);
  if (!(coordination >= Z_min && coordination <= Z_max)) {
    std::ostringstream msg;
    msg << "coordination number " << coordination << " is out of reach: gap ratios in [" << gap_min
        << ", " << gap_max << "] (of the mean radius) give Z in [" << Z_min << ", " << Z_max
        << "] for this packing";
    throw InputError(msg.str());
  }
  // Smallest count with Z >= target (Z grows with the count up to small dips when a floating
  // cluster joins; bisection then finds one crossing, which is as good).
  std::size_t lo = first, hi = last;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (coordination_of(n, pairs.bonds, mid) >= coordination)
      hi = mid;
    else
      lo = mid;
  }
  const double Z_lo = coordination_of(n, pairs.bonds, lo);
  const double Z_hi = coordination_of(n, pairs.bonds, hi);
  const std::size_t count =
      std::abs(Z_lo - coordination) <= std::abs(Z_hi - coordination) ? lo : hi;
  // The gap in the middle of the step that keeps exactly `count` pairs.
  const double below = count == 0 ? 0.0 : pairs.gaps[count - 1];
  const double above = count < last ? pairs.gaps[count] : gap_max;
  CoordinationGap out;
  out.gap_ratio = std::clamp(count < last ? 0.5 * (below + above) : gap_max, gap_min, gap_max);
  out.coordination = count == lo ? Z_lo : Z_hi;
  return out;
}

CoordinationGap cached_gap_for_coordination(Evaluator& evaluator, double coordination,
                                            double gap_min, double gap_max) {
  auto compute = [&]() {
    const CoordinationGap g =
        gap_for_coordination(evaluator.packing(), coordination, gap_min, gap_max);
    return exact(g.gap_ratio) + " " + exact(g.coordination);
  };
  RunCache* cache = evaluator.cache();
  std::string text;
  if (cache) {
    const std::string key = "dempc-coordination-gap v1 dempc=" DEM_VERSION " packing=" +
                            evaluator.packing_source().identity() + " Z=" + exact(coordination) +
                            " gap_min=" + exact(gap_min) + " gap_max=" + exact(gap_max);
    text =
        cache->get_or_compute({key, "dempc-coordination-gaps"}, compute, [](const std::string& v) {
          char* end = nullptr;
          std::strtod(v.c_str(), &end);
          return end && *end == ' ';
        });
  } else {
    text = compute();
  }
  char* end = nullptr;
  CoordinationGap g;
  g.gap_ratio = std::strtod(text.c_str(), &end);
  g.coordination = std::strtod(end, nullptr);
  return g;
}

}  // namespace dem::calibrate
