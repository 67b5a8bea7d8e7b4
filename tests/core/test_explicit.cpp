// Explicit path: agreement with the static solver, objectivity, energy, time step, servo, contacts
// and thread-count independence.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <iterator>
#include <limits>
#include <random>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.hpp"
#include "core/explicit/lab_test.hpp"
#include "core/io/scene.hpp"
#include "core/packing/generator.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/homogenization.hpp"
#include "core/types.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// A small random cell (the packing generator's, as the benchmarks use) with one material.
dem::Sample random_sample(std::size_t spheres, std::uint64_t seed) {
  dem::PackingSpec spec;
  spec.particles = spheres;
  spec.seed = seed;
  dem::Sample s;
  s.packing = dem::generate_packing(spec);
  s.phase.assign(spheres, 0);
  s.materials = {{1.0e11, 5.6, 1.0}};
  s.phase_names = {"matrix"};
  return s;
}

const dem::Sample& shared_sample() {
  static const dem::Sample s = random_sample(1500, 3);
  return s;
}

const dem::Homogenization& shared_static() {
  static const dem::Homogenization h = [] {
    dem::StaticSolverOptions o;
    o.tolerance = 1e-10;
    return dem::homogenize(shared_sample(), o);
  }();
  return h;
}

// Relative deviation |a - b| / |b|.
double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

std::vector<dem::Bond> bonds_of(const dem::Sample& s) {
  return dem::build_bonds(s.packing, s.phase, s.materials, s.bonding);
}

}  // namespace

TEST_CASE("Explicit tension and simple shear reproduce the static E, nu and G within 0.2 %",
          "[core][explicit][physics]") {
  // The paper's orthotropic procedure (three servo-controlled tension tests, three simple shears)
  // against the exact lab tests of the static C on the same 1500-sphere random cell. The explicit
  // answer differs only by the unrelaxed remainder (settle tolerance 1e-5) and the geometric
  // nonlinearity of the strain 1e-5, both far below the stated 0.2 %.
  const dem::Homogenization& s = shared_static();
  dem::ExplicitOptions o;
  const dem::ExplicitHomogenization e = dem::explicit_homogenize(shared_sample(), o);
  REQUIRE(e.converged);
  REQUIRE(e.runs.size() == 6);
  for (int i = 0; i < 3; ++i) {
    INFO("axis " << i << ": E " << e.tests.E[i] << " vs " << s.tests.E[i]);
    CHECK(rel(e.tests.E[i], s.tests.E[i]) < 2e-3);
    CHECK(rel(e.tests.G[i], s.tests.G[i]) < 2e-3);
    for (int j = 0; j < 3; ++j) {
      if (i != j) CHECK(rel(e.tests.nu(i, j), s.tests.nu(i, j)) < 2e-3);
    }
  }
  CHECK(rel(e.isotropic.E, s.isotropic.E) < 2e-3);
  CHECK(rel(e.isotropic.nu, s.isotropic.nu) < 2e-3);
  CHECK(rel(e.isotropic.G, s.isotropic.G) < 2e-3);
  // Eq. 3 and Eq. 4 from the explicit values match the static ones entry by entry.
  const double scale = s.cubic.cwiseAbs().maxCoeff();
  CHECK((e.cubic - s.cubic).cwiseAbs().maxCoeff() < 2e-3 * scale);
  CHECK((e.orthotropic - s.orthotropic).cwiseAbs().maxCoeff() < 2e-3 * scale);
}

TEST_CASE("Explicit pure strain paths reproduce the full static stiffness tensor",
          "[core][explicit][physics]") {
  const dem::Homogenization& s = shared_static();
  dem::ExplicitOptions o;
  o.tests = dem::ExplicitTests::strain_paths;
  o.damping.local = 0.0;
  o.damping.viscous = 0.3;
  const dem::ExplicitHomogenization e = dem::explicit_homogenize(shared_sample(), o);
  REQUIRE(e.converged);
  REQUIRE(e.has_full_stiffness);
  const double scale = s.solution.C.cwiseAbs().maxCoeff();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      INFO("C(" << i << "," << j << ") = " << e.C(i, j) << " vs " << s.solution.C(i, j));
      CHECK(std::abs(e.C(i, j) - s.solution.C(i, j)) < 1e-3 * scale);
    }
  for (int i = 0; i < 6; ++i) CHECK(rel(e.C(i, i), s.solution.C(i, i)) < 2e-3);
}

TEST_CASE("The explicit bond law linearises to the static operator's law",
          "[core][explicit][physics]") {
  // Small random fluctuations w, theta and macro gradient G: the co-rotational forces agree with
  // BondOperator::bond_forces to second order, i.e. to ~|q| relative for |q| ~ 1e-7.
  const dem::Packing p = dem::testing::jittered_fcc(1e-3, 2, 0.15, 0.2, 5);
  const std::vector<int> phase(p.x.size(), 0);
  const std::vector<dem::BondMaterial> m{{80e9, 3.0, 1.0}};
  const auto bonds = dem::build_bonds(p, phase, m, {});
  const auto topo = dem::analyse_topology(p.x.size(), bonds);
  REQUIRE(topo.loaded_spheres == p.x.size());
  const dem::BondOperator op(p.cell, p.x, p.radius, bonds, topo);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double amp = 1e-7;
  Eigen::Matrix3d G;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) G(a, b) = amp * u(rng);
  std::vector<Eigen::Vector3d> w(p.x.size()), theta(p.x.size());
  for (std::size_t s = 0; s < p.x.size(); ++s) {
    w[s] = 1e-3 * amp * Eigen::Vector3d(u(rng), u(rng), u(rng));
    theta[s] = amp * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  std::vector<Eigen::Vector3d> f, mom;
  op.bond_forces(G, w, theta, f, mom);
  const Eigen::Matrix3d sigma_static = op.love_weber_stress(f);

  // The same state through the explicit bonds: x = (I + G) x0 + w, h = (I + G) h0, Q = exp(theta).
  const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + G;
  dem::Cell cell(F * p.cell.h());
  std::vector<dem::SphereFrame> frames(p.x.size());
  for (std::size_t s = 0; s < p.x.size(); ++s) {
    frames[s].x = F * p.x[s] + w[s];
    frames[s].Q = Eigen::AngleAxisd(theta[s].norm(), theta[s].normalized()).toRotationMatrix();
  }
  dem::ExplicitBonds eb(p.cell, p.x, p.radius, bonds);
  eb.set_cell(cell.h());
  const std::vector<dem::PairLoad> loads = eb.loads(frames.data());
  std::vector<dem::SphereLoad> on_i(p.x.size()), on_j(eb.size());
  dem::PairSums sums;
  for (std::size_t c = 0; c < eb.chunk_count(); ++c) {
    eb.compute(c, frames.data(), on_i.data(), on_j.data(), &sums, false);
  }
  // The chunked loads add up to the per-bond ones on every sphere (to rounding of the sums).
  std::vector<Eigen::Vector3d> net(p.x.size(), Eigen::Vector3d::Zero());
  for (std::size_t s = 0; s < p.x.size(); ++s) {
    if (eb.is_sphere_i(s)) net[s] += on_i[s].force;
    for (std::size_t e = eb.j_begin(s); e < eb.j_begin(s + 1); ++e) net[s] += on_j[e].force;
  }
  const Eigen::Matrix3d sigma_explicit = sums.moment / cell.volume();
  const double scale = sigma_static.norm();
  REQUIRE(scale > 0.0);
  CHECK((sigma_explicit - sigma_static).norm() < 1e-5 * scale);
  // Bond by bond (both lists are in build order; the operator sorts by colour, so compare the
  // force sums per sphere instead).
  std::vector<Eigen::Vector3d> net_static(p.x.size(), Eigen::Vector3d::Zero()),
      net_explicit(p.x.size(), Eigen::Vector3d::Zero());
  double f_scale = 0.0;
  for (std::size_t b = 0; b < eb.size(); ++b) {
    net_explicit[eb.sphere_i(b)] += loads[b].force;
    net_explicit[eb.sphere_j(b)] -= loads[b].force;
    f_scale = std::max(f_scale, loads[b].force.norm());
  }
  // The operator's order: recover it from its branch vectors (unique per bond here).
  double worst = 0.0;
  for (std::size_t b = 0; b < op.bond_count(); ++b) {
    const Eigen::Vector3d l = op.branch(b);
    for (std::size_t k = 0; k < eb.size(); ++k) {
      const Eigen::Vector3d lk =
          p.cell.branch(p.x[eb.sphere_i(k)], p.x[eb.sphere_j(k)], eb.image(k));
      if ((lk - l).norm() < 1e-12 * l.norm()) {
        worst = std::max(worst, (loads[k].force - f[b]).norm());
        break;
      }
    }
  }
  CHECK(worst < 1e-5 * f_scale);
  for (std::size_t s = 0; s < p.x.size(); ++s) {
    CHECK((net[s] - net_explicit[s]).norm() <= 1e-12 * f_scale);
  }
}

TEST_CASE("A rigidly rotating cell carries no stress and a pre-strained one rotates its stress",
          "[core][explicit][objectivity]") {
  const dem::Sample s = random_sample(400, 8);
  const auto bonds = bonds_of(s);
  const dem::SphereInertia in =
      dem::solid_sphere_inertia(s.packing.radius, std::vector<double>(s.packing.x.size(), 2500.0));
  dem::DampingOptions d;
  d.local = 0.0;
  dem::ExplicitIntegrator probe(s.packing.cell, s.packing.x, s.packing.radius, bonds, in, 1.0, d);
  const double dt = 0.9 * dem::critical_time_step(probe.stiffness_blocks(), in, d.local).critical;
  // A quarter turn about an oblique axis in 400 steps: far beyond small rotations.
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 2.0).normalized();
  const double angle = 0.5 * dem::kPi;
  const int steps = 400;
  const Eigen::Vector3d omega = axis * angle / (steps * dt);
  Eigen::Matrix3d W = dem::cross_matrix(omega);
  // Stress scale: what a strain of 1e-5 gives, about E* 1e-5. The unstrained cell may show only
  // rounding: positions and orientations are rotated separately, each to ~1e-16 per step, which
  // after 400 steps is an apparent strain of ~1e-13, a stress of ~E* 1e-13.
  const double scale = 1e11 * 1e-5;

  SECTION("unstrained: no bond is loaded at any angle") {
    dem::ExplicitIntegrator run(s.packing.cell, s.packing.x, s.packing.radius, bonds, in, dt, d);
    double worst = 0.0;
    for (int k = 0; k < steps; ++k) {
      run.compute_forces(true);
      worst = std::max(worst, run.measurement().stress.norm());
      run.advance(W);
    }
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    CHECK((run.h() - R * s.packing.cell.h()).norm() < 1e-12 * s.packing.cell.h().norm());
    CHECK(worst < 1e-12 * 1e11);
  }
  SECTION("pre-strained and relaxed: the stress turns with the cell, sigma' = R sigma R^T") {
    dem::DampingOptions damped;
    damped.local = 0.0;
    damped.viscous = 0.3;
    dem::ExplicitIntegrator run(s.packing.cell, s.packing.x, s.packing.radius, bonds, in, dt,
                                damped);
    Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
    L(0, 0) = 1e-5 / dt;
    L(0, 1) = 0.4e-5 / dt;
    run.compute_forces(false);
    run.advance(L);  // affine jump, then relax at fixed frame
    for (int k = 0; k < 3000; ++k) {
      run.compute_forces(false);
      run.advance(Eigen::Matrix3d::Zero());
    }
    run.compute_forces(true);
    const Eigen::Matrix3d before = run.measurement().stress;
    REQUIRE(before.norm() > 0.5 * scale);
    // Rotate without damping (damping acts on the fluctuation only, which stays at rest).
    for (int k = 0; k < steps; ++k) {
      run.compute_forces(false);
      run.advance(W);
    }
    run.compute_forces(true);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Matrix3d expected = R * before * R.transpose();
    INFO("before\n"
         << before << "\nafter\n"
         << run.measurement().stress << "\nexpected\n"
         << expected);
    CHECK((run.measurement().stress - expected).norm() < 1e-6 * before.norm());
  }
}

TEST_CASE("Energy does not grow for an undamped elastic cell at the chosen time step",
          "[core][explicit][energy]") {
  // Physical masses, dt = 0.9 x the critical-step bound, no damping, random initial velocities.
  // For a linear network leapfrog conserves 1/2 v_n-1/2 . M v_n+1/2 + U(x_n) exactly; the bond
  // law is linear to within the (tiny) strains here, so the sum may only wander by rounding and
  // second-order terms.
  const dem::Sample s = random_sample(500, 4);
  const auto bonds = bonds_of(s);
  const dem::SphereInertia in =
      dem::solid_sphere_inertia(s.packing.radius, std::vector<double>(s.packing.x.size(), 2500.0));
  dem::DampingOptions d;
  d.local = 0.0;
  dem::ExplicitIntegrator run(s.packing.cell, s.packing.x, s.packing.radius, bonds, in, 1.0, d);
  const dem::CriticalTimeStep crit = dem::critical_time_step(run.stiffness_blocks(), in, 0.0);
  run.set_inertia(in, 0.9 * crit.critical);
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  const double r = dem::mean_radius(s.packing);
  std::vector<Eigen::Vector3d> v(s.packing.x.size()), w(s.packing.x.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    // Velocities that would move a sphere by ~1e-7 r per critical step.
    v[k] = 1e-7 * r / crit.critical * Eigen::Vector3d(g(rng), g(rng), g(rng));
    w[k] = 1e-7 / crit.critical * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  run.set_velocities(v, w);
  double first = 0.0, lo = INFINITY, hi = -INFINITY;
  for (int k = 0; k < 3000; ++k) {
    run.compute_forces(true, true);
    run.advance(Eigen::Matrix3d::Zero());
    const double e = run.measurement().kinetic_energy + run.measurement().potential_energy;
    if (k == 0) first = e;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  INFO("energy " << first << " J, range [" << lo << ", " << hi << "]");
  REQUIRE(first > 0.0);
  CHECK(hi <= first * (1.0 + 1e-6));
  CHECK(lo >= first * (1.0 - 1e-6));
}

TEST_CASE("A time step above the critical one is reduced with a message, or refused",
          "[core][explicit][errors]") {
  dem::CriticalTimeStep crit;
  crit.critical = 2e-8;
  const dem::TimeStepChoice automatic = dem::choose_time_step(0.0, crit, 0.9, false);
  CHECK_THAT(automatic.dt, WithinRel(1.8e-8, 1e-12));
  CHECK_FALSE(automatic.reduced);
  const dem::TimeStepChoice ok = dem::choose_time_step(1e-8, crit, 0.9, false);
  CHECK(ok.dt == 1e-8);
  const dem::TimeStepChoice reduced = dem::choose_time_step(5e-8, crit, 0.9, false);
  CHECK(reduced.reduced);
  CHECK_THAT(reduced.dt, WithinRel(1.8e-8, 1e-12));
  CHECK(reduced.message.find("reduced") != std::string::npos);
  CHECK_THROWS_AS(dem::choose_time_step(5e-8, crit, 0.9, true), dem::InputError);
  CHECK_THROWS_AS(dem::choose_time_step(-1.0, crit, 0.9, false), dem::InputError);
  CHECK_THROWS_AS(dem::choose_time_step(0.0, crit, 1.5, false), dem::InputError);

  // Through a whole run: the requested step is reduced and the test still converges.
  dem::ExplicitOptions o;
  o.time_step = 1.0;
  const dem::ExplicitModel m = dem::build_explicit_model(random_sample(300, 2), o);
  CHECK(m.time_step.reduced);
  CHECK(m.time_step.dt < 1.0);
  o.refuse_unstable_time_step = true;
  CHECK_THROWS_AS(dem::build_explicit_model(random_sample(300, 2), o), dem::InputError);
}

TEST_CASE("The critical-step bound is safe and not far from the true limit",
          "[core][explicit][energy]") {
  // Undamped runs from the same small random kick: stable at 0.95 x the bound, blowing up at twice
  // the bound (the bound is within a factor ~1.3 of the true limit 2/omega_max).
  const dem::Sample s = random_sample(300, 6);
  const auto bonds = bonds_of(s);
  const dem::SphereInertia in =
      dem::solid_sphere_inertia(s.packing.radius, std::vector<double>(s.packing.x.size(), 2500.0));
  dem::DampingOptions d;
  d.local = 0.0;
  dem::ExplicitIntegrator run(s.packing.cell, s.packing.x, s.packing.radius, bonds, in, 1.0, d);
  const dem::CriticalTimeStep crit = dem::critical_time_step(run.stiffness_blocks(), in, 0.0);
  auto growth = [&](double factor) {
    run.reset();
    run.set_inertia(in, factor * crit.critical);
    std::mt19937 rng(1);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<Eigen::Vector3d> v(s.packing.x.size()), w(s.packing.x.size());
    for (std::size_t k = 0; k < v.size(); ++k) {
      v[k] = 1e-9 * Eigen::Vector3d(g(rng), g(rng), g(rng));
      w[k] = 1e-5 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    }
    run.set_velocities(v, w);
    double first = 0.0, last = 0.0;
    try {
      for (int k = 0; k < 400; ++k) {
        run.compute_forces(true, true);
        run.advance(Eigen::Matrix3d::Zero());
        last = run.measurement().potential_energy + std::abs(run.measurement().kinetic_energy);
        if (k == 0) first = last;
      }
    } catch (const dem::NumericalError&) {
      return static_cast<double>(INFINITY);  // overflowed: unstable
    }
    return last / first;
  };
  CHECK(growth(0.95) < 1.01);
  CHECK(growth(2.0) > 1e3);
}

TEST_CASE("The servo holds the lateral stresses at their target within the stated tolerance",
          "[core][explicit][servo]") {
  const dem::Sample s = random_sample(800, 5);
  for (double target : {0.0, -2.0e5}) {
    dem::ExplicitOptions o;
    o.lateral_stress = target;  // a small confining stress (compression negative) [Pa]
    o.stress_tolerance = 1e-4;
    dem::ExplicitModel m = dem::build_explicit_model(s, o);
    for (int axis = 0; axis < 3; ++axis) {
      const dem::ExplicitTestResult r =
          dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, axis, o);
      INFO("target " << target << " Pa, axis " << axis << ": " << r.stop);
      REQUIRE(r.converged);
      const double axial = std::abs(r.stress[axis]);
      for (int d = 0; d < 3; ++d) {
        if (d == axis) continue;
        CHECK(std::abs(r.stress[d] - target) <= o.stress_tolerance * axial);
      }
      // Shear strains are held at zero: servo only on the two lateral normal components.
      for (int k = 3; k < 6; ++k) CHECK(r.strain[k] == 0.0);
      CHECK(r.strain[axis] > 0.99e-5);
    }
  }
}

TEST_CASE("The paper's slow constant-rate loading gives the moduli of the affine jump",
          "[core][explicit][servo]") {
  // Strain applied at a constant rate over 300 steps with PFC damping 0.7 and solid-sphere masses
  // (no density scaling), stress measured every 5th step: the equilibrium, hence E and nu, is the
  // one the affine jump relaxes to, and both match the static answer.
  const dem::Sample s = random_sample(800, 5);
  dem::StaticSolverOptions so;
  so.tolerance = 1e-10;
  const dem::Homogenization st = dem::homogenize(s, so);
  dem::ExplicitOptions paper;
  paper.ramp_steps = 300;
  paper.density_scaling = false;
  paper.measure_interval = 5;
  dem::ExplicitModel m = dem::build_explicit_model(s, paper);
  CHECK_FALSE(m.density_scaled);
  const dem::ExplicitTestResult r =
      dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, 2, paper);
  INFO(r.stop);
  REQUIRE(r.converged);
  CHECK(r.steps > 300);
  CHECK(rel(r.modulus, st.tests.E[2]) < 2e-3);
  CHECK(rel(r.poisson[0], st.tests.nu(2, 0)) < 2e-3);
  CHECK(rel(r.poisson[1], st.tests.nu(2, 1)) < 2e-3);
  const dem::ExplicitTestResult g =
      dem::run_explicit_test(m, dem::ExplicitTestKind::simple_shear, 3, paper);
  REQUIRE(g.converged);
  CHECK(rel(g.modulus, st.tests.G[0]) < 2e-3);
}

TEST_CASE("Unbonded contacts repel overlapping spheres and conserve momentum",
          "[core][explicit][contacts]") {
  // Two equal spheres overlapping by 2 % of the radius in a large cell, no bonds, no damping:
  // they fly apart with opposite velocities and stop interacting once they separate.
  const double r = 1e-4, rho = 2500.0;
  dem::Cell cell = dem::Cell::cube(20 * r);
  const std::vector<Eigen::Vector3d> x{Eigen::Vector3d(9 * r, 10 * r, 10 * r),
                                       Eigen::Vector3d(10.98 * r, 10 * r, 10 * r)};
  const std::vector<double> radius{r, r};
  const dem::SphereInertia in = dem::solid_sphere_inertia(radius, {rho, rho});
  auto contacts =
      std::make_unique<dem::ContactSet>(radius, std::vector<dem::Bond>{}, 1e11, 2.5, 0.5, 0.2 * r);
  dem::DampingOptions d;
  d.local = 0.0;
  dem::ExplicitIntegrator run(cell, x, radius, {}, in, 1.0, d, std::move(contacts));
  const dem::CriticalTimeStep crit = dem::critical_time_step(run.stiffness_blocks(), in, 0.0);
  run.set_inertia(in, 0.05 * crit.critical);  // resolve the contact in tens of steps
  run.compute_forces(true);
  REQUIRE(run.measurement().active_contacts == 1);
  CHECK(run.measurement().stress(0, 0) < 0.0);  // compressive contact force
  for (int k = 0; k < 2000; ++k) {
    run.compute_forces(false);
    run.advance(Eigen::Matrix3d::Zero());
  }
  run.compute_forces(true);
  const auto& v = run.velocities();
  const double gap = (run.frames()[1].x - run.frames()[0].x).norm() - 2 * r;
  CHECK(gap > 0.0);
  CHECK(run.measurement().active_contacts == 0);
  CHECK(v[0].x() < 0.0);
  CHECK(v[1].x() > 0.0);
  CHECK_THAT(v[0].x() + v[1].x(), WithinAbs(0.0, 1e-12 * std::abs(v[1].x())));
  // All the stored energy went into motion: 1/2 k delta^2 = m v^2 (two spheres).
  const double k_n = 1e11 * dem::kPi * r * r / (2 * r);
  const double delta = 0.02 * r;
  CHECK_THAT(in.mass[0] * v[1].squaredNorm(), WithinRel(0.5 * k_n * delta * delta, 1e-2));
}

TEST_CASE("Compressing an unbonded packing gives compressive stress without interpenetration",
          "[core][explicit][contacts]") {
  // A granular packing with no bond at all: only the unbonded contacts resist. 2.5 % isotropic
  // compression at a constant rate from packing fraction 0.62 jams it (random close packing is
  // ~0.64); the spheres then press on each other (mean stress ~ -2 GPa for E_c = 1e11 Pa) with
  // overlaps that stay a fraction of the radius: none passes through another.
  dem::PackingSpec spec;
  spec.particles = 400;
  spec.seed = 12;
  const dem::Packing p = dem::generate_packing(spec);
  const double r = dem::mean_radius(p);
  const dem::SphereInertia in =
      dem::solid_sphere_inertia(p.radius, std::vector<double>(p.x.size(), 2500.0));
  auto contacts = std::make_unique<dem::ContactSet>(p.radius, std::vector<dem::Bond>{}, 1e11, 2.5,
                                                    0.3, 0.2 * r);
  dem::DampingOptions d;  // PFC local damping 0.7
  dem::ExplicitIntegrator run(p.cell, p.x, p.radius, {}, in, 1.0, d, std::move(contacts));
  const dem::CriticalTimeStep crit = dem::critical_time_step(run.stiffness_blocks(), in, d.local);
  run.set_inertia(in, 0.5 * crit.critical);
  const int steps = 6000;
  const Eigen::Matrix3d L = Eigen::Matrix3d::Identity() * (std::log(0.975) / (steps * run.dt()));
  for (int k = 0; k < steps; ++k) {
    run.compute_forces(false);
    run.advance(L);
  }
  for (int k = 0; k < 1000; ++k) {
    run.compute_forces(false);
    run.advance(Eigen::Matrix3d::Zero());
  }
  run.compute_forces(true);
  const Eigen::Matrix3d sigma = run.measurement().stress;
  INFO("stress\n"
       << sigma << "\nactive contacts " << run.measurement().active_contacts << ", max overlap "
       << run.contacts()->max_overlap() / r << " r, rebuilds " << run.contact_rebuilds());
  CHECK(sigma.trace() < 0.0);
  CHECK(sigma(0, 0) < 0.0);
  CHECK(sigma(1, 1) < 0.0);
  CHECK(sigma(2, 2) < 0.0);
  CHECK(run.measurement().active_contacts > p.x.size());  // mean coordination above 2
  CHECK(run.contacts()->max_overlap() < 0.25 * r);
  CHECK(run.contact_rebuilds() >= 1);
  // Started at half the bound, the step never needed reducing.
  CHECK(run.time_step_reductions() == 0);
}

TEST_CASE("Explicit results are identical for one and two threads", "[core][explicit][parallel]") {
#ifdef _OPENMP
  const dem::Sample s = random_sample(600, 7);
  dem::ExplicitOptions o;
  o.record_history = true;
  o.contacts.enabled = true;  // the contact sweep too
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    dem::ExplicitModel m = dem::build_explicit_model(s, o);
    return dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, 1, o);
  };
  const int before = omp_get_max_threads();
  const dem::ExplicitTestResult one = run(1);
  const dem::ExplicitTestResult two = run(2);
  omp_set_num_threads(before);
  REQUIRE(one.history.size() == two.history.size());
  for (std::size_t k = 0; k < one.history.size(); ++k) {
    CHECK(one.history[k].stress == two.history[k].stress);
    CHECK(one.history[k].strain == two.history[k].strain);
    CHECK(one.history[k].unbalanced_force_ratio == two.history[k].unbalanced_force_ratio);
  }
  CHECK(one.modulus == two.modulus);
#else
  SUCCEED("built without OpenMP");
#endif
}

TEST_CASE("The auto solver choice takes the static path for small-strain bonded networks",
          "[core][explicit][solver]") {
  dem::ExplicitOptions o;
  CHECK_FALSE(dem::choose_solver_path(dem::SolverType::automatic, o).is_explicit);
  CHECK_FALSE(dem::choose_solver_path(dem::SolverType::static_equilibrium, o).is_explicit);
  CHECK(dem::choose_solver_path(dem::SolverType::explicit_dem, o).is_explicit);
  o.contacts.enabled = true;
  const dem::SolverPath contacts = dem::choose_solver_path(dem::SolverType::automatic, o);
  CHECK(contacts.is_explicit);
  CHECK(contacts.why.find("contacts") != std::string::npos);
  o.contacts.enabled = false;
  o.strain = 0.01;
  CHECK(dem::choose_solver_path(dem::SolverType::automatic, o).is_explicit);
}

TEST_CASE("Solver types round-trip through their scene names; others are refused naming them",
          "[core][explicit][solver]") {
  for (dem::SolverType type : dem::kAllSolverTypes) {
    CHECK(dem::solver_type_from_string(dem::to_string(type), "solver.type") == type);
  }
  try {
    dem::solver_type_from_string("dynamic", "solver.type");
    FAIL("no error");
  } catch (const dem::InputError& e) {
    CHECK(std::string(e.what()) ==
          "solver.type must be \"static\", \"explicit\" or \"auto\", got \"dynamic\"");
  }
}

TEST_CASE("Explicit options out of range are input errors naming the option",
          "[core][explicit][errors]") {
  auto fails = [](auto change, const std::string& key) {
    dem::ExplicitOptions o;
    change(o);
    try {
      dem::validate(o, "solver");
    } catch (const dem::InputError& e) {
      return std::string(e.what()).find("solver." + key) != std::string::npos;
    }
    return false;
  };
  CHECK(fails([](dem::ExplicitOptions& o) { o.strain = 0.0; }, "strain"));
  CHECK(fails([](dem::ExplicitOptions& o) { o.damping.local = 1.0; }, "local_damping"));
  CHECK(fails([](dem::ExplicitOptions& o) { o.damping.viscous = 3.0; }, "viscous_damping"));
  CHECK(fails([](dem::ExplicitOptions& o) { o.servo_gain = 2.0; }, "servo_gain"));
  CHECK(fails([](dem::ExplicitOptions& o) { o.settle_window = 1; }, "settle_window"));
  CHECK(fails([](dem::ExplicitOptions& o) { o.time_step_safety = 0.0; }, "time_step_safety"));
  CHECK(fails(
      [](dem::ExplicitOptions& o) {
        o.contacts.enabled = true;
        o.contacts.friction = -1.0;
      },
      "contacts.friction"));
  CHECK_THROWS_AS(
      dem::FrameControl(dem::uniaxial_tension(0, 1e-5, 0.0), dem::Matrix6d::Zero(), 0.5),
      std::invalid_argument);
  CHECK_THROWS_AS(dem::FrameControl(dem::pure_strain(0, 1e-5), dem::Matrix6d::Identity(), 0.5, 0),
                  std::invalid_argument);
  CHECK_THROWS_AS(dem::FrameControl(dem::pure_strain(0, 1e-5), dem::Matrix6d::Identity(), 0.5)
                      .velocity_gradient(0, dem::Vector6d::Zero(), 0.0),
                  std::invalid_argument);
  CHECK_THROWS_AS(dem::uniaxial_tension(3, 1e-5, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(dem::simple_shear(1, 1e-5), std::invalid_argument);
  CHECK_THROWS_AS(dem::critical_time_step({dem::Matrix6d::Zero()}, {{1.0}, {1.0}}, 0.7),
                  std::invalid_argument);
}

TEST_CASE("The frame strain is objective and the matrix exponential is exact",
          "[core][explicit][objectivity]") {
  const Eigen::Matrix3d h0 = Eigen::Vector3d(1e-3, 2e-3, 1.5e-3).asDiagonal();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.2, 0.9).normalized()).toRotationMatrix();
  CHECK(dem::frame_strain(R * h0, h0).norm() < 1e-15);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 1) = 2e-5;  // simple shear gamma = 2e-5
  const dem::Vector6d e = dem::frame_strain(R * F * h0, h0);
  // Rounding of R^T R = I (~1e-16) relative to the strains 2e-5 and 2e-10.
  CHECK_THAT(e[5], WithinRel(2e-5, 1e-10));
  CHECK_THAT(e[1], WithinRel(0.5 * 4e-10, 1e-5));
  // exp of a skew matrix is the rotation; exp(diag) the exponentials.
  const Eigen::Vector3d w(0.4, -1.2, 2.0);
  CHECK((dem::matrix_exponential(dem::cross_matrix(w)) -
         Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix())
            .norm() < 1e-14);
  const Eigen::Matrix3d D = Eigen::Vector3d(0.1, -3.0, 5.0).asDiagonal();
  const Eigen::Matrix3d expD = dem::matrix_exponential(D);
  CHECK_THAT(expD(2, 2), WithinRel(std::exp(5.0), 1e-13));
  CHECK_THAT(expD(1, 1), WithinRel(std::exp(-3.0), 1e-12));
}

TEST_CASE("Scenes choose the solver and carry the explicit options", "[core][explicit][scene]") {
  const std::string head = R"({"format": "dempc-scene", "version": 1, "units": "SI",
    "packing": {"particles": 100}, "materials": {"glass": {"E_star": 1e11, "K_star": 5.6}},
    "matrix": "glass", "solver": )";
  auto parse = [&](const std::string& solver) {
    return dem::parse_scene(head + solver + "}", "scene.json", ".");
  };
  const dem::Scene plain =
      dem::parse_scene(head.substr(0, head.rfind(',')) + "}", "scene.json", ".");
  CHECK(plain.solver_type == dem::SolverType::static_equilibrium);
  const dem::Scene e = parse(R"({"type": "explicit", "tests": "cubic", "strain": 2e-5,
      "ramp_steps": 10, "local_damping": 0.5, "viscous_damping": 0.1, "density_scaling": false,
      "density": 3950, "time_step_policy": "refuse", "lateral_stress": -1e5,
      "settle_tolerance": 1e-6, "contacts": {"friction": 0.2}})");
  CHECK(e.solver_type == dem::SolverType::explicit_dem);
  const dem::ExplicitOptions& o = e.explicit_solver;
  CHECK(o.tests == dem::ExplicitTests::cubic);
  CHECK(o.strain == 2e-5);
  CHECK(o.ramp_steps == 10);
  CHECK(o.damping.local == 0.5);
  CHECK(o.damping.viscous == 0.1);
  CHECK_FALSE(o.density_scaling);
  CHECK(o.density == 3950);
  CHECK(o.refuse_unstable_time_step);
  CHECK(o.lateral_stress == -1e5);
  CHECK(o.settle_tolerance == 1e-6);
  CHECK(o.contacts.enabled);
  CHECK(o.contacts.friction == 0.2);
  const dem::Scene a = parse(R"({"type": "auto", "tolerance": 1e-7, "strain": 1e-4})");
  CHECK(a.solver_type == dem::SolverType::automatic);
  CHECK(a.solver.tolerance == 1e-7);
  CHECK(a.explicit_solver.strain == 1e-4);
  CHECK_FALSE(dem::choose_solver_path(a.solver_type, a.explicit_solver).is_explicit);

  auto refused = [&](const std::string& solver, const std::string& key) {
    try {
      parse(solver);
    } catch (const dem::InputError& err) {
      INFO(err.what());
      return std::string(err.what()).find(key) != std::string::npos;
    }
    return false;
  };
  CHECK(refused(R"({"type": "dynamic"})", "solver.type"));
  CHECK(refused(R"({"type": "static", "local_damping": 0.7})", "solver.local_damping"));
  CHECK(refused(R"({"type": "explicit", "tolerance": 1e-6})", "solver.tolerance"));
  CHECK(refused(R"({"type": "explicit", "tests": "all"})", "solver.tests"));
  CHECK(refused(R"({"type": "explicit", "local_damping": 1.5})", "solver.local_damping"));
  CHECK(refused(R"({"type": "explicit", "time_step_policy": "maybe"})", "solver.time_step_policy"));
  CHECK(
      refused(R"({"type": "explicit", "contacts": {"friction": -1}})", "solver.contacts.friction"));
  CHECK(refused(R"({"type": "explicit", "contacts": {"mu": 0.5}})", "solver.contacts.mu"));
}

TEST_CASE("Extreme damping, time step and servo gain values are refused naming field and range",
          "[core][explicit][errors][stress]") {
  // Each bad value must give an InputError whose text names the option and its allowed range;
  // NaN and infinities included (JSON cannot carry them, the API can).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* key;
    const char* range;
    double value;
  };
  const Case cases[] = {
      {"local_damping", "[0, 0.999]", -0.1}, {"local_damping", "[0, 0.999]", 1.0},
      {"local_damping", "[0, 0.999]", 1.5},  {"local_damping", "[0, 0.999]", nan},
      {"local_damping", "[0, 0.999]", inf},  {"local_damping", "[0, 0.999]", -inf},
      {"viscous_damping", "[0, 1]", -1e-3},  {"viscous_damping", "[0, 1]", 1.5},
      {"viscous_damping", "[0, 1]", nan},    {"viscous_damping", "[0, 1]", inf},
      {"time_step", ">= 0 s", -1e-9},        {"time_step", ">= 0 s", nan},
      {"time_step", ">= 0 s", inf},          {"time_step_safety", "(0, 1]", 1.5},
      {"time_step_safety", "(0, 1]", nan},   {"servo_gain", "(0, 1]", 0.0},
      {"servo_gain", "(0, 1]", -0.5},        {"servo_gain", "(0, 1]", 1.5},
      {"servo_gain", "(0, 1]", nan},         {"servo_gain", "(0, 1]", inf},
  };
  int refused = 0;
  for (const Case& c : cases) {
    dem::ExplicitOptions o;
    const std::string key = c.key;
    if (key == "local_damping") o.damping.local = c.value;
    if (key == "viscous_damping") o.damping.viscous = c.value;
    if (key == "time_step") o.time_step = c.value;
    if (key == "time_step_safety") o.time_step_safety = c.value;
    if (key == "servo_gain") o.servo_gain = c.value;
    INFO(key << " = " << c.value);
    try {
      dem::validate(o, "solver");
      FAIL("accepted");
    } catch (const dem::InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains("solver." + key) && Catch::Contains(c.range));
      ++refused;
    }
  }
  CHECK(refused == static_cast<int>(std::size(cases)));
  // The lower-level constructors keep their own preconditions.
  const dem::Sample s = random_sample(200, 7);
  const dem::SphereInertia in =
      dem::solid_sphere_inertia(s.packing.radius, std::vector<double>(s.packing.x.size(), 2500.0));
  for (double local : {-0.1, 1.0, nan}) {
    dem::DampingOptions d;
    d.local = local;
    CHECK_THROWS_AS(dem::ExplicitIntegrator(s.packing.cell, s.packing.x, s.packing.radius,
                                            bonds_of(s), in, 1e-9, d),
                    std::invalid_argument);
  }
}

TEST_CASE("A time step above the stable limit is stopped as a divergence before it overflows",
          "[core][explicit][stress]") {
  // The options cannot ask for an unstable step (it is reduced or refused), so force one into a
  // built model: 2x the critical step of the masses in use. The energy guard must stop the test
  // with a NumericalError naming the time step, not after the numbers overflow (whose message is
  // "not finite") and never with a result.
  const dem::Sample s = random_sample(300, 2);
  dem::ExplicitOptions o;
  dem::ExplicitModel m = dem::build_explicit_model(s, o);
  const dem::ExplicitTestResult stable =
      dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, 0, o);
  CHECK(stable.converged);
  m.integrator->set_inertia(m.integrator->inertia(), 2.0 * m.scaled.critical);
  try {
    dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, 0, o);
    FAIL("an unstable step gave a result");
  } catch (const dem::NumericalError& e) {
    CHECK_THAT(e.what(), Catch::Contains("diverged") && Catch::Contains("time step"));
  }
}

TEST_CASE(
    "A servo gain too high for the stiffness is stopped as a runaway, the largest allowed "
    "one converges",
    "[core][explicit][servo][stress]") {
  const dem::Sample s = random_sample(300, 2);
  dem::ExplicitOptions o;
  o.servo_gain = 1.0;  // the largest allowed: stable by construction (A bounds the response)
  dem::ExplicitModel m = dem::build_explicit_model(s, o);
  const dem::ExplicitTestResult r =
      dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, 0, o);
  INFO(r.stop);
  CHECK(r.converged);
  dem::StaticSolverOptions so;
  so.tolerance = 1e-10;
  const dem::Homogenization st = dem::homogenize(s, so);
  CHECK(rel(r.modulus, st.tests.E[0]) < 2e-3);
  // A stiffness estimate 50x too soft makes the effective gain 50: the lateral strains oscillate
  // with growing amplitude. The guard must stop it naming the servo gain.
  m.affine *= 0.02;
  try {
    dem::run_explicit_test(m, dem::ExplicitTestKind::uniaxial_tension, 0, o);
    FAIL("a runaway servo gave a result");
  } catch (const dem::NumericalError& e) {
    CHECK_THAT(e.what(), Catch::Contains("diverged") && Catch::Contains("servo_gain"));
  }
}
