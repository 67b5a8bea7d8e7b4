// Bond installation from neighbour pairs and the flat-joint stiffness law.
// SPDX-License-Identifier: MIT
#include "core/network/bond_network.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/types.hpp"

namespace dem {

Bond bond_from_moduli(double normal_per_area, double shear_per_area, double interface_radius) {
  const double area = kPi * interface_radius * interface_radius;
  const double inertia = 0.25 * area * interface_radius * interface_radius;
  Bond b;
  b.normal = normal_per_area * area;
  b.shear = shear_per_area * area;
  b.bending = normal_per_area * inertia;
  b.twisting = shear_per_area * 2.0 * inertia;
  return b;
}

Bond flat_joint_bond(double r1, const BondMaterial& m1, double r2, const BondMaterial& m2) {
  const double k_n = 1.0 / (r1 / m1.E_star + r2 / m2.E_star);
  const double k_s = 1.0 / (r1 * m1.K_star / m1.E_star + r2 * m2.K_star / m2.E_star);
  const double lambda = std::min(m1.radius_factor, m2.radius_factor);
  return bond_from_moduli(k_n, k_s, lambda * std::min(r1, r2));
}

double mean_radius(const Packing& packing) {
  if (packing.radius.empty()) return 0.0;
  return std::accumulate(packing.radius.begin(), packing.radius.end(), 0.0) /
         static_cast<double>(packing.radius.size());
}

std::vector<Bond> build_bonds(const Packing& packing, const std::vector<int>& phase,
                              const std::vector<BondMaterial>& materials,
                              const BondingOptions& options) {
  if (!(options.gap_ratio >= 0.0) || !std::isfinite(options.gap_ratio)) {
    std::ostringstream msg;
    msg << options.gap_ratio_name << " must be a finite ratio >= 0 (of the mean radius), got "
        << options.gap_ratio;
    throw InputError(msg.str());
  }
  if (phase.size() != packing.x.size()) {
    throw std::invalid_argument("build_bonds: one phase per sphere is required");
  }
  for (std::size_t p = 0; p < phase.size(); ++p) {
    if (phase[p] < 0 || static_cast<std::size_t>(phase[p]) >= materials.size()) {
      throw InputError(
          "phase " + std::to_string(phase[p]) + " of sphere " + std::to_string(p) +
          " has no bond material (materials defined: " + std::to_string(materials.size()) + ")");
    }
  }
  if (needs_geometry(options.interface_rule) &&
      std::any_of(phase.begin(), phase.end(), [](int k) { return k != 0; })) {
    throw InputError(
        "bonding.interface_rule \"" + to_string(options.interface_rule) +
        "\" needs the inclusion geometry: give the scene \"inclusions\" (an RVE) or use "
        "\"matrix\" or \"series\"");
  }
  const double max_gap = options.gap_ratio * mean_radius(packing);
  const std::vector<NeighbourPair> pairs =
      find_neighbour_pairs(packing.cell, packing.x, packing.radius, max_gap);
  // One bond per pair, in pair order; each is independent of the others.
  std::vector<Bond> bonds(pairs.size());
  const bool as_matrix = options.interface_rule == InterfaceRule::matrix;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(pairs.size());
#pragma omp parallel for schedule(static) if (count > 16384)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const NeighbourPair& pair = pairs[k];
    const int pi = phase[pair.i], pj = phase[pair.j];
    const double ri = packing.radius[pair.i], rj = packing.radius[pair.j];
    const BondMaterial& mi = materials[as_matrix ? std::min(pi, pj) : pi];
    const BondMaterial& mj = materials[as_matrix ? std::min(pi, pj) : pj];
    Bond& b = bonds[k];
    b = flat_joint_bond(ri, mi, rj, mj);
    b.i = pair.i;
    b.j = pair.j;
    b.image = pair.image;
  }
  if (bonds.empty()) {
    std::ostringstream msg;
    msg << options.gap_ratio_name << " = " << options.gap_ratio
        << " bonds nothing: no two spheres are within " << max_gap
        << " m of each other; raise the gap ratio or densify the packing";
    throw InputError(msg.str());
  }
  return bonds;
}

}  // namespace dem
