// Inclusion sites, phase assignment, interface and pore rules, fragment removal.
// SPDX-License-Identifier: MIT
#include "core/rve/builder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/network/topology.hpp"
#include "core/types.hpp"

namespace dem {

std::string to_string(PoreRule rule) {
  switch (rule) {
    case PoreRule::centre:
      return "centre";
    case PoreRule::contact:
      return "contact";
    case PoreRule::segment:
      return "segment";
    case PoreRule::fibre:
      return "fibre";
  }
  return "unknown";
}

PoreRule pore_rule_from_string(const std::string& name, const std::string& field) {
  std::string allowed;
  for (PoreRule rule : kAllPoreRules) {
    if (name == to_string(rule)) return rule;
    allowed += (allowed.empty() ? "\"" : ", \"") + to_string(rule) + "\"";
  }
  throw InputError(field + ": unknown pore rule \"" + name + "\" (allowed: " + allowed + ")");
}

namespace {

// Per sphere: 0 matrix, 1 inclusion; by the larger part of its volume, or by its centre.
std::vector<int> sphere_phases(const Packing& packing, const Inclusions& inclusions,
                               bool by_volume) {
  std::vector<int> phase(packing.x.size(), 0);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(phase.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    if (by_volume) {
      const double inside =
          sphere_fraction_inside(packing.cell, inclusions, packing.x[p], packing.radius[p]);
      phase[p] = inside > 0.5 ? 1 : 0;
    } else if (inside_inclusion(packing.cell, inclusions, packing.x[p])) {
      phase[p] = 1;
    }
  }
  return phase;
}

// What a pore leaves of a bond: `area` scales k_n A and k_s A, `inertia` k_n I and k_s J.
struct KeptFraction {
  double area = 1.0;
  double inertia = 1.0;
};

// What `rule` keeps of the bond from sphere i (centre xi, radius ri, phase pi) along the branch l
// to sphere j (radius rj, phase pj).
KeptFraction kept_fraction(PoreRule rule, const Packing& packing, const Inclusions& inclusions,
                           const BondMaterial& matrix, const Eigen::Vector3d& xi,
                           const Eigen::Vector3d& l, double ri, double rj, int pi, int pj) {
  KeptFraction kept;
  switch (rule) {
    case PoreRule::centre:
      kept.area = (pi == 0 && pj == 0) ? 1.0 : 0.0;
      kept.inertia = kept.area;
      break;
    case PoreRule::contact: {
      const double length = l.norm();
      const Eigen::Vector3d contact = xi + contact_levers(length, ri, rj).i / length * l;
      kept.area = inside_inclusion(packing.cell, inclusions, contact) ? 0.0 : 1.0;
      kept.inertia = kept.area;
      break;
    }
    case PoreRule::segment:
      kept.area = 1.0 - segment_fraction_inside(packing.cell, inclusions, xi, l);
      kept.inertia = kept.area;
      break;
    case PoreRule::fibre: {
      const double r_b = matrix.radius_factor * std::min(ri, rj);
      const std::vector<double> s = fibre_fractions_inside(packing.cell, inclusions, xi, l, r_b);
      const std::vector<DiskPoint>& q = bond_disk_quadrature();
      if (std::all_of(s.begin(), s.end(), [](double v) { return v == 0.0; })) break;
      kept.area = kept.inertia = 0.0;
      for (std::size_t k = 0; k < q.size(); ++k) {
        const double fibre_kept = 1.0 - s[k];
        kept.area += q[k].w * fibre_kept;
        // sum w rho^2 = 1/2 for the whole disk
        kept.inertia += 2.0 * q[k].w * fibre_kept * (q[k].u * q[k].u + q[k].v * q[k].v);
      }
      break;
    }
  }
  return kept;
}

// The matrix bond of radii ri, rj with what the pores leave of it.
Bond kept_bond(const KeptFraction& kept, double ri, double rj, const BondMaterial& matrix) {
  Bond b = flat_joint_bond(ri, matrix, rj, matrix);
  if (kept.area < 1.0 || kept.inertia < 1.0) {
    b.normal *= kept.area;
    b.shear *= kept.area;
    b.bending *= kept.inertia;
    b.twisting *= kept.inertia;
  }
  return b;
}

// A bond between the phases pi and pj (or any bond under `split`) per `rule`.
Bond interface_bond(InterfaceRule rule, const Packing& packing, const Inclusions& inclusions,
                    const std::vector<BondMaterial>& materials, const Eigen::Vector3d& xi,
                    const Eigen::Vector3d& l, double ri, double rj, int pi, int pj) {
  const BondMaterial& matrix = materials[0];
  const BondMaterial& inclusion = materials[1];
  switch (rule) {
    case InterfaceRule::matrix:
      return flat_joint_bond(ri, matrix, rj, matrix);
    case InterfaceRule::majority:
    case InterfaceRule::series:
      return flat_joint_bond(ri, materials[pi], rj, materials[pj]);
    case InterfaceRule::split: {
      const double s = segment_fraction_inside(packing.cell, inclusions, xi, l);
      const double length = ri + rj;
      const double k_n = 1.0 / (length * ((1.0 - s) / matrix.E_star + s / inclusion.E_star));
      const double k_s = 1.0 / (length * ((1.0 - s) * matrix.K_star / matrix.E_star +
                                          s * inclusion.K_star / inclusion.E_star));
      const double lambda = std::min(matrix.radius_factor, inclusion.radius_factor);
      return bond_from_moduli(k_n, k_s, lambda * std::min(ri, rj));
    }
  }
  return Bond{};
}

// Removes the clusters the pores cut loose (counted as fragments) and their bonds; spheres of the
// base packing that never had a bond are rattlers and stay.
void remove_fragments(const Packing& packing, const std::vector<char>& had_bond,
                      std::vector<Bond>& bonds, RveNetwork& rve) {
  const std::size_t n = packing.x.size();
  const NetworkTopology topo = analyse_topology(n, bonds);
  if (topo.spanning_components == 0) {
    std::ostringstream msg;
    msg << "pores of fraction " << rve.spec.fraction
        << " leave no bonded network spanning the cell (the pores percolate)";
    throw InputError(msg.str());
  }
  std::vector<char> bonded(n, 0);
  for (const Bond& b : bonds) bonded[b.i] = bonded[b.j] = 1;
  std::size_t isolated_outside = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (!had_bond[p] || topo.component[p] >= 0) continue;
    rve.removed[p] = 1;
    const double r = packing.radius[p];
    rve.removed_sphere_volume += 4.0 / 3.0 * kPi * r * r * r;
    if (rve.phase[p] == 1 && !bonded[p]) {
      ++rve.pore_spheres;
    } else {
      ++rve.fragment_spheres;
      if (!bonded[p]) ++isolated_outside;
    }
  }
  // Floating clusters with bonds, plus matrix spheres left with no bond at all.
  rve.fragment_clusters = topo.floating_clusters + isolated_outside;
  bonds.erase(std::remove_if(bonds.begin(), bonds.end(),
                             [&](const Bond& b) { return rve.removed[b.i] != 0; }),
              bonds.end());
}

BondClass bond_class(int pi, int pj) {
  return pi != pj ? BondClass::interface : (pi == 0 ? BondClass::matrix : BondClass::inclusion);
}

}  // namespace

RveNetwork build_rve_network(const Packing& packing, const std::vector<Bond>& base_bonds,
                             const Inclusions& inclusions, const InclusionSpec& spec,
                             const std::vector<BondMaterial>& materials, const RveRules& rules) {
  const bool pores = spec.kind == InclusionKind::pore;
  if (materials.empty() || (!pores && materials.size() < 2)) {
    throw InputError(pores ? "a porous RVE needs the matrix material"
                           : "a two-phase RVE needs a matrix and an inclusion material");
  }
  const std::size_t n = packing.x.size();
  RveNetwork rve;
  rve.inclusions = inclusions;
  rve.spec = spec;
  rve.base_bonds = base_bonds.size();
  rve.phase =
      sphere_phases(packing, inclusions, !pores && rules.interface == InterfaceRule::majority);
  rve.removed.assign(n, 0);
  std::vector<char> had_bond(n, 0);
  for (const Bond& b : base_bonds) had_bond[b.i] = had_bond[b.j] = 1;

  const BondMaterial& matrix = materials[0];
  // Every bond on its own (in parallel), then the kept ones in base order.
  std::vector<Bond> installed(base_bonds.size());
  std::vector<char> is_kept(base_bonds.size(), 1);
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(base_bonds.size());
#pragma omp parallel for schedule(dynamic, 1024)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const Bond& base = base_bonds[k];
    const double ri = packing.radius[base.i], rj = packing.radius[base.j];
    const Eigen::Vector3d& xi = packing.x[base.i];
    const Eigen::Vector3d l = packing.cell.branch(xi, packing.x[base.j], base.image);
    const int pi = rve.phase[base.i], pj = rve.phase[base.j];
    Bond b;
    if (pores) {
      const KeptFraction kept =
          kept_fraction(rules.pore, packing, inclusions, matrix, xi, l, ri, rj, pi, pj);
      if (kept.area < 1e-9) {
        is_kept[k] = 0;
        continue;
      }
      b = kept_bond(kept, ri, rj, matrix);
    } else if (pi == pj && rules.interface != InterfaceRule::split) {
      b = flat_joint_bond(ri, materials[pi], rj, materials[pi]);
    } else {
      b = interface_bond(rules.interface, packing, inclusions, materials, xi, l, ri, rj, pi, pj);
    }
    b.i = base.i;
    b.j = base.j;
    b.image = base.image;
    installed[k] = b;
  }
  std::vector<Bond> bonds;
  bonds.reserve(base_bonds.size());
  for (std::size_t k = 0; k < installed.size(); ++k)
    if (is_kept[k]) bonds.push_back(installed[k]);

  if (pores) remove_fragments(packing, had_bond, bonds, rve);
  rve.removed_bonds = base_bonds.size() - bonds.size();
  rve.bond_class.reserve(bonds.size());
  for (const Bond& b : bonds) rve.bond_class.push_back(bond_class(rve.phase[b.i], rve.phase[b.j]));
  rve.bonds = std::move(bonds);
  return rve;
}

}  // namespace dem
