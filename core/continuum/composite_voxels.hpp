// Voxel images of spherical inclusions in a periodic cube, with laminate composite voxels: the
// continuum counterpart of an RVE, for the FFT reference solver.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/cell.hpp"
#include "core/elasticity/elastic_tensor.hpp"
#include "core/rve/inclusion_geometry.hpp"

namespace dem {

/// Stiffness (Mandel) of a laminate of phase a at volume fraction fa and phase b, layers normal to
/// the unit vector n: both layers share the in-plane strain and the traction on the planes, so
///   C = <C> - fa fb (Ca - Cb) : sym(n K^-1 n) : (Ca - Cb),   K_ik = (fb Ca + fa Cb)_ijkl n_j n_l.
/// Either phase may be a void (zero stiffness) as long as the other has a non-zero fraction.
/// @throws std::invalid_argument if fa is not in [0, 1] or |n| is not 1.
Matrix6d laminate_stiffness(const Matrix6d& Ca, const Matrix6d& Cb, double fa,
                            const Eigen::Vector3d& n);

/// A periodic cube cut into resolution^3 voxels, each with a stiffness (Mandel, Pa). Voxel
/// (i, j, k) spans [i, i+1) h x [j, j+1) h x [k, k+1) h, h = edge / resolution; it is stored at
/// index (i * resolution + j) * resolution + k.
struct VoxelMaterials {
  int resolution = 0;
  double edge = 0.0;  ///< [m]
  /// Per voxel: an index into `stiffness`; 0 the matrix, 1 the inclusion, 2 + c composite c.
  std::vector<std::uint32_t> material;
  std::vector<Matrix6d> stiffness;
  double inclusion_fraction = 0.0;  ///< sum of the voxels' inclusion fractions / voxel count [-]
  std::size_t composite_voxels = 0;
};

/// Voxel image of the inclusions of a cubic periodic cell: a voxel wholly in the matrix or in an
/// inclusion takes that phase; a voxel cut by an inclusion surface, with inclusion fraction phi
/// (m x m columns along x, each cut exactly by the sphere), becomes the laminate of the two
/// phases normal to the sphere's radial direction at the voxel centre (Kabel, Merkert, Schneider
/// 2015), or, when the inclusion is a pore (zero stiffness), the matrix scaled by 1 - phi.
/// Stiffnesses are Voigt, in Pa.
/// @throws InputError if the cell is not a cube, resolution < 2, columns < 1, or an inclusion's
/// radius plus one voxel reaches half the edge (its periodic images would share a voxel).
VoxelMaterials voxelise_inclusions(const Cell& cell, const Inclusions& inclusions,
                                   const Matrix6d& matrix_voigt, const Matrix6d& inclusion_voigt,
                                   int resolution, int columns = 16);

}  // namespace dem
