// Free boundary conditions (FBC): the RVE cut out of its periodic cell as a cube with free faces,
// loaded in tension through the sphere layers at two opposite faces, for the paper's PBC-vs-FBC
// comparison (section 4.2.1, Figs 11-12, Tables 5-6).
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <vector>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"

namespace dem {

struct FreeBoundaryOptions {
  /// A platen (or lateral measuring) layer holds the spheres whose centre lies within this many
  /// mean sphere diameters of the extreme centre coordinate along the axis [-].
  double layer_thickness = 1.0;
  /// Stop when every load case's residual norm is below this fraction of its initial value [-].
  double tolerance = 1.0e-7;
  int max_iterations = 50000;
};

/// Three uniaxial tension tests of the free cube, one per axis.
struct FreeBoundaryResult {
  /// E_i and nu(i, j) per axis (G not measured: 0) [Pa], [-]. E_i = (F_i / A_i) / eps_i with F_i
  /// the platen reaction, A_i the cell face area normal to i (cell volume / width), and
  /// eps_i = delta / (distance between the centroids of the two platen layers); the lateral
  /// strain eps_j is the difference of the mean displacement u_j of the spheres in the two
  /// outer layers normal to j over the distance between their centroids, nu(i, j) = -eps_j/eps_i.
  LabTests tests;
  IsotropicModuli isotropic;  ///< means of the three E_i and six nu_ij (G, K left 0)
  std::size_t spheres = 0;    ///< spheres of the free cube's largest bonded cluster [-]
  std::size_t bonds = 0;      ///< bonds inside the cube (bonds across the periodic faces cut) [-]
  std::size_t cut_bonds = 0;  ///< bonds that crossed the periodic faces [-]
  int iterations = 0;
  bool converged = false;
  double relative_residual = 0.0;  ///< worst case at exit [-]
};

/// Uniaxial tension tests along x, y and z of the free cube of `packing` with `bonds` (those with
/// a non-zero image are cut). The platen layers get a prescribed axial displacement (0 at one face,
/// delta at the other) and are free in the other directions and in rotation (frictionless rigid
/// platens); everything else is free. The three cases are solved in lockstep by conjugate gradients
/// on the free degrees of freedom (6x6 block-Jacobi, prescribed rows masked).
/// @throws InputError if the cube has no bonded cluster or a platen layer is empty.
FreeBoundaryResult free_boundary_tests(const Packing& packing, const std::vector<Bond>& bonds,
                                       const FreeBoundaryOptions& options = {});

}  // namespace dem
