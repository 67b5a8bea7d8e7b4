// The continuum reference solver: laminate closed forms, exactness on an aligned laminate,
// invariances, the continuum tensors of the FCC cells, determinism and bad input.
#include <omp.h>

#include <catch2/catch.hpp>

#include "core/continuum/fft_homogenization.hpp"
#include "core/continuum/reference.hpp"
#include "core/elasticity/voigt.hpp"
#include "core/error.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dem::Matrix6d;

namespace {

const Matrix6d kGlass = dem::isotropic_tensor(78e9, 0.206);
const Matrix6d kAlumina = dem::isotropic_tensor(340e9, 0.24);

double lame_mu(const Matrix6d& C) { return C(3, 3); }
double p_wave(const Matrix6d& C) { return C(0, 0); }

// Layers normal to x: voxels with i < n/2 are phase 1, the others phase 0.
dem::VoxelMaterials layered(int n, const Matrix6d& a, const Matrix6d& b) {
  dem::VoxelMaterials v;
  v.resolution = n;
  v.edge = 1.0;
  v.stiffness = {dem::voigt_to_mandel(b), dem::voigt_to_mandel(a)};
  v.material.resize(static_cast<std::size_t>(n) * n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) v.material[(i * n + j) * n + k] = i < n / 2 ? 1 : 0;
  return v;
}

dem::Inclusions fcc(double fraction, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  dem::InclusionSpec spec;
  spec.fraction = fraction;
  spec.offset = offset;
  return dem::place_inclusions(dem::Cell::cube(1.0), spec);
}

Eigen::Vector3d cubic(const Matrix6d& C) { return {C(0, 0), C(0, 1), C(3, 3)}; }

}  // namespace

TEST_CASE("Laminate stiffness: the closed forms of layers normal to x", "[fft]") {
  const double f = 0.3;
  const Matrix6d L = dem::mandel_to_voigt(dem::laminate_stiffness(
      dem::voigt_to_mandel(kAlumina), dem::voigt_to_mandel(kGlass), f, Eigen::Vector3d::UnitX()));
  // Across the layers the traction is shared (Reuss), along them the strain (Voigt).
  CHECK_THAT(L(0, 0), WithinRel(1.0 / (f / p_wave(kAlumina) + (1 - f) / p_wave(kGlass)), 1e-12));
  CHECK_THAT(L(4, 4), WithinRel(1.0 / (f / lame_mu(kAlumina) + (1 - f) / lame_mu(kGlass)), 1e-12));
  CHECK_THAT(L(5, 5), WithinRel(1.0 / (f / lame_mu(kAlumina) + (1 - f) / lame_mu(kGlass)), 1e-12));
  CHECK_THAT(L(3, 3), WithinRel(f * lame_mu(kAlumina) + (1 - f) * lame_mu(kGlass), 1e-12));
  CHECK((L - L.transpose()).norm() < 1e-9 * L.norm());
  // Limits and equal phases.
  const Matrix6d a = dem::voigt_to_mandel(kAlumina), g = dem::voigt_to_mandel(kGlass);
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2) / 3.0;
  CHECK((dem::laminate_stiffness(a, g, 0.0, n) - g).norm() == 0.0);
  CHECK((dem::laminate_stiffness(a, g, 1.0, n) - a).norm() == 0.0);
  CHECK((dem::laminate_stiffness(g, g, 0.4, n) - g).norm() < 1e-12 * g.norm());
  CHECK_THROWS_AS(dem::laminate_stiffness(a, g, 1.5, n), std::invalid_argument);
}

TEST_CASE("FFT solution of an aligned laminate is the closed-form laminate", "[fft]") {
  const dem::VoxelMaterials v = layered(16, kAlumina, kGlass);
  const Matrix6d exact = dem::mandel_to_voigt(dem::laminate_stiffness(
      dem::voigt_to_mandel(kAlumina), dem::voigt_to_mandel(kGlass), 0.5, Eigen::Vector3d::UnitX()));
  for (dem::FftScheme scheme : {dem::FftScheme::spectral, dem::FftScheme::rotated}) {
    dem::FftOptions o;
    o.scheme = scheme;
    o.tolerance = 1e-10;
    const dem::FftHomogenization h = dem::fft_homogenize(v, o);
    INFO(dem::to_string(scheme));
    CHECK((h.C - exact).cwiseAbs().maxCoeff() < 1e-8 * exact.cwiseAbs().maxCoeff());
    CHECK(h.scheme == scheme);
  }
}

TEST_CASE("FFT homogenization: homogeneous cell, scaling and translation invariance", "[fft]") {
  const dem::Cell cell = dem::Cell::cube(1.0);
  dem::FftOptions o;
  o.tolerance = 1e-9;
  SECTION("the same material inside and out is the material; no inclusions need no iteration") {
    const dem::FftHomogenization h =
        dem::fft_homogenize(dem::voxelise_inclusions(cell, fcc(0.3), kGlass, kGlass, 16), o);
    CHECK((h.C - kGlass).cwiseAbs().maxCoeff() < 1e-12 * kGlass.maxCoeff());
    const dem::FftHomogenization empty =
        dem::fft_homogenize(dem::voxelise_inclusions(cell, fcc(0.0), kGlass, kAlumina, 16), o);
    CHECK((empty.C - kGlass).cwiseAbs().maxCoeff() < 1e-12 * kGlass.maxCoeff());
    CHECK(empty.iterations[0] == 0);
  }
  SECTION("scaling both phases scales C") {
    const Matrix6d C1 =
        dem::fft_homogenize(dem::voxelise_inclusions(cell, fcc(0.3), kGlass, kAlumina, 16), o).C;
    const Matrix6d C2 =
        dem::fft_homogenize(
            dem::voxelise_inclusions(cell, fcc(0.3), 1e-3 * kGlass, 1e-3 * kAlumina, 16), o)
            .C;
    CHECK((1e-3 * C1 - C2).cwiseAbs().maxCoeff() < 1e-8 * C2.maxCoeff());
  }
  SECTION("shifting the inclusions by whole voxels leaves C unchanged") {
    const Matrix6d C1 =
        dem::fft_homogenize(dem::voxelise_inclusions(cell, fcc(0.3), kGlass, kAlumina, 16), o).C;
    const Matrix6d C2 = dem::fft_homogenize(dem::voxelise_inclusions(
                                                cell, fcc(0.3, Eigen::Vector3d(0.25, 0.125, 0.5)),
                                                kGlass, kAlumina, 16),
                                            o)
                            .C;
    CHECK((C1 - C2).cwiseAbs().maxCoeff() < 1e-8 * C1.maxCoeff());
  }
}

TEST_CASE("Voxel images keep the geometric fraction and the cube's symmetry", "[fft]") {
  const dem::Cell cell = dem::Cell::cube(1.0);
  for (double f : {0.05, 0.3, 0.57}) {
    const dem::VoxelMaterials v = dem::voxelise_inclusions(cell, fcc(f), kGlass, kAlumina, 32);
    INFO("f = " << f);
    CHECK_THAT(v.inclusion_fraction, WithinAbs(f, 3e-5));
    CHECK(v.composite_voxels > 0);
  }
  dem::FftOptions o;
  o.tolerance = 1e-8;
  const Matrix6d C =
      dem::fft_homogenize(dem::voxelise_inclusions(cell, fcc(0.5), kGlass, kAlumina, 16), o).C;
  CHECK_THAT(C(1, 1), WithinRel(C(0, 0), 1e-4));
  CHECK_THAT(C(2, 2), WithinRel(C(0, 0), 1e-4));
  CHECK_THAT(C(4, 4), WithinRel(C(3, 3), 1e-4));
  CHECK_THAT(C(1, 2), WithinRel(C(0, 1), 1e-4));
  CHECK(std::abs(C(0, 3)) < 1e-6 * C(0, 0));
  CHECK_THAT(dem::cubic_from_columns(C)(2, 2), WithinRel(C(0, 0), 1e-12));
}

TEST_CASE("Continuum of the 50 % alumina FCC cell: the issue's FFT tensor", "[fft]") {
  dem::ContinuumOptions o;
  o.resolutions = {32, 64};
  o.cubic = true;
  const dem::ContinuumEstimate e =
      dem::continuum_stiffness(dem::Cell::cube(1.0), fcc(0.5), kGlass, kAlumina, o);
  CHECK(e.scheme == dem::FftScheme::spectral);
  // Given as 168.8, 47.7, 63.2 GPa (to 0.1 GPa).
  const Eigen::Vector3d c = cubic(e.C) / 1e9;
  CHECK_THAT(c[0], WithinAbs(168.8, 0.1));
  CHECK_THAT(c[1], WithinAbs(47.7, 0.1));
  CHECK_THAT(c[2], WithinAbs(63.2, 0.1));
  // The rotated scheme converges from the other side on C12 and C44 and extrapolates to the
  // same tensor.
  o.fft.scheme = dem::FftScheme::rotated;
  const dem::ContinuumEstimate r =
      dem::continuum_stiffness(dem::Cell::cube(1.0), fcc(0.5), kGlass, kAlumina, o);
  CHECK((cubic(r.C) - cubic(e.C)).cwiseQuotient(cubic(e.C)).cwiseAbs().maxCoeff() < 1e-3);
  CHECK(e.extrapolation_step < 1e-3);
}

TEST_CASE("Continuum of the 30 % pore FCC cell: the issue's FFT tensor", "[fft]") {
  dem::ContinuumOptions o;
  o.resolutions = {32, 64};
  o.cubic = true;
  o.fft.tolerance = 1e-4;
  const dem::ContinuumEstimate e =
      dem::continuum_stiffness(dem::Cell::cube(1.0), fcc(0.3), kGlass, Matrix6d::Zero(), o);
  CHECK(e.scheme == dem::FftScheme::rotated);
  // Given as 45.6, 12.7, 17.6 GPa (to 0.1 GPa).
  const Eigen::Vector3d c = cubic(e.C) / 1e9;
  CHECK_THAT(c[0], WithinAbs(45.6, 0.1));
  CHECK_THAT(c[1], WithinAbs(12.7, 0.1));
  CHECK_THAT(c[2], WithinAbs(17.6, 0.1));
}

TEST_CASE("FFT homogenization is bitwise independent of the thread count", "[fft]") {
  const dem::VoxelMaterials v =
      dem::voxelise_inclusions(dem::Cell::cube(1.0), fcc(0.3), kGlass, kAlumina, 16);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const Matrix6d one = dem::fft_homogenize(v).C;
  omp_set_num_threads(2);
  const Matrix6d two = dem::fft_homogenize(v).C;
  omp_set_num_threads(before);
  CHECK((one - two).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("FFT homogenization refuses bad input by name", "[fft]") {
  const dem::Cell cube = dem::Cell::cube(1.0);
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(
      dem::fft_homogenize(dem::voxelise_inclusions(cube, fcc(0.3), kGlass, kAlumina, 15)),
      Contains("resolution must be an even number"));
  dem::FftOptions o;
  o.columns = {0, 6};
  CHECK_THROWS_WITH(
      dem::fft_homogenize(dem::voxelise_inclusions(cube, fcc(0.3), kGlass, kAlumina, 8), o),
      Contains("columns"));
  CHECK_THROWS_WITH(dem::voxelise_inclusions(dem::Cell(Eigen::Vector3d(1, 1, 2).asDiagonal()),
                                             fcc(0.3), kGlass, kAlumina, 8),
                    Contains("cube"));
  // Simple cubic at 0.5: R = 0.49 edge, so R + one voxel passes half the edge.
  dem::InclusionSpec sc;
  sc.layout = dem::InclusionLayout::sc;
  sc.fraction = 0.5;
  CHECK_THROWS_WITH(
      dem::voxelise_inclusions(cube, dem::place_inclusions(cube, sc), kGlass, kAlumina, 8),
      Contains("half the cell edge"));
  dem::ContinuumOptions c;
  c.resolutions = {32, 16};
  CHECK_THROWS_WITH(dem::continuum_stiffness(cube, fcc(0.3), kGlass, kAlumina, c),
                    Contains("ascending even"));
  dem::FftOptions few;
  few.max_iterations = 2;
  few.tolerance = 1e-12;
  CHECK_THROWS_AS(
      dem::fft_homogenize(dem::voxelise_inclusions(cube, fcc(0.5), kGlass, kAlumina, 8), few),
      dem::NumericalError);
  CHECK_THROWS_WITH(dem::fft_scheme_from_string("fast", "--scheme"), Contains("--scheme"));
}
