// Hashin-Shtrikman bounds of a two-phase isotropic material (paper Table 4) and the relative
// deviations of paper Eq. 5-6.
// SPDX-License-Identifier: MIT
#pragma once
#include <vector>

#include "core/elasticity/elastic_tensor.hpp"

namespace dem {

/// The two bounds at one fraction; each has K, G [Pa] and the derived E [Pa] and nu [-].
struct HashinShtrikmanBounds {
  IsotropicModuli lower;  ///< HS-: the softer phase as reference (all zero when it is a void)
  IsotropicModuli upper;  ///< HS+: the stiffer phase as reference
};

/// The HS estimate with phase `reference` as the comparison medium and `other` at fraction f:
///   K = K_r + f / (1/(K_o - K_r) + 3 (1 - f) / (3 K_r + 4 G_r)),
///   G = G_r + f / (1/(G_o - G_r) + 6 (K_r + 2 G_r)(1 - f) / (5 G_r (3 K_r + 4 G_r))),
/// (Table 4 with r = matrix for HS-, r = inclusion and f -> 1 - f for HS+), evaluated in the
/// division-free form K = K_r + f a b / (b + 3 (1 - f) a), a = K_o - K_r, b = 3 K_r + 4 G_r, so a
/// void reference (K_r = G_r = 0) gives 0 and equal phases give the phase. E = 9KG/(3K + G),
/// nu = (3K - 2G)/(2(3K + G)); for K = G = 0 both are reported as 0.
/// @throws std::invalid_argument if f is not in [0, 1] or a modulus is negative.
IsotropicModuli hashin_shtrikman(const IsotropicModuli& reference, const IsotropicModuli& other,
                                 double f);

/// Both bounds for a matrix with inclusions (or pores: K = G = 0) at inclusion fraction f [-].
/// HS- uses the softer phase (by shear modulus) as reference, HS+ the stiffer one: for stiff
/// inclusions HS- is Table 4's lower bound with the matrix as reference; for pores the roles swap
/// and HS+ (the reference bound of the paper) has the matrix as reference.
HashinShtrikmanBounds hashin_shtrikman_bounds(const IsotropicModuli& matrix,
                                              const IsotropicModuli& inclusion, double f);

/// Moduli of an isotropic phase from E [Pa] and nu [-] (K and G completed).
IsotropicModuli isotropic_moduli(double E, double nu);

/// Paper Eq. 5-6: |x - reference| / |reference| [-].
double relative_deviation(double value, double reference);

/// Minimum, maximum and mean of a set of deviations [-] (Tables 5-6); all 0 for an empty set.
struct DeviationSummary {
  double min = 0.0, max = 0.0, mean = 0.0;
  std::size_t count = 0;
};
DeviationSummary summarise(const std::vector<double>& deviations);

}  // namespace dem
