// One elastic homogenization run.
// SPDX-License-Identifier: MIT
#include "core/statics/homogenization.hpp"

#include "core/statics/static_network.hpp"

namespace dem {
Homogenization homogenize(const Sample& sample, const StaticSolverOptions& solver) {
  return StaticNetwork(sample).homogenize(solver);
}

Homogenization homogenize(const Sample& sample, const std::vector<Bond>& bonds,
                          const StaticSolverOptions& solver) {
  return StaticNetwork(sample, bonds).homogenize(solver);
}

void derive_properties(Homogenization& h) {
  const Matrix6d& C = h.solution.C;
  if (h.solution.cases == 6) {
    h.tests = lab_tests(C);
    h.isotropic = lab_average(h.tests);
    h.voigt = voigt_average(C);
    h.reuss = reuss_average(C);
    h.hill = hill_average(C);
    h.cubic = cubic_tensor(h.isotropic);
    h.orthotropic = orthotropic_tensor(h.tests);
    h.zener = zener_ratio(C);
    h.anisotropy_index = universal_anisotropy(C);
    h.isotropy_distance = isotropy_distance(C);
  } else {
    h.tests = uniaxial_tests(C.topLeftCorner<3, 3>());
    h.isotropic = lab_average(h.tests);
  }
}

}  // namespace dem
