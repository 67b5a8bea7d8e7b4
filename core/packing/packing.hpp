// Sphere packings in a periodic cell: the specification, the data, generation and file I/O.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cell.hpp"

namespace dem {

/// What a generated packing is made from. Radii are uniform in [r_min, r_max] with
/// r_max / r_min = radius_ratio and (r_min + r_max)/2 = mean_radius.
struct PackingSpec {
  std::size_t particles = 20000;   ///< number of spheres N [-]
  double mean_radius = 1.0e-4;     ///< mean of the radius distribution [m]
  double radius_ratio = 1.66;      ///< r_max / r_min [-], >= 1
  double packing_fraction = 0.62;  ///< solid volume / cell volume [-]
  std::uint64_t seed = 1;          ///< random seed; equal specs give identical packings
};

/// A packing: a periodic cell and its spheres. Sphere p has centre x[p] [m] and radius[p] [m].
struct Packing {
  Cell cell = Cell::cube(1.0);
  std::vector<Eigen::Vector3d> x;
  std::vector<double> radius;
  PackingSpec spec;  ///< how it was made (informative for loaded packings)
};

}  // namespace dem
