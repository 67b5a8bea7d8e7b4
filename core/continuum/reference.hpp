// The continuum answer of an RVE's geometry: FFT solutions of its voxel images at several
// resolutions, extrapolated to zero voxel size.
// SPDX-License-Identifier: MIT
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "core/continuum/fft_homogenization.hpp"
#include "core/rve/inclusion_geometry.hpp"

namespace dem {

struct ContinuumOptions {
  std::vector<int> resolutions = {64, 128};  ///< voxels per edge, ascending, even
  FftOptions fft;                            ///< scheme, CG tolerance (columns are set here)
  /// Solve only the e11 and 2e23 columns and fill C by cubic symmetry. Valid when the voxel image
  /// has the cube's symmetry: a lattice layout at zero offset with its sites on voxel corners
  /// (every resolution a multiple of 2 x cells); the voxel fractions, exact along x and sampled
  /// in y and z, break that symmetry only at the 1e-4 level.
  bool cubic = false;
};

struct ContinuumSolution {
  int resolution = 0;
  Matrix6d C = Matrix6d::Zero();  ///< Voigt [Pa]
  double voxel_fraction = 0.0;    ///< inclusion fraction of the voxel image [-]
  std::size_t composite_voxels = 0;
  int iterations = 0;  ///< CG iterations, summed over the columns
  double seconds = 0.0;
};

struct ContinuumEstimate {
  std::vector<ContinuumSolution> solutions;  ///< one per resolution, ascending
  /// First-order Richardson extrapolation of the two finest solutions,
  /// C = (n2 C(n2) - n1 C(n1)) / (n2 - n1) (the voxel-surface error falls as 1/n); the finest
  /// solution itself when only one resolution is given [Pa].
  Matrix6d C = Matrix6d::Zero();
  /// The largest relative change of the cubic means C11, C12, C44 from C(finest) to C: the size
  /// of the extrapolation step, an estimate of the discretisation error left in C(finest) [-].
  double extrapolation_step = 0.0;
  FftScheme scheme = FftScheme::spectral;
};

/// Called after each resolution: the solution just finished.
using ContinuumProgress = std::function<void(const ContinuumSolution&)>;

/// Effective stiffness of a matrix (Voigt stiffness, Pa) with the given inclusions (a zero
/// stiffness for pores) in a cubic periodic cell.
/// @throws InputError for resolutions that are not ascending even numbers >= 2 (and the errors
/// of voxelise_inclusions and fft_homogenize).
ContinuumEstimate continuum_stiffness(const Cell& cell, const Inclusions& inclusions,
                                      const Matrix6d& matrix, const Matrix6d& inclusion,
                                      const ContinuumOptions& options,
                                      const ContinuumProgress& progress = {});

/// C from its e11 and 2e23 columns under cubic symmetry: C11 = C(0,0), C12 = the mean of
/// C(1,0) and C(2,0), C44 = C(3,3) [Pa].
Matrix6d cubic_from_columns(const Matrix6d& columns);

}  // namespace dem
