// Ensemble averaging of an RVE over placements of its inclusions in one packing.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/generator.hpp"
#include "core/rve/analysis.hpp"

using Catch::Matchers::WithinRel;

namespace {

struct SmallRve {
  dem::Packing packing;
  std::vector<dem::Bond> bonds;
  dem::RvePhases phases;
  dem::InclusionSpec spec;
  dem::RveOptions options;
};

const SmallRve& small_rve() {
  static const SmallRve rve = [] {
    SmallRve r;
    dem::PackingSpec p;
    p.particles = 1500;
    p.seed = 2;
    r.packing = dem::generate_packing(p);
    r.bonds = dem::build_bonds(r.packing, std::vector<int>(r.packing.x.size(), 0),
                               {dem::BondMaterial{}}, dem::BondingOptions{});
    r.phases.matrix = {1.0e11, 5.7, 1.0};
    r.phases.inclusion = {5.0e11, 12.2, 1.0};
    r.phases.matrix_moduli = dem::isotropic_moduli(78e9, 0.206);
    r.phases.inclusion_moduli = dem::isotropic_moduli(340e9, 0.24);
    r.spec.fraction = 0.3;
    r.options.solver.tolerance = 1e-7;
    return r;
  }();
  return rve;
}

}  // namespace

TEST_CASE("Realisations: lattice shifts spread over the cell, random layouts change seed",
          "[core][rve]") {
  dem::InclusionSpec spec;
  spec.offset = Eigen::Vector3d(0.1, 0.2, 0.3);
  CHECK(dem::realisation(spec, 0).offset == spec.offset);
  std::vector<Eigen::Vector3d> shifts;
  for (std::size_t k = 0; k < 8; ++k) {
    const Eigen::Vector3d o = dem::realisation(spec, k).offset;
    CHECK((o.array() >= 0.0).all());
    CHECK((o.array() < 1.0).all());
    for (const Eigen::Vector3d& s : shifts) CHECK((o - s).norm() > 0.05);
    shifts.push_back(o);
  }
  spec.layout = dem::InclusionLayout::random;
  spec.seed = 7;
  CHECK(dem::realisation(spec, 3).seed == 10);
  CHECK(dem::realisation(spec, 3).offset == spec.offset);
}

TEST_CASE("Realisations: the mean of the placements, its standard error, derived values",
          "[core][rve]") {
  const SmallRve& r = small_rve();
  const dem::RveResult one =
      dem::analyse_rve_realisations(r.packing, r.bonds, r.spec, r.phases, r.options, 1);
  const dem::RveResult single = dem::analyse_rve(r.packing, r.bonds, r.spec, r.phases, r.options);
  CHECK((one.periodic.solution.C - single.periodic.solution.C).cwiseAbs().maxCoeff() == 0.0);
  CHECK(one.C_standard_error.isZero(0.0));

  const std::size_t n = 3;
  const dem::RveResult mean =
      dem::analyse_rve_realisations(r.packing, r.bonds, r.spec, r.phases, r.options, n);
  CHECK(mean.realisations == n);
  dem::Matrix6d sum = dem::Matrix6d::Zero();
  std::vector<double> c11;
  double bond_fraction = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const dem::RveResult rk =
        dem::analyse_rve(r.packing, r.bonds, dem::realisation(r.spec, k), r.phases, r.options);
    sum += rk.periodic.solution.C;
    c11.push_back(dem::cubic_means(rk.periodic.solution.C)[0]);
    bond_fraction += rk.fractions.bond_count / n;
  }
  CHECK((mean.periodic.solution.C - sum / n).cwiseAbs().maxCoeff() < 1e-12 * sum.maxCoeff());
  CHECK_THAT(mean.fractions.bond_count, WithinRel(bond_fraction, 1e-12));
  // Standard error of the mean from the sample standard deviation.
  const double m = (c11[0] + c11[1] + c11[2]) / 3.0;
  double ss = 0.0;
  for (double v : c11) ss += (v - m) * (v - m);
  CHECK_THAT(mean.cubic_standard_error[0], WithinRel(std::sqrt(ss / 2.0 / 3.0), 1e-6));
  CHECK(mean.cubic_standard_error[0] > 0.0);
  // Everything derived comes from the mean tensor.
  const dem::IsotropicModuli lab = dem::lab_average(dem::lab_tests(mean.periodic.solution.C));
  CHECK_THAT(mean.periodic.isotropic.E, WithinRel(lab.E, 1e-12));
  const dem::IsotropicModuli& hs = mean.comparisons[0].bounds.lower;
  CHECK_THAT(mean.comparisons[0].E_deviation,
             WithinRel(dem::relative_deviation(lab.E, hs.E), 1e-12));

  CHECK_THROWS_AS(dem::analyse_rve_realisations(r.packing, r.bonds, r.spec, r.phases, r.options, 0),
                  dem::InputError);
}

TEST_CASE("Phase moduli are measured to the user's solver tolerance", "[rve]") {
  const SmallRve& rve = small_rve();
  const dem::BondMaterial& glass = rve.phases.matrix;
  dem::StaticSolverOptions loose, tight;
  loose.tolerance = 1e-2;
  tight.tolerance = 1e-10;
  const dem::IsotropicModuli coarse =
      dem::measured_phase_moduli(rve.packing, rve.bonds, glass, loose);
  const dem::IsotropicModuli fine =
      dem::measured_phase_moduli(rve.packing, rve.bonds, glass, tight);
  // The loose solve stops early: its E differs from the converged one by more than the tight
  // tolerance, and by no more than a few times the loose one.
  const double difference = std::abs(coarse.E / fine.E - 1.0);
  CHECK(difference > 1e-8);
  CHECK(difference < 5e-2);
  CHECK_THAT(coarse.nu, WithinRel(fine.nu, 5e-2));
}
