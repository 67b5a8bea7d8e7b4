// One elastic homogenization run.
// SPDX-License-Identifier: MIT
#include "core/statics/homogenization.hpp"

#include <chrono>

#include "core/statics/bond_operator.hpp"
#include "core/timing.hpp"

namespace dem {
Homogenization homogenize(const Sample& sample, const StaticSolverOptions& solver) {
  for (std::size_t k = 0; k < sample.materials.size(); ++k) {
    const std::string name =
        k < sample.phase_names.size() ? sample.phase_names[k] : "phase " + std::to_string(k);
    validate(sample.materials[k], "materials." + name);
  }
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Bond> bonds =
      build_bonds(sample.packing, sample.phase, sample.materials, sample.bonding);
  const double seconds_bonding = seconds_since(start);
  Homogenization h = homogenize(sample, bonds, solver);
  h.seconds_bonding += seconds_bonding;
  return h;
}

Homogenization homogenize(const Sample& sample, const std::vector<Bond>& bonds,
                          const StaticSolverOptions& solver) {
  Homogenization h;
  auto start = std::chrono::steady_clock::now();
  h.topology = analyse_topology(sample.packing.x.size(), bonds);
  h.bonds = bonds.size();
  h.seconds_bonding = seconds_since(start);

  start = std::chrono::steady_clock::now();
  const BondOperator op(sample.packing.cell, sample.packing.x, sample.packing.radius, bonds,
                        h.topology);
  h.loaded_bonds = op.bond_count();
  h.coordination = 2.0 * static_cast<double>(op.bond_count()) / op.sphere_count();
  h.seconds_setup = seconds_since(start);

  start = std::chrono::steady_clock::now();
  h.solution = solve_static(op, solver);
  h.seconds_solve = seconds_since(start);

  derive_properties(h);
  return h;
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
