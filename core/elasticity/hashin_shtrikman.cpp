// Hashin-Shtrikman bounds and relative deviations.
// SPDX-License-Identifier: MIT
#include "core/elasticity/hashin_shtrikman.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dem {

IsotropicModuli isotropic_moduli(double E, double nu) {
  return from_bulk_shear(E / (3.0 * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu)));
}

IsotropicModuli hashin_shtrikman(const IsotropicModuli& reference, const IsotropicModuli& other,
                                 double f) {
  if (!(f >= 0.0 && f <= 1.0)) {
    throw std::invalid_argument("hashin_shtrikman: fraction must be in [0, 1]");
  }
  const double Kr = reference.K, Gr = reference.G, Ko = other.K, Go = other.G;
  if (Kr < 0.0 || Gr < 0.0 || Ko < 0.0 || Go < 0.0) {
    throw std::invalid_argument("hashin_shtrikman: moduli must be >= 0");
  }
  const double fr = 1.0 - f;
  const double aK = Ko - Kr, bK = 3.0 * Kr + 4.0 * Gr;
  const double denK = bK + 3.0 * fr * aK;
  const double K = denK != 0.0 ? Kr + f * aK * bK / denK : (f == 1.0 ? Ko : Kr);
  const double aG = Go - Gr, bG = 5.0 * Gr * (3.0 * Kr + 4.0 * Gr);
  const double denG = bG + 6.0 * (Kr + 2.0 * Gr) * fr * aG;
  const double G = denG != 0.0 ? Gr + f * aG * bG / denG : (f == 1.0 ? Go : Gr);
  if (!(3.0 * K + G > 0.0)) return IsotropicModuli{};
  return from_bulk_shear(K, G);
}

HashinShtrikmanBounds hashin_shtrikman_bounds(const IsotropicModuli& matrix,
                                              const IsotropicModuli& inclusion, double f) {
  HashinShtrikmanBounds b;
  const IsotropicModuli from_matrix = hashin_shtrikman(matrix, inclusion, f);
  const IsotropicModuli from_inclusion = hashin_shtrikman(inclusion, matrix, 1.0 - f);
  const bool matrix_softer = matrix.G <= inclusion.G;
  b.lower = matrix_softer ? from_matrix : from_inclusion;
  b.upper = matrix_softer ? from_inclusion : from_matrix;
  return b;
}

double relative_deviation(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

DeviationSummary summarise(const std::vector<double>& deviations) {
  DeviationSummary s;
  if (deviations.empty()) return s;
  s.count = deviations.size();
  s.min = *std::min_element(deviations.begin(), deviations.end());
  s.max = *std::max_element(deviations.begin(), deviations.end());
  double sum = 0.0;
  for (double d : deviations) sum += d;
  s.mean = sum / static_cast<double>(deviations.size());
  return s;
}

}  // namespace dem
