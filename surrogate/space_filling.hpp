// Space-filling designs of training points on the unit box: Sobol' sequence.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>

namespace dem::surrogate {

/// Highest dimension sobol_points() supports.
constexpr std::size_t kSobolMaxDimension = 5;

/// The first `count` points of the Sobol' sequence in [0, 1)^dimension (one point per row),
/// starting after the first `skip` points. Direction numbers of Joe and Kuo (2008, new-joe-kuo-6);
/// dimension 1 is the base-2 van der Corput sequence. Why Sobol' rather than a Latin hypercube:
/// every prefix of 2^k points is stratified in each coordinate and in pairs of them, so a design
/// can be extended without losing its balance and needs no random seed. Point 0 is the origin.
/// @throws std::invalid_argument if dimension is 0 or above kSobolMaxDimension, or if
/// skip + count exceeds 2^31.
Eigen::MatrixXd sobol_points(std::size_t count, std::size_t dimension, std::size_t skip = 0);

}  // namespace dem::surrogate
