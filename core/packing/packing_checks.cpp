// Plausibility checks of a loaded packing; the overlap check reuses the neighbour search.
// SPDX-License-Identifier: MIT
#include "core/packing/packing_checks.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/error.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

// Shortest text that reads back as `value`, for messages.
std::string number(double value) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

bool agrees(double stated, double actual) {
  return std::abs(stated - actual) <= kSpecTolerance * std::abs(actual);
}

}  // namespace

void check_loaded_packing(const Packing& packing, const std::string& source) {
  auto fail = [&](const std::string& what) {
    throw InputError("packing file " + source + ": " + what);
  };
  const std::size_t n = packing.x.size();
  if (n == 0) fail("spheres.x is empty; a packing needs at least 1 sphere");
  if (packing.spec.particles != n) {
    fail("spec.particles is " + std::to_string(packing.spec.particles) + " but the file holds " +
         std::to_string(n) + " spheres; they must be equal");
  }

  const Cell& cell = packing.cell;
  const double width =
      std::min({cell.width(0), cell.width(1), cell.width(2)});  // smallest cell width [m]
  double r_min = packing.radius[0], r_max = packing.radius[0], sum = 0.0, solid = 0.0;
  std::size_t p_min = 0, p_max = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const Eigen::Vector3d s = cell.fractional(packing.x[p]);
    for (int d = 0; d < 3; ++d) {
      if (!(s[d] >= -kCoordinateBand && s[d] <= 1.0 + kCoordinateBand)) {
        fail("spheres.x[" + std::to_string(p) + "] lies " + number(s[d]) +
             " cell widths along edge " + std::to_string(d) +
             "; centres must lie within one cell width of the cell (fractional coordinate in "
             "[-1, 2])");
      }
    }
    const double r = packing.radius[p];
    if (r > width) {
      fail("spheres.radius[" + std::to_string(p) + "] = " + number(r) +
           " m exceeds the smallest cell width " + number(width) + " m; it must be <= that");
    }
    if (r < r_min) r_min = r, p_min = p;
    if (r > r_max) r_max = r, p_max = p;
    sum += r;
    solid += 4.0 / 3.0 * kPi * r * r * r;
  }
  if (r_max > kMaxLoadedRadiusRatio * r_min) {
    fail("spheres.radius[" + std::to_string(p_max) + "] / spheres.radius[" + std::to_string(p_min) +
         "] = " + number(r_max / r_min) +
         "; the largest and smallest radius must differ by a factor <= 100");
  }
  const double mean = sum / static_cast<double>(n), fraction = solid / cell.volume();
  const PackingSpec& spec = packing.spec;
  if (!agrees(spec.mean_radius, mean)) {
    fail("spec.mean_radius = " + number(spec.mean_radius) +
         " m disagrees with the mean of spheres.radius, " + number(mean) +
         " m; they must agree to a relative 1e-6");
  }
  if (!agrees(spec.packing_fraction, fraction)) {
    fail("spec.packing_fraction = " + number(spec.packing_fraction) +
         " disagrees with the spheres' solid fraction, " + number(fraction) +
         "; they must agree to a relative 1e-6");
  }
  if (!(spec.radius_ratio >= (r_max / r_min) * (1.0 - kSpecTolerance))) {
    fail("spec.radius_ratio = " + number(spec.radius_ratio) +
         " is below the data's r_max / r_min " + number(r_max / r_min) + "; it must be >= that");
  }

  // Any pair overlapping by more than the tolerance overlaps by more than kMaxLoadedOverlap r_min,
  // so a search for gaps <= -that finds every offender (and usually nothing at all).
  const std::vector<NeighbourPair> close =
      find_neighbour_pairs(cell, packing.x, packing.radius, -kMaxLoadedOverlap * r_min);
  const NeighbourPair* worst = nullptr;
  double worst_ratio = kMaxLoadedOverlap;
  for (const NeighbourPair& pair : close) {
    const double smaller = std::min(packing.radius[pair.i], packing.radius[pair.j]);
    const double ratio = -pair.surface_gap / smaller;
    if (ratio > worst_ratio) worst_ratio = ratio, worst = &pair;
  }
  if (worst != nullptr) {
    const std::string spheres = "spheres " + std::to_string(worst->i) + " and " +
                                std::to_string(worst->j) +
                                (worst->image.isZero() ? "" : " (periodic image)");
    const double distance =
        worst->surface_gap + packing.radius[worst->i] + packing.radius[worst->j];  // |l| [m]
    if (distance <= 1e-12 * r_min) {
      fail(spheres + " have coincident centres (spheres.x[" + std::to_string(worst->i) +
           "] and spheres.x[" + std::to_string(worst->j) + "])");
    }
    fail(spheres + " overlap by " + number(worst_ratio) +
         " of the smaller radius, the largest overlap in the file; overlaps must be <= 0.1 of it");
  }
}

}  // namespace dem
