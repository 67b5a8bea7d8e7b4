// Plausibility checks of a packing read from a file: positions, radii, spec and overlaps.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "core/packing/packing.hpp"

namespace dem {

/// Sphere centres may lie this many cell widths outside the primary cell [-]: every fractional
/// coordinate s = h^-1 x must be in [-kCoordinateBand, 1 + kCoordinateBand].
constexpr double kCoordinateBand = 1.0;

/// Largest r_max / r_min of a loaded packing [-] (ten times the generator's largest ratio).
constexpr double kMaxLoadedRadiusRatio = 100.0;

/// Largest overlap r_i + r_j - |l| of a loaded packing, relative to the smaller radius [-].
constexpr double kMaxLoadedOverlap = 0.1;

/// Relative tolerance of the spec's mean_radius and packing_fraction against the data [-].
constexpr double kSpecTolerance = 1e-6;

/// Checks a packing as read from `source` (a file name, for messages) and throws InputError
/// naming the source, the field, the sphere index and the allowed range at the first failure:
/// - at least 1 sphere, and spec.particles equal to the number of spheres;
/// - every fractional centre coordinate within kCoordinateBand cell widths of the cell;
/// - every radius <= the smallest cell width, and r_max / r_min <= kMaxLoadedRadiusRatio;
/// - spec.mean_radius and spec.packing_fraction (sum 4/3 pi r^3 / V) equal to the data's within
///   relative kSpecTolerance, spec.radius_ratio >= r_max / r_min (to the same tolerance);
/// - no pair (any periodic image) overlapping by more than kMaxLoadedOverlap * min(r_i, r_j);
///   the message names the pair with the largest overlap, and coincident centres as such.
/// Positions and radii must already be finite and radii > 0 (the readers check that).
/// Cost: one neighbour search at a negative gap, linear in N.
void check_loaded_packing(const Packing& packing, const std::string& source);

}  // namespace dem
