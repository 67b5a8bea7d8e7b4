// A random bonded packing: near isotropy and the expected Poisson ratio range.
#include <catch2/catch.hpp>

#include "core/packing/generator.hpp"
#include "core/statics/homogenization.hpp"

TEST_CASE("A random 2k-sphere cell is nearly isotropic with nu close to the 20k value",
          "[core][static][physics]") {
  // Measured on the default 20k packing at K* = 5.6, gap 0.4: nu = 0.2048, E/E* = 0.7728. A 2k
  // cell scatters around that by about one percent (seed 2 measured: nu 0.2063, E/E* 0.769,
  // isotropy distance 0.010, Zener 0.992, anisotropy index 8e-4); the bounds leave about three
  // times that scatter and would catch a solver or bond-law error, which moves them by far more.
  dem::PackingSpec spec;
  spec.particles = 2000;
  spec.seed = 2;
  dem::Sample sample;
  sample.packing = dem::generate_packing(spec);
  sample.phase.assign(spec.particles, 0);
  sample.materials = {{1.0e11, 5.6, 1.0}};
  const dem::Homogenization h = dem::homogenize(sample, {});
  CHECK(h.solution.converged);
  CHECK(h.isotropic.nu > 0.195);
  CHECK(h.isotropic.nu < 0.215);
  CHECK(h.isotropic.E / 1e11 > 0.74);
  CHECK(h.isotropic.E / 1e11 < 0.80);
  CHECK(h.isotropy_distance < 0.03);
  CHECK(std::abs(h.zener - 1.0) < 0.03);
  CHECK(h.anisotropy_index < 0.003);
  // Uniaxial tests from the normal block agree with the full compliance S = C^-1 up to the
  // normal-shear coupling, which is small in a near-isotropic cell.
  const dem::Matrix6d S = h.solution.C.inverse();
  for (int i = 0; i < 3; ++i) CHECK(std::abs(h.tests.E[i] * S(i, i) - 1.0) < 2e-3);
}
