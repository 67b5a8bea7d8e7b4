// Numerical stress tests of the static path: extreme parameters give the right answer or a clear
// refusal, never NaN or a silently wrong number.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "core/network/topology.hpp"
#include "core/packing/generator.hpp"
#include "core/rve/builder.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/homogenization.hpp"

namespace {

const dem::Packing& small_packing() {
  static const dem::Packing p = [] {
    dem::PackingSpec spec;
    spec.particles = 1000;
    spec.seed = 5;
    return dem::generate_packing(spec);
  }();
  return p;
}

dem::Homogenization run(const dem::Packing& p, const dem::BondMaterial& m, double tol = 1e-10) {
  dem::Sample s;
  s.packing = p;
  s.phase.assign(p.x.size(), 0);
  s.materials = {m};
  dem::StaticSolverOptions o;
  o.tolerance = tol;
  return dem::homogenize(s, o);
}

double max_rel_diff(const dem::Matrix6d& a, const dem::Matrix6d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// Voigt stiffness rotation C' = M C M^T for x' = Q x (engineering shear strains).
dem::Matrix6d rotate_voigt(const dem::Matrix6d& C, const Eigen::Matrix3d& Q) {
  const int a[6] = {0, 1, 2, 1, 0, 0}, b[6] = {0, 1, 2, 2, 2, 1};
  dem::Matrix6d M;
  for (int I = 0; I < 6; ++I)
    for (int J = 0; J < 6; ++J) {
      const double direct = Q(a[I], a[J]) * Q(b[I], b[J]);
      const double swapped = Q(a[I], b[J]) * Q(b[I], a[J]);
      M(I, J) = (J < 3) ? direct : direct + swapped;
    }
  return M * C * M.transpose();
}

// Smallest eigenvalue of the symmetric part of A, relative to the largest |entry| of `scale`:
// >= -eps means A >= 0 in the positive semi-definite order up to rounding eps.
double min_relative_eigenvalue(const dem::Matrix6d& A, const dem::Matrix6d& scale) {
  const dem::Matrix6d sym = 0.5 * (A + A.transpose());
  return Eigen::SelfAdjointEigenSolver<dem::Matrix6d>(sym).eigenvalues().minCoeff() /
         scale.cwiseAbs().maxCoeff();
}

// The RVE packing of the contrast and porosity tests: 1500 spheres, 4 FCC inclusion sites.
const dem::Packing& rve_packing() {
  static const dem::Packing p = [] {
    dem::PackingSpec spec;
    spec.particles = 1500;
    spec.seed = 11;
    return dem::generate_packing(spec);
  }();
  return p;
}

const std::vector<dem::Bond>& rve_base_bonds() {
  static const std::vector<dem::Bond> b =
      dem::build_bonds(rve_packing(), std::vector<int>(rve_packing().x.size(), 0),
                       {dem::BondMaterial{}}, dem::BondingOptions{});
  return b;
}

// Solves an RVE network; `sample.phase` follows the network.
dem::Homogenization solve_network(const dem::RveNetwork& rve, double tol) {
  dem::Sample s;
  s.packing = rve_packing();
  s.phase = rve.phase;
  dem::StaticSolverOptions o;
  o.tolerance = tol;
  return dem::homogenize(s, rve.bonds, o);
}

// Affine (Voigt-type) stiffness of a network: the energy of the uniform strain field, an upper
// bound on C in the positive semi-definite order (minimum potential energy).
dem::Matrix6d affine_of(const std::vector<dem::Bond>& bonds) {
  const dem::Packing& p = rve_packing();
  const dem::NetworkTopology t = dem::analyse_topology(p.x.size(), bonds);
  return dem::BondOperator(p.cell, p.x, p.radius, bonds, t).affine_stiffness();
}

// A stiffness is usable: finite, converged, symmetric and positive definite.
void check_usable(const dem::StaticSolution& s) {
  CHECK(s.converged);
  REQUIRE(s.C.allFinite());
  CHECK((s.C - s.C.transpose()).cwiseAbs().maxCoeff() == 0.0);  // symmetrised
  CHECK(s.asymmetry < 1e-6);  // the raw Love-Weber/energy tensor was symmetric already
  CHECK(min_relative_eigenvalue(s.C, s.C) > 0.0);
}

}  // namespace

TEST_CASE("Scaling every length by 1e-6 or 1e3 leaves C unchanged", "[core][stress][scaling]") {
  // k_n A scales with length and V with length cubed, so C = sum k_n A l (x) l / V is scale free.
  const dem::Homogenization ref = run(small_packing(), {1e11, 5.6, 1.0});
  for (double scale : {1e-6, 1e3}) {
    dem::Packing p = small_packing();
    p.cell = dem::Cell(p.cell.h() * scale);
    for (auto& x : p.x) x *= scale;
    for (auto& r : p.radius) r *= scale;
    const dem::Homogenization h = run(p, {1e11, 5.6, 1.0});
    INFO("scale " << scale);
    CHECK(h.bonds == ref.bonds);
    CHECK(max_rel_diff(h.solution.C, ref.solution.C) < 1e-9);
  }
}

TEST_CASE("A rotated cell gives the rotated stiffness tensor", "[core][stress][invariance]") {
  const dem::Homogenization ref = run(small_packing(), {1e11, 5.6, 1.0});
  const Eigen::Matrix3d Q =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  dem::Packing p = small_packing();
  p.cell = dem::Cell(Q * p.cell.h());
  for (auto& x : p.x) x = Q * x;
  const dem::Homogenization h = run(p, {1e11, 5.6, 1.0});
  CHECK(h.bonds == ref.bonds);
  CHECK(max_rel_diff(h.solution.C, rotate_voigt(ref.solution.C, Q)) < 1e-8);
}

TEST_CASE("Permuting the sphere order leaves C unchanged", "[core][stress][invariance]") {
  const dem::Homogenization ref = run(small_packing(), {1e11, 5.6, 1.0});
  dem::Packing p = small_packing();
  std::vector<std::size_t> order(p.x.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(42));
  dem::Packing q = p;
  for (std::size_t k = 0; k < order.size(); ++k) {
    q.x[k] = p.x[order[k]];
    q.radius[k] = p.radius[order[k]];
  }
  const dem::Homogenization h = run(q, {1e11, 5.6, 1.0});
  CHECK(h.bonds == ref.bonds);
  CHECK(max_rel_diff(h.solution.C, ref.solution.C) < 1e-9);
}

TEST_CASE("K* from 1 to 1000 gives finite, converged, positive-definite stiffness",
          "[core][stress]") {
  double previous_nu = -1.0;
  for (double K : {1.0, 3.0, 10.0, 100.0, 1000.0}) {
    const dem::Homogenization h = run(small_packing(), {1e11, K, 1.0}, 1e-6);
    INFO("K* = " << K << ", nu = " << h.isotropic.nu);
    CHECK(h.solution.converged);
    CHECK(h.solution.C.allFinite());
    const Eigen::SelfAdjointEigenSolver<dem::Matrix6d> eig(h.solution.C);
    CHECK(eig.eigenvalues().minCoeff() > 0.0);
    CHECK(h.isotropic.nu > previous_nu);  // nu grows with K* (shear stiffness falls)
    CHECK(h.isotropic.nu < 0.5);
    previous_nu = h.isotropic.nu;
  }
}

TEST_CASE("Tiny and wide-radius cells are solved or refused clearly", "[core][stress]") {
  dem::PackingSpec spec;
  spec.particles = 50;
  spec.seed = 9;
  const dem::Homogenization tiny = run(dem::generate_packing(spec), {1e11, 5.6, 1.0}, 1e-8);
  CHECK(tiny.solution.converged);
  CHECK(tiny.solution.C.allFinite());
  spec.particles = 1000;
  spec.radius_ratio = 5.0;
  const dem::Homogenization wide = run(dem::generate_packing(spec), {1e11, 5.6, 1.0}, 1e-8);
  CHECK(wide.solution.converged);
  CHECK(wide.isotropic.nu > 0.0);
  // A gap too small to connect anything is refused with the gap named, not solved to zeros.
  dem::Sample s;
  s.packing = dem::generate_packing(spec);
  for (double& r : s.packing.radius) r *= 0.3;
  s.phase.assign(s.packing.x.size(), 0);
  s.materials = {{1e11, 5.6, 1.0}};
  s.bonding.gap_ratio = 0.01;
  CHECK_THROWS_WITH(dem::homogenize(s, {}), Catch::Contains("gap ratio = 0.01 bonds nothing"));
}

TEST_CASE("Rattlers are excluded and counted without harming the solve", "[core][stress]") {
  dem::Packing p = small_packing();
  // Shrink three spheres so they touch nothing: they become rattlers.
  for (std::size_t k : {10, 200, 600}) p.radius[k] *= 0.2;
  const dem::Homogenization h = run(p, {1e11, 5.6, 1.0}, 1e-8);
  CHECK(h.topology.rattlers >= 3);
  CHECK(h.topology.loaded_spheres + h.topology.rattlers + h.topology.floating_spheres ==
        p.x.size());
  CHECK(h.solution.converged);
}

TEST_CASE("Inclusions 1e6 times stiffer: finite, SPD C between the network bounds, honest error",
          "[core][stress][contrast]") {
  // Every RVE bond is at least the matrix bond (series interface rule, equal K*), so by minimum
  // potential energy C_matrix <= C_rve <= C_affine(rve) in the positive semi-definite order, and
  // C_rve grows with the contrast towards the rigid-inclusion limit: C(1e6) - C(1e4) >= 0 and of
  // order 1e-4 of C. The solver's error estimate must bound the true error (a 1e-12 solve).
  const dem::Packing& p = rve_packing();
  dem::InclusionSpec spec;
  spec.fraction = 0.3;
  const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
  const dem::BondMaterial glass{1.0e11, 5.6, 1.0};
  auto network = [&](double ratio) {
    return dem::build_rve_network(p, rve_base_bonds(), inc, spec,
                                  {glass, {ratio * glass.E_star, glass.K_star, 1.0}}, {});
  };
  const dem::Homogenization matrix = solve_network(network(1.0), 1e-10);
  const dem::RveNetwork stiff = network(1e6);
  const dem::Homogenization h = solve_network(stiff, 1e-5);
  const dem::Homogenization tight = solve_network(stiff, 1e-12);
  const dem::Homogenization h4 = solve_network(network(1e4), 1e-12);
  INFO("iterations " << h.solution.iterations << " (1e-5), " << tight.solution.iterations
                     << " (1e-12); estimated error " << h.solution.estimated_error);
  check_usable(h.solution);
  check_usable(tight.solution);
  const double true_error = max_rel_diff(h.solution.C, tight.solution.C);
  INFO("true error " << true_error);
  CHECK(true_error <= h.solution.estimated_error);
  CHECK(min_relative_eigenvalue(tight.solution.C - matrix.solution.C, tight.solution.C) > -1e-9);
  CHECK(min_relative_eigenvalue(affine_of(stiff.bonds) - tight.solution.C, tight.solution.C) >
        -1e-9);
  CHECK(min_relative_eigenvalue(tight.solution.C - h4.solution.C, tight.solution.C) > -1e-9);
  CHECK(max_rel_diff(tight.solution.C, h4.solution.C) < 1e-2);
  // Rigid inclusions stiffen the cell markedly (HS- for rigid spheres at 30 %: E x ~1.7).
  CHECK(tight.isotropic.E > 1.3 * matrix.isotropic.E);
  CHECK(tight.isotropic.E < 10.0 * matrix.isotropic.E);
}

TEST_CASE("Inclusions 1e6 times softer: finite, SPD C between the pore and matrix networks",
          "[core][stress][contrast]") {
  // Every RVE bond is at most the matrix bond and at least zero, so
  // C_pores <= C_rve <= C_matrix, where C_pores drops every bond that touches an inclusion
  // sphere; as the contrast grows C_rve falls to C_pores, within O(1e-6) here.
  const dem::Packing& p = rve_packing();
  dem::InclusionSpec spec;
  spec.fraction = 0.3;
  const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
  const dem::BondMaterial glass{1.0e11, 5.6, 1.0};
  const dem::RveNetwork soft = dem::build_rve_network(
      p, rve_base_bonds(), inc, spec, {glass, {1e-6 * glass.E_star, glass.K_star, 1.0}}, {});
  const dem::RveNetwork same =
      dem::build_rve_network(p, rve_base_bonds(), inc, spec, {glass, glass}, {});
  dem::RveNetwork holes = soft;
  holes.bonds.clear();
  for (std::size_t b = 0; b < soft.bonds.size(); ++b)
    if (soft.bond_class[b] == dem::BondClass::matrix) holes.bonds.push_back(soft.bonds[b]);
  const dem::Homogenization matrix = solve_network(same, 1e-10);
  const dem::Homogenization pores = solve_network(holes, 1e-12);
  const dem::Homogenization h = solve_network(soft, 1e-5);
  const dem::Homogenization tight = solve_network(soft, 1e-12);
  INFO("iterations " << h.solution.iterations << " (1e-5), " << tight.solution.iterations
                     << " (1e-12); estimated error " << h.solution.estimated_error);
  check_usable(h.solution);
  check_usable(tight.solution);
  const double true_error = max_rel_diff(h.solution.C, tight.solution.C);
  INFO("true error " << true_error);
  CHECK(true_error <= h.solution.estimated_error);
  CHECK(min_relative_eigenvalue(matrix.solution.C - tight.solution.C, matrix.solution.C) > -1e-9);
  CHECK(min_relative_eigenvalue(tight.solution.C - pores.solution.C, tight.solution.C) > -1e-9);
  CHECK(max_rel_diff(tight.solution.C, pores.solution.C) < 1e-4);
  CHECK(tight.isotropic.E < 0.8 * matrix.isotropic.E);
}

TEST_CASE("Porosity up to 74 %: a correct, monotone answer with fragments counted, or a refusal",
          "[core][stress][porosity]") {
  // FCC pores on the same sites, growing: every bond's kept fraction (segment rule) or presence
  // (centre rule) can only fall, so C falls in the positive semi-definite order. Once the pores
  // leave no spanning network the build must refuse naming it, and never answer after that.
  // With 27 unit cells of pores (108 pores, channels a few spheres wide) the centre rule cuts the
  // network into fragments near close packing and loses percolation at 74 %.
  const dem::Packing& p = rve_packing();
  const dem::BondMaterial glass{1.0e11, 5.6, 1.0};
  const std::size_t base_rattlers = dem::analyse_topology(p.x.size(), rve_base_bonds()).rattlers;
  struct Series {
    dem::PoreRule rule;
    int cells;
    bool must_refuse;
  };
  int tried = 0, answered = 0, refused_total = 0;
  for (const Series& series :
       {Series{dem::PoreRule::segment, 1, false}, Series{dem::PoreRule::centre, 1, false},
        Series{dem::PoreRule::centre, 3, true}}) {
    dem::Matrix6d previous =
        solve_network(dem::build_rve_network(p, rve_base_bonds(), {}, {}, {glass, glass}, {}),
                      1e-10)
            .solution.C;
    bool refused = false;
    for (double f : {0.3, 0.55, 0.7, 0.74}) {
      INFO("pore rule " << dem::to_string(series.rule) << ", " << series.cells
                        << " cells per edge, fraction " << f);
      dem::InclusionSpec spec;
      spec.kind = dem::InclusionKind::pore;
      spec.fraction = f;
      spec.cells = series.cells;
      const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
      dem::RveRules rules;
      rules.pore = series.rule;
      ++tried;
      try {
        const dem::RveNetwork rve =
            dem::build_rve_network(p, rve_base_bonds(), inc, spec, {glass}, rules);
        const dem::Homogenization h = solve_network(rve, 1e-5);
        const dem::Homogenization tight = solve_network(rve, 1e-10);
        CHECK_FALSE(refused);  // percolation, once lost, does not come back
        check_usable(h.solution);
        check_usable(tight.solution);
        // The contract is the tolerance; the estimate (a geometric-tail extrapolation) must be
        // right to within a factor 2 (measured here: within 1.2).
        const double true_error = max_rel_diff(h.solution.C, tight.solution.C);
        CHECK(true_error <= 1e-5);
        CHECK(true_error <= 2.0 * h.solution.estimated_error);
        // Book-keeping: every sphere is loaded, a base rattler, a pore sphere or a fragment.
        CHECK(h.topology.floating_spheres == 0);
        CHECK(h.topology.rattlers == base_rattlers + rve.pore_spheres + rve.fragment_spheres);
        CHECK(h.topology.loaded_spheres + h.topology.rattlers == p.x.size());
        CHECK(min_relative_eigenvalue(previous - tight.solution.C, previous) > -1e-9);
        previous = tight.solution.C;
        ++answered;
      } catch (const dem::InputError& e) {
        CHECK_THAT(e.what(), Catch::Contains("no bonded network spanning"));
        refused = true;
        ++refused_total;
      } catch (const dem::NumericalError& e) {
        CHECK_THAT(e.what(), Catch::Contains("does not span"));
        refused = true;
        ++refused_total;
      }
    }
    CHECK(refused == series.must_refuse);
  }
  CHECK(tried == 12);
  CHECK(answered + refused_total == tried);
  CHECK(answered >= 9);
}

TEST_CASE("Near-isostatic networks and K* = 1e4: SPD C and an honest error estimate",
          "[core][stress][isostatic]") {
  // The calibrator's edges: K* = 1e4 (k_s = 1e-4 k_n, nearly a central-force network) on a
  // network whose coordination falls towards Z = 6, where a central-force network loses its
  // rigidity and E/E* vanishes; and K* = 0.2 (shear 5 times stiffer than normal). Inside the
  // calibrator's edge (Z >= 6.5) a 1e-5 solve must stay within 1e-5 of a 1e-12 solve. Its error
  // estimate (the geometric tail of the CG energy decreases) reads low as CG slows down: true /
  // estimated error 0.50, 1.25, 1.02, 0.67 for the four such cases here (1000 spheres), at most
  // 0.96 on the bundled 20k packing down to gap 0.05 (Z = 6.65), but 1.74 (true 1.4e-5) at gap
  // 0.03 (Z = 6.33) there: why gaps of Z < 6.5 are refused. The check holds the small cell to
  // its measured 1.3, so any further drift fails.
  struct Case {
    double gap, K_star;
  };
  double previous_E = INFINITY;
  for (const Case c :
       {Case{0.4, 1e4}, Case{0.1, 1e4}, Case{0.05, 1e4}, Case{0.03, 1e4}, Case{0.05, 0.2}}) {
    dem::Sample s;
    s.packing = small_packing();
    s.phase.assign(s.packing.x.size(), 0);
    s.materials = {{1e11, c.K_star, 1.0}};
    s.bonding.gap_ratio = c.gap;
    dem::StaticSolverOptions loose, tight;
    loose.tolerance = 1e-5;
    tight.tolerance = 1e-12;
    const dem::Homogenization h = dem::homogenize(s, loose);
    const dem::Homogenization t = dem::homogenize(s, tight);
    const double true_error = max_rel_diff(h.solution.C, t.solution.C);
    INFO("gap " << c.gap << ", K* " << c.K_star << ": Z = " << t.coordination << ", iterations "
                << h.solution.iterations << " (1e-5), " << t.solution.iterations
                << " (1e-12); true error " << true_error << ", estimated "
                << h.solution.estimated_error << "; nu = " << t.isotropic.nu
                << ", E/E* = " << t.isotropic.E / 1e11);
    check_usable(h.solution);
    check_usable(t.solution);
    if (t.coordination >= 6.5) {
      CHECK(true_error <= loose.tolerance);
      CHECK(true_error <= 1.3 * h.solution.estimated_error);
    }
    CHECK(std::isfinite(t.isotropic.nu));
    if (c.K_star == 1e4) {  // fewer bonds: E falls, towards zero as Z -> 6
      CHECK(t.isotropic.E < previous_E);
      previous_E = t.isotropic.E;
    }
  }
}
