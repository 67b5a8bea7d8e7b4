// One RVE from end to end.
// SPDX-License-Identifier: MIT
#include "core/rve/analysis.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

#include "core/error.hpp"

namespace dem {

IsotropicModuli measured_phase_moduli(const Packing& packing, const std::vector<Bond>& base_bonds,
                                      const BondMaterial& material,
                                      const StaticSolverOptions& solver) {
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
  StaticSolverOptions normal_only = solver;
  normal_only.cases = LoadCases::normal;  // E and nu need only the normal load cases
  const Homogenization h = homogenize(sample, bonds, normal_only);
  return isotropic_moduli(h.isotropic.E, h.isotropic.nu);
}

RveResult analyse_rve(const Packing& packing, const std::vector<Bond>& base_bonds,
                      const InclusionSpec& spec, const RvePhases& phases, const RveOptions& options,
                      RveNetwork* network, KeptRveNetwork* kept) {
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
  r.periodic = kept ? kept->homogenize(sample, rve.bonds, options.solver)
                    : homogenize(sample, rve.bonds, options.solver);
  if (options.free_boundary) {
    r.free_boundary = free_boundary_tests(packing, rve.bonds, options.free_boundary_options);
  }

  compare_with_bounds(phases, r);
  if (network) *network = std::move(rve);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

InclusionSpec realisation(const InclusionSpec& spec, std::size_t k) {
  InclusionSpec s = spec;
  if (k == 0) return s;
  if (spec.layout == InclusionLayout::random) {
    s.seed = spec.seed + k;
    return s;
  }
  // The R3 sequence: g is the positive root of g^4 = g + 1.
  const double g = 1.22074408460575947536;
  const Eigen::Vector3d alpha(1.0 / g, 1.0 / (g * g), 1.0 / (g * g * g));
  for (int d = 0; d < 3; ++d) {
    const double shifted = spec.offset(d) + static_cast<double>(k) * alpha(d);
    s.offset(d) = shifted - std::floor(shifted);
  }
  return s;
}

RveResult analyse_rve_realisations(const Packing& packing, const std::vector<Bond>& base_bonds,
                                   const InclusionSpec& spec, const RvePhases& phases,
                                   const RveOptions& options, std::size_t count,
                                   RveNetwork* network, KeptRveNetwork* kept) {
  if (count < 1 || count > 1000) {
    throw InputError("realisations must be in [1, 1000], got " + std::to_string(count));
  }
  std::vector<RveResult> all;
  for (std::size_t k = 0; k < count; ++k) {
    all.push_back(analyse_rve(packing, base_bonds, realisation(spec, k), phases, options,
                              k == 0 ? network : nullptr, kept));
  }
  RveResult mean = all.front();
  mean.spec = spec;
  mean.realisations = count;
  if (count == 1) return mean;
  const double n = static_cast<double>(count);
  // Standard error of the mean: sample standard deviation / sqrt(n); max() guards rounding.
  const auto standard_error = [n](const auto& sum, const auto& sum_sq) {
    using T = std::decay_t<decltype(sum)>;
    const T variance = ((sum_sq - sum.cwiseProduct(sum) / n) / (n - 1.0)).cwiseMax(0.0);
    return T((variance / n).cwiseSqrt());
  };
  Matrix6d sum = Matrix6d::Zero(), sum_sq = Matrix6d::Zero();
  Eigen::Vector3d cubic_sum = Eigen::Vector3d::Zero(), cubic_sum_sq = Eigen::Vector3d::Zero();
  mean.fractions = PhaseFractions{};
  mean.seconds = 0.0;
  for (const RveResult& r : all) {
    sum += r.periodic.solution.C;
    sum_sq += r.periodic.solution.C.cwiseProduct(r.periodic.solution.C);
    const Eigen::Vector3d c = cubic_means(r.periodic.solution.C);
    cubic_sum += c;
    cubic_sum_sq += c.cwiseProduct(c);
    mean.fractions.geometric += r.fractions.geometric / n;
    mean.fractions.sphere_volume += r.fractions.sphere_volume / n;
    mean.fractions.bond_count += r.fractions.bond_count / n;
    mean.seconds += r.seconds;
  }
  mean.periodic.solution.C = sum / n;
  mean.C_standard_error = standard_error(sum, sum_sq);
  mean.cubic_standard_error = standard_error(cubic_sum, cubic_sum_sq);
  derive_properties(mean.periodic);
  if (mean.free_boundary) {
    FreeBoundaryResult& fbc = *mean.free_boundary;
    fbc.tests.E.setZero();
    fbc.tests.nu.setZero();
    for (const RveResult& r : all) {
      fbc.tests.E += r.free_boundary->tests.E / n;
      fbc.tests.nu += r.free_boundary->tests.nu / n;
      fbc.converged = fbc.converged && r.free_boundary->converged;
      fbc.relative_residual = std::max(fbc.relative_residual, r.free_boundary->relative_residual);
    }
    // As for one cell: E and nu only (the free cube measures no G).
    const IsotropicModuli lab = lab_average(fbc.tests);
    fbc.isotropic = IsotropicModuli{};
    fbc.isotropic.E = lab.E;
    fbc.isotropic.nu = lab.nu;
  }
  compare_with_bounds(phases, mean);
  return mean;
}

void compare_with_bounds(const RvePhases& phases, RveResult& r) {
  const bool pores = r.spec.kind == InclusionKind::pore;
  const IsotropicModuli inclusion = pores ? IsotropicModuli{} : phases.inclusion_moduli;
  r.reference_is_upper = pores || inclusion.G < phases.matrix_moduli.G;
  for (int k = 0; k < 3; ++k) {
    FractionComparison& c = r.comparisons[k];
    c.fraction = fraction_of(r.fractions, kAllFractionDefinitions[k]);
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
}

}  // namespace dem
