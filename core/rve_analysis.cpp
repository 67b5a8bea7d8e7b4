// One RVE from end to end.
// SPDX-License-Identifier: MIT
#include "core/rve_analysis.hpp"

#include <chrono>

namespace dem {

IsotropicModuli measured_phase_moduli(const Packing& packing, const std::vector<Bond>& base_bonds,
                                      const BondMaterial& material) {
  std::vector<Bond> bonds = base_bonds;
  for (Bond& b : bonds) {
    Bond s = flat_joint_bond(packing.radius[b.i], material, packing.radius[b.j], material);
    s.i = b.i;
    s.j = b.j;
    s.image = b.image;
    b = s;
  }
  Sample sample;
  sample.packing = packing;
  sample.phase.assign(packing.x.size(), 0);
  sample.materials = {material};
  StaticSolverOptions solver;
  solver.cases = LoadCases::normal;
  solver.tolerance = 1e-7;
  const Homogenisation h = homogenise(sample, bonds, solver);
  return isotropic_moduli(h.isotropic.E, h.isotropic.nu);
}

RveResult analyse_rve(const Packing& packing, const std::vector<Bond>& base_bonds,
                      const InclusionSpec& spec, const RvePhases& phases, const RveOptions& options,
                      RveNetwork* network) {
  const auto start = std::chrono::steady_clock::now();
  RveResult r;
  r.spec = spec;
  r.rules = options.rules;
  const Inclusions inclusions = place_inclusions(packing.cell, spec);
  r.inclusion_radius = inclusions.radius;
  const bool pores = spec.kind == InclusionKind::pore;
  std::vector<BondMaterial> materials = {phases.matrix};
  if (!pores) materials.push_back(phases.inclusion);
  RveNetwork rve =
      build_rve_network(packing, base_bonds, inclusions, spec, materials, options.rules);
  r.fractions = phase_fractions(packing, rve);
  for (BondClass c : rve.bond_class) {
    if (c == BondClass::interface) ++r.interface_bonds;
    if (c == BondClass::inclusion) ++r.inclusion_bonds;
    if (c == BondClass::matrix) ++r.matrix_bonds;
  }
  r.removed_bonds = rve.removed_bonds;
  r.pore_spheres = rve.pore_spheres;
  r.fragment_clusters = rve.fragment_clusters;
  r.fragment_spheres = rve.fragment_spheres;

  Sample sample;
  sample.packing = packing;
  sample.phase = rve.phase;
  sample.materials = materials;
  sample.phase_names = {phases.matrix_name};
  if (!pores) sample.phase_names.push_back(phases.inclusion_name);
  if (pores) sample.phase.assign(packing.x.size(), 0);
  r.periodic = homogenise(sample, rve.bonds, options.solver);
  if (options.free_boundary) {
    r.free_boundary = free_boundary_tests(packing, rve.bonds, options.free_boundary_options);
  }

  const IsotropicModuli inclusion = pores ? IsotropicModuli{} : phases.inclusion_moduli;
  r.reference_is_upper = pores || inclusion.G < phases.matrix_moduli.G;
  const FractionDefinition definitions[3] = {FractionDefinition::geometric,
                                             FractionDefinition::sphere_volume,
                                             FractionDefinition::bond_count};
  for (int k = 0; k < 3; ++k) {
    FractionComparison& c = r.comparisons[k];
    c.fraction = fraction_of(r.fractions, definitions[k]);
    c.bounds = hashin_shtrikman_bounds(phases.matrix_moduli, inclusion, c.fraction);
    const IsotropicModuli& ref = r.reference_is_upper ? c.bounds.upper : c.bounds.lower;
    c.E_deviation = relative_deviation(r.periodic.isotropic.E, ref.E);
    c.nu_deviation = relative_deviation(r.periodic.isotropic.nu, ref.nu);
    if (r.periodic.solution.cases == 6) {
      c.E_deviation_hill = relative_deviation(r.periodic.hill.E, ref.E);
      c.nu_deviation_hill = relative_deviation(r.periodic.hill.nu, ref.nu);
    }
    if (r.free_boundary) {
      c.E_deviation_fbc = relative_deviation(r.free_boundary->isotropic.E, ref.E);
      c.nu_deviation_fbc = relative_deviation(r.free_boundary->isotropic.nu, ref.nu);
    }
  }
  if (network) *network = std::move(rve);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace dem
