// Continuum reference solver: the effective stiffness of a periodic voxel microstructure by the
// FFT-Galerkin method (Moulinec-Suquet discretisation solved with conjugate gradients, Zeman et
// al. 2010; Vondrejc et al. 2014). It gives the "converged continuum" answer of an RVE's
// geometry that the DEM cell is measured against.
// SPDX-License-Identifier: MIT
#pragma once
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/continuum/composite_voxels.hpp"
#include "core/elasticity/elastic_tensor.hpp"

namespace dem {

/// How the compatibility projection discretises the gradient.
enum class FftScheme {
  /// Continuous wave vectors on the voxel samples (Moulinec-Suquet): fastest convergence in the
  /// voxel size for bonded phases (the 50 % alumina cell: within 0.03 % at 128^3 with laminate
  /// composite voxels), but it does not converge when voxels have zero stiffness.
  spectral,
  /// Rotated finite differences (Willot 2015; trilinear hexahedra with one-point integration):
  /// robust for pores.
  rotated,
  /// `rotated` when a voxel stiffness is zero (pores), `spectral` otherwise.
  automatic,
};

std::string to_string(FftScheme scheme);
/// @throws InputError naming `field` for an unknown name.
FftScheme fft_scheme_from_string(const std::string& name, const std::string& field);
/// The scheme `automatic` stands for on these voxels (other schemes are returned unchanged).
FftScheme resolved_scheme(const VoxelMaterials& voxels, FftScheme scheme);

struct FftOptions {
  FftScheme scheme = FftScheme::automatic;
  /// Conjugate-gradient stop: |residual| / |right-hand side| (the residual is the compatible
  /// part of the stress, so this measures equilibrium; the stiffness error goes as its square).
  double tolerance = 1e-6;
  int max_iterations = 2000;
  /// Macro strain cases to solve, by Voigt column (0..5: e11, e22, e33, 2e23, 2e13, 2e12); the
  /// columns of C not listed are left zero.
  std::vector<int> columns = {0, 1, 2, 3, 4, 5};
};

struct FftHomogenization {
  Matrix6d C = Matrix6d::Zero();           ///< effective stiffness, Voigt (engineering shear) [Pa]
  std::array<int, 6> iterations{};         ///< CG iterations per column (0 if not solved)
  std::array<double, 6> residual{};        ///< final |r| / |b| per column
  FftScheme scheme = FftScheme::spectral;  ///< the scheme used
};

/// Called every iteration: column, iteration, relative residual.
using FftProgress = std::function<void(int, int, double)>;

/// Solves the periodic cell problem div(C : (E + eps(u))) = 0 for each listed unit macro strain
/// E and returns the volume averages of the stress: C_eff E = <C : eps>. The strain field is
/// sampled at the voxel centres and the compatibility projection is exact in Fourier space
/// (continuous wave vectors; a Nyquist component of an even grid is dropped from the wave
/// vector, which keeps the operator real and symmetric; the rotated scheme needs no such rule).
/// Deterministic for any thread count: FFTs are single-threaded plans run one component per thread,
/// sums in fixed chunks. Memory: about 300 bytes per voxel (128^3: 0.67 GB).
/// @throws InputError if the resolution is odd, a column is out of 0..5 or repeated, or the
/// tolerance / iteration limit are not positive; NumericalError if CG does not reach the
/// tolerance within max_iterations.
FftHomogenization fft_homogenize(const VoxelMaterials& voxels, const FftOptions& options = {},
                                 const FftProgress& progress = {});

}  // namespace dem
