// Dense, overlap-free polydisperse sphere packings in a periodic cube, and their statistics.
// SPDX-License-Identifier: MIT
#pragma once
#include <functional>
#include <string>

#include "core/packing/packing.hpp"

namespace dem {

/// Largest overlap r_i + r_j - |l| that generate_packing() leaves, relative to the mean radius [-].
/// This is the guaranteed bound; in fact the generator relaxes radii inflated by this amount, so
/// the spheres it returns do not overlap at all (max overlap 0 up to rounding).
constexpr double kPackingOverlapTolerance = 1.0e-3;

/// Largest packing fraction generate_packing() accepts [-]. Whether it can be reached depends on
/// the radius distribution; see generate_packing().
constexpr double kMaxPackingFraction = 0.66;

/// Receives one human-readable progress line (no trailing newline), e.g. to print on stderr.
using ProgressFn = std::function<void(const std::string&)>;

/// Generates a dense random packing of spec.particles spheres in a periodic cube.
///
/// Radii: the N midpoint quantiles r_k = r_min + (k + 1/2)/N (r_max - r_min) of the uniform
/// distribution on [r_min, r_max], r_min = 2 mean_radius / (1 + radius_ratio),
/// r_max = radius_ratio r_min, dealt to random positions; their mean is mean_radius up to rounding.
/// Cell: a cube of edge a = cbrt(sum(4/3 pi r^3) / packing_fraction), so the solid fraction is
/// packing_fraction up to rounding (relative 1e-15).
/// Method: uniformly random centres at the final density, then FIRE minimisation (Bitzek et al.,
/// PRL 97, 170201, 2006) of the harmonic overlap energy E = 1/2 sum_pairs max(0, overlap)^2 on a
/// Verlet list with a skin of 0.3 mean radii (rebuilt when a sphere has moved half the skin), for
/// radii inflated by t = kPackingOverlapTolerance * mean_radius, until their largest overlap is
/// below 2 t. The result is a random packing just below its jamming point with no overlaps
/// (max overlap <= 0, guaranteed <= t). At the defaults (0.62, radius_ratio 1.66) about 380 FIRE
/// iterations; about 9.7 neighbours per sphere have a surface gap <= 0.4 mean_radius.
/// Output: positions wrapped into [0, a)^3, spheres sorted in Morton (Z) order of bins about one
/// mean diameter wide, spec stored in the result. The output depends only on spec: it is bitwise
/// identical for any OpenMP thread count (fixed-seed std::mt19937_64 with its own uniform mapping,
/// per-sphere force gathers, reductions in a fixed block order).
/// Cost (defaults, CPU time of one thread on a shared 2-core machine): about 1.0 s for 20000
/// spheres and 13 s for 200000, a little more than linear in N as the Verlet list leaves the cache.
/// Systems of fewer than 1000 spheres, whose jamming point scatters, restart from new random
/// centres (further along the same random stream) when they jam, up to ten times.
/// @param progress optional; called about once a second during a long relaxation and at the end.
/// @throws InputError if particles is not in [1, 4294967295], mean_radius is not a finite value
///         > 0 m, radius_ratio is not in [1, 10] or packing_fraction is not in (0, 0.66].
/// @throws NumericalError if the relaxation jams: for fewer than 1000 spheres, naming particles as
///         too few for the fraction; otherwise packing_fraction above the random-quench jamming
///         point of the radius distribution (0.64 to 0.645 for radius_ratio 1.66, higher for wider
///         distributions; one sphere cannot exceed pi/6). Near that point the run slows down
///         (0.64 takes about 30 times longer than 0.62).
Packing generate_packing(const PackingSpec& spec, const ProgressFn& progress = {});

/// Bytes per sphere that generate_packing() and saving its result need at most (positions,
/// radii, FIRE state, Verlet list and its per-block copies, the sort and the JSON text), rounded
/// up from a peak resident size of 0.43 kB per sphere measured for `dempc pack` of 200000.
constexpr double kPackingBytesPerSphere = 1000.0;

/// Memory generate_packing() of `particles` spheres may take, with its result saved [bytes]:
/// kPackingBytesPerSphere * N plus 64 MB for the program itself.
double packing_memory_estimate(std::size_t particles);

/// Geometric summary of a packing.
struct PackingStats {
  double packing_fraction = 0.0;  ///< sum(4/3 pi r^3) / cell volume [-]
  double max_overlap = 0.0;       ///< max over pairs of r_i + r_j - |l|, or 0 if none overlap [m]
  double mean_overlap = 0.0;      ///< mean of r_i + r_j - |l| over overlapping pairs, or 0 [m]
  double r_min = 0.0;             ///< smallest radius [m]
  double r_max = 0.0;             ///< largest radius [m]
};

/// Packing fraction, overlaps (all periodic images, via find_neighbour_pairs) and radius range of
/// a packing. An empty packing gives all zeros.
PackingStats packing_stats(const Packing& packing);

}  // namespace dem
