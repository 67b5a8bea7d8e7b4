// Numerical stress tests of the static path: extreme parameters give the right answer or a clear
// refusal, never NaN or a silently wrong number.
#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "core/homogenisation.hpp"
#include "core/packing_generator.hpp"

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

dem::Homogenisation run(const dem::Packing& p, const dem::BondMaterial& m, double tol = 1e-10) {
  dem::Sample s;
  s.packing = p;
  s.phase.assign(p.x.size(), 0);
  s.materials = {m};
  dem::StaticSolverOptions o;
  o.tolerance = tol;
  return dem::homogenise(s, o);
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

}  // namespace

TEST_CASE("Scaling every length by 1e-6 or 1e3 leaves C unchanged", "[core][stress][scaling]") {
  // k_n A scales with length and V with length cubed, so C = sum k_n A l (x) l / V is scale free.
  const dem::Homogenisation ref = run(small_packing(), {1e11, 5.6, 1.0});
  for (double scale : {1e-6, 1e3}) {
    dem::Packing p = small_packing();
    p.cell = dem::Cell(p.cell.h() * scale);
    for (auto& x : p.x) x *= scale;
    for (auto& r : p.radius) r *= scale;
    const dem::Homogenisation h = run(p, {1e11, 5.6, 1.0});
    INFO("scale " << scale);
    CHECK(h.bonds == ref.bonds);
    CHECK(max_rel_diff(h.solution.C, ref.solution.C) < 1e-9);
  }
}

TEST_CASE("A rotated cell gives the rotated stiffness tensor", "[core][stress][invariance]") {
  const dem::Homogenisation ref = run(small_packing(), {1e11, 5.6, 1.0});
  const Eigen::Matrix3d Q =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  dem::Packing p = small_packing();
  p.cell = dem::Cell(Q * p.cell.h());
  for (auto& x : p.x) x = Q * x;
  const dem::Homogenisation h = run(p, {1e11, 5.6, 1.0});
  CHECK(h.bonds == ref.bonds);
  CHECK(max_rel_diff(h.solution.C, rotate_voigt(ref.solution.C, Q)) < 1e-8);
}

TEST_CASE("Permuting the sphere order leaves C unchanged", "[core][stress][invariance]") {
  const dem::Homogenisation ref = run(small_packing(), {1e11, 5.6, 1.0});
  dem::Packing p = small_packing();
  std::vector<std::size_t> order(p.x.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(42));
  dem::Packing q = p;
  for (std::size_t k = 0; k < order.size(); ++k) {
    q.x[k] = p.x[order[k]];
    q.radius[k] = p.radius[order[k]];
  }
  const dem::Homogenisation h = run(q, {1e11, 5.6, 1.0});
  CHECK(h.bonds == ref.bonds);
  CHECK(max_rel_diff(h.solution.C, ref.solution.C) < 1e-9);
}

TEST_CASE("K* from 1 to 1000 gives finite, converged, positive-definite stiffness",
          "[core][stress]") {
  double previous_nu = -1.0;
  for (double K : {1.0, 3.0, 10.0, 100.0, 1000.0}) {
    const dem::Homogenisation h = run(small_packing(), {1e11, K, 1.0}, 1e-6);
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
  const dem::Homogenisation tiny = run(dem::generate_packing(spec), {1e11, 5.6, 1.0}, 1e-8);
  CHECK(tiny.solution.converged);
  CHECK(tiny.solution.C.allFinite());
  spec.particles = 1000;
  spec.radius_ratio = 5.0;
  const dem::Homogenisation wide = run(dem::generate_packing(spec), {1e11, 5.6, 1.0}, 1e-8);
  CHECK(wide.solution.converged);
  CHECK(wide.isotropic.nu > 0.0);
  // A gap too small to connect anything is refused with the key named, not solved to zeros.
  dem::Sample s;
  s.packing = dem::generate_packing(spec);
  for (double& r : s.packing.radius) r *= 0.3;
  s.phase.assign(s.packing.x.size(), 0);
  s.materials = {{1e11, 5.6, 1.0}};
  s.bonding.gap_ratio = 0.01;
  CHECK_THROWS_WITH(dem::homogenise(s, {}), Catch::Contains("gap_ratio"));
}

TEST_CASE("Rattlers are excluded and counted without harming the solve", "[core][stress]") {
  dem::Packing p = small_packing();
  // Shrink three spheres so they touch nothing: they become rattlers.
  for (std::size_t k : {10, 200, 600}) p.radius[k] *= 0.2;
  const dem::Homogenisation h = run(p, {1e11, 5.6, 1.0}, 1e-8);
  CHECK(h.topology.rattlers >= 3);
  CHECK(h.topology.loaded_spheres + h.topology.rattlers + h.topology.floating_spheres ==
        p.x.size());
  CHECK(h.solution.converged);
}
