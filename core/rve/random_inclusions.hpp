// Random sequential addition of equal spheres in a periodic cell, with a cell list and a map of
// the space already excluded, so each try costs a few operations however many spheres are placed.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/cell.hpp"

namespace dem {

/// Saturation fraction of random sequential addition of equal spheres in 3D, 0.3841 (Torquato,
/// Uche and Stillinger, Phys. Rev. E 74, 061308, 2006) [-].
constexpr double kRsaJammingFraction = 0.3841;
/// Random close packing of equal spheres, about 0.64 (Scott and Kilgour 1969): no random
/// placement of non-overlapping equal spheres gets beyond it [-].
constexpr double kRandomClosePackingFraction = 0.64;

/// Fraction that spheres of radius R kept a surface gap g R apart fill as hard spheres: each one
/// claims a ball of radius R (1 + g/2), so f_eff = f (1 + g/2)^3 [-].
double effective_fraction(double fraction, double min_gap);

/// Draws in a row that place nothing after which a random layout is refused as jammed [-]. The
/// free volume left for a centre is then about 1e-6 of the cell, so a further inclusion would take
/// millions of draws more (RSA approaches its jamming coverage as t^(-1/3)); at ~0.1 us a draw
/// this bounds the wait for an infeasible layout to about 0.2 s per inclusion still to place.
constexpr std::size_t kRsaMaxMissesInARow = 2000000;

/// What random sequential addition placed.
struct RsaResult {
  std::vector<Eigen::Vector3d> centre;  ///< [m], in the primary cell, in placement order
  std::size_t attempts = 0;             ///< points drawn [-]
  std::size_t longest_miss_run = 0;     ///< most draws in a row that placed nothing [-]
};

/// Random sequential addition: draws u uniform in [0, 1)^3 (three draws of a mt19937_64 seeded
/// with `seed`), x = h u, and keeps x if no kept centre has an image (one of the 27 around the
/// nearest) nearer than `min_distance`; stops at `count` centres, after `max_attempts` draws, or
/// after `max_misses_in_a_row` draws in a row that placed nothing (the free volume left is then
/// about 1/max_misses_in_a_row of the cell: RSA is at its jamming point).
/// The kept centres depend only on the draws, never on the acceleration structures.
/// @param progress optional; called about every 2 s once a placement has run 2 s.
RsaResult random_sequential_addition(const Cell& cell, std::size_t count, double min_distance,
                                     std::uint64_t seed, std::size_t max_attempts,
                                     std::size_t max_misses_in_a_row,
                                     const std::function<void(const std::string&)>& progress = {});

}  // namespace dem
