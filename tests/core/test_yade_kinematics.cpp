// Yade's avoidGranularRatcheting=True kinematics: closed form on a lattice with gaps, and the
// non-symmetric solver against the symmetric one where both model the same kinematics.
#include <catch2/catch.hpp>

#include "core/network/bond_network.hpp"
#include "core/network/sample.hpp"
#include "core/parallel.hpp"
#include "core/statics/ratcheting_solver.hpp"
#include "core/statics/static_network.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

dem::Sample yade_sample(const dem::Packing& p, double factor, bool ratcheting) {
  dem::Sample s;
  s.packing = p;
  s.phase.assign(p.x.size(), 0);
  s.materials = {{7e10, 1.0 / 0.3, 1.0}};  // young 70 GPa, poisson (ks/kn) 0.3
  s.phase_names = {"phase"};
  s.bonding.law.name = dem::ContactLawName::yade_cohfrict;
  s.bonding.law.interaction_detection_factor = factor;
  s.bonding.law.avoid_granular_ratcheting = ratcheting;
  return s;
}

}  // namespace

TEST_CASE("Yade's default kinematics scale the lattice shear stiffness by (Ra + Rb) / d",
          "[core][static][law][physics]") {
  // Simple cubic, spacing a, radius r = 0.4 a: six bonds across a gap 0.2 a per sphere. By
  // symmetry nothing relaxes; the normal stiffness C11 = kn / a in both modes, while the shear
  // displacement is alpha G l with alpha = 2r / a under True: C44 = alpha ks / (2a).
  const double a = 1e-3, r = 0.4 * a;
  dem::Packing p = dem::testing::simple_cubic(a, 2);
  for (double& radius : p.radius) radius = r;
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-10;
  const double kn = 7e10 * r, ks = 0.3 * kn;  // Ip2: kn = 2 E r r / (2r)
  for (const bool ratcheting : {false, true}) {
    INFO("avoidGranularRatcheting " << ratcheting);
    const dem::Homogenization h =
        dem::StaticNetwork(yade_sample(p, 1.3, ratcheting)).homogenize(solver);
    REQUIRE(h.bonds == 3 * p.x.size());
    const double alpha = ratcheting ? 2.0 * r / a : 1.0;
    CHECK_THAT(h.solution.C(0, 0), WithinRel(kn / a, 1e-9));
    CHECK_THAT(h.solution.C(0, 1), WithinAbs(0.0, 1e-9 * kn / a));
    for (int k = 3; k < 6; ++k) CHECK_THAT(h.solution.C(k, k), WithinRel(alpha * ks / (2 * a), 1e-9));
  }
}

TEST_CASE("The non-symmetric solver with the mid-gap kinematics is the symmetric solver",
          "[core][static][law]") {
  // A disordered network across gaps: solve_ratcheting(False) and solve_static model the same
  // operator; True differs by the order of the gap ratio and is not symmetric.
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 3, 0.2, 0.3, 11);
  const dem::StaticNetwork net(yade_sample(p, 1.4, false));
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-12;
  const dem::Matrix6d C_sym = net.homogenize(solver).solution.C;
  dem::RatchetingSolverOptions o;
  o.avoid_granular_ratcheting = false;
  o.tolerance = 1e-12;
  const dem::RatchetingSolution mid_gap =
      dem::solve_ratcheting(net.bond_operator(), net.bonds(), p.radius, o);
  REQUIRE(mid_gap.converged);
  const double scale = C_sym.cwiseAbs().maxCoeff();
  CHECK((mid_gap.C - C_sym).cwiseAbs().maxCoeff() <= 1e-9 * scale);
  CHECK(mid_gap.asymmetry <= 1e-9);
  o.avoid_granular_ratcheting = true;
  const dem::RatchetingSolution yade =
      dem::solve_ratcheting(net.bond_operator(), net.bonds(), p.radius, o);
  REQUIRE(yade.converged);
  CHECK((yade.C - C_sym).cwiseAbs().maxCoeff() >= 1e-4 * scale);
}

TEST_CASE("The non-symmetric solve is bitwise the same for any thread count",
          "[core][static][law][threads]") {
  // The load cases run in parallel, each by one thread with serial sums.
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 3, 0.2, 0.3, 13);
  const dem::StaticNetwork net(yade_sample(p, 1.4, true));
  dem::RatchetingSolverOptions o;
  o.tolerance = 1e-12;
  const int threads = dem::max_threads();
  dem::set_max_threads(1);
  const dem::RatchetingSolution serial =
      dem::solve_ratcheting(net.bond_operator(), net.bonds(), p.radius, o);
  for (int t : {2, 3, 6}) {
    dem::set_max_threads(t);
    const dem::RatchetingSolution parallel =
        dem::solve_ratcheting(net.bond_operator(), net.bonds(), p.radius, o);
    CHECK(parallel.C == serial.C);
    CHECK(parallel.iterations == serial.iterations);
    CHECK(parallel.relative_residual == serial.relative_residual);
  }
  dem::set_max_threads(threads);
  REQUIRE(serial.converged);
}
