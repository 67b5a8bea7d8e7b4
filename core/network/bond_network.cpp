// Bond installation from neighbour pairs and the flat-joint stiffness law.
// SPDX-License-Identifier: MIT
#include "core/network/bond_network.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "core/network/bond_stiffness.hpp"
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

double bond_search_gap(const Packing& packing, const BondingOptions& options) {
  if (!(options.gap_ratio >= 0.0) || !std::isfinite(options.gap_ratio)) {
    std::ostringstream msg;
    msg << options.gap_ratio_name << " must be a finite ratio >= 0 (of the mean radius), got "
        << options.gap_ratio;
    throw InputError(msg.str());
  }
  validate(options.law, "law");
  const double max_gap = options.gap_ratio * mean_radius(packing);
  if (packing.radius.empty()) return max_gap;
  const auto [r_small, r_large] = std::minmax_element(packing.radius.begin(), packing.radius.end());
  return search_gap(options.law, *r_small, *r_large, max_gap);
}

std::vector<Bond> build_bonds(const Packing& packing, const std::vector<int>& phase,
                              const std::vector<BondMaterial>& materials,
                              const BondingOptions& options) {
  const double search = bond_search_gap(packing, options);
  return build_bonds(packing, phase, materials, options,
                     find_neighbour_pairs(packing.cell, packing.x, packing.radius, search));
}

BondGaps bond_gaps(const Packing& packing, const BondingOptions& options) {
  BondGaps gaps;
  gaps.search = bond_search_gap(packing, options);
  gaps.max_gap = options.gap_ratio * mean_radius(packing);
  return gaps;
}

std::vector<Bond> build_bonds_of_part(const Packing& part, const std::vector<int>& phase,
                                      const std::vector<BondMaterial>& materials,
                                      const BondingOptions& options, const BondGaps& gaps,
                                      const std::vector<NeighbourPair>& pairs) {
  const bool is_flat_joint = options.law.name == ContactLawName::flat_joint;
  // One bond per pair the law installs, in pair order, then the stiffness law on each.
  std::vector<Bond> bonds;
  bonds.reserve(pairs.size());
  for (const NeighbourPair& pair : pairs) {
    if (!(pair.surface_gap <= gaps.search)) continue;  // the test find_neighbour_pairs applies
    Bond b;
    b.i = pair.i;
    b.j = pair.j;
    b.image = pair.image;
    if (is_flat_joint ||
        is_bonded(options.law, part.radius[b.i], part.radius[b.j],
                  part.cell.branch(part.x[b.i], part.x[b.j], b.image).norm(), gaps.max_gap)) {
      bonds.push_back(b);
    }
  }
  const std::vector<double> lengths =
      is_flat_joint ? std::vector<double>{} : bond_lengths(part, bonds);
  restiffen_bonds(part.radius, phase, materials, options.interface_rule, options.law, lengths,
                  bonds);
  return bonds;
}

InputError no_bonds_error(const BondingOptions& options, double max_gap) {
  std::ostringstream msg;
  if (options.law.name == ContactLawName::flat_joint) {
    msg << options.gap_ratio_name << " = " << options.gap_ratio
        << " bonds nothing: no two spheres are within " << max_gap
        << " m of each other; raise the gap ratio or densify the packing";
  } else {
    msg << "law " << key_text(options.law)
        << " bonds nothing: no pair meets its installation rule (interactionDetectionFactor, "
           "or rmin/rmax); widen it or densify the packing";
  }
  return InputError(msg.str());
}

std::vector<Bond> build_bonds(const Packing& packing, const std::vector<int>& phase,
                              const std::vector<BondMaterial>& materials,
                              const BondingOptions& options,
                              const std::vector<NeighbourPair>& wider_pairs) {
  const BondGaps gaps = bond_gaps(packing, options);
  std::vector<Bond> bonds =
      build_bonds_of_part(packing, phase, materials, options, gaps, wider_pairs);
  if (bonds.empty()) throw no_bonds_error(options, gaps.max_gap);
  return bonds;
}

}  // namespace dem
