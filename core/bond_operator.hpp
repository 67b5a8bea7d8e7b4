// Matrix-free stiffness operator of a linear elastic bond network in a periodic cell.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/bond_network.hpp"
#include "core/cell.hpp"
#include "core/network_topology.hpp"

namespace dem {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Unit macro strain of Voigt load case k (order 11, 22, 33, 23, 13, 12; engineering shear, so
/// case 3 has eps_23 = eps_32 = 1/2) [-].
Eigen::Matrix3d voigt_unit_strain(int k);

/// Linearised bond network about its unstressed reference state. Each loaded sphere has six
/// degrees of freedom: fluctuation displacement w [m] and rotation theta [rad]; the displacement
/// of a sphere is u = G x + w for a macro displacement gradient G, and image n of sphere j moves by
/// G (x_j + h n) + w_j. A bond's contact point sits mid-gap: lever arms a_i = r_i + g/2 and
/// a_j = r_j + g/2 along the unit normal n (g the surface gap), so
///   du = G l + w_j - w_i + n x (a_i theta_i + a_j theta_j),   dtheta = theta_j - theta_i,
/// and rigid motion (G skew, theta = axial vector of G) moves no bond.
///
/// Vectors hold R right-hand sides side by side: entry (s, d, r) at [(6 s + d) R + r], with
/// s the loaded-sphere index, d = 0..2 for w and 3..5 for theta.
class BondOperator {
 public:
  BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
               const std::vector<double>& radius, const std::vector<Bond>& bonds,
               const NetworkTopology& topology);

  std::size_t sphere_count() const { return sphere_of_dof_.size(); }  ///< loaded spheres
  std::size_t bond_count() const { return bonds_.size(); }            ///< bonds between them
  std::size_t color_count() const { return color_start_.size() - 1; }
  double volume() const { return volume_; }  ///< cell volume [m^3]
  /// Original sphere index of loaded sphere s.
  std::uint32_t sphere_of(std::size_t s) const { return sphere_of_dof_[s]; }
  /// Spanning component of loaded sphere s.
  int component_of(std::size_t s) const { return component_[s]; }
  int component_count() const { return component_count_; }

  /// out = K in (the gradient of the bond energy), for R right-hand sides.
  template <int R>
  void apply(const double* in, double* out) const;

  /// out = gradient of the bond energy at zero fluctuation under the macro displacement gradients
  /// G_r, r < R: the right-hand sides of K q = -out.
  template <int R>
  void apply_macro(const Eigen::Matrix3d* G, double* out) const;

  /// (1/V) sum over bonds of (G_a l) . D (G_b l): the affine (no relaxation) stiffness [Pa].
  Matrix6d affine_stiffness() const;

  /// The 6x6 diagonal block of K for each loaded sphere.
  std::vector<Matrix6d> diagonal_blocks() const;

  /// Bond forces for a state: per bond, the force on sphere i by the bond (f, pointing to j when
  /// stretched) [N] and the moment on i about the contact point (m) [N m]. `w`/`theta` are indexed
  /// by loaded sphere; this path is for checks and output, not the solver's hot loop.
  void bond_forces(const Eigen::Matrix3d& G, const std::vector<Eigen::Vector3d>& w,
                   const std::vector<Eigen::Vector3d>& theta, std::vector<Eigen::Vector3d>& f,
                   std::vector<Eigen::Vector3d>& m) const;

  /// Love-Weber stress, tension positive: sigma = (1/V) sum_b f_b (x) l_b [Pa], where f_b is the
  /// force the bond exerts on sphere i and l_b the branch vector from i to j's image (paper Eq. 1
  /// with F the force on j, -f_b). Not symmetrised: at equilibrium it is symmetric.
  Eigen::Matrix3d love_weber_stress(const std::vector<Eigen::Vector3d>& f) const;

  /// Branch vector l of bond b in operator order [m].
  Eigen::Vector3d branch(std::size_t b) const { return bonds_[b].l; }

 private:
  struct BondData {
    std::uint32_t i, j;  // loaded-sphere indices
    Eigen::Vector3d n;   // unit normal from i to j
    Eigen::Vector3d l;   // branch vector [m]
    double lever_i, lever_j;                  // [m]
    double normal, shear, bending, twisting;  // [N/m], [N/m], [N m], [N m]
  };
  std::vector<BondData> bonds_;          // sorted by colour: no two bonds of a colour share a sphere
  std::vector<std::size_t> color_start_; // bonds of colour c: [color_start_[c], color_start_[c+1])
  std::vector<std::uint32_t> sphere_of_dof_;
  std::vector<int> component_;
  int component_count_ = 0;
  double volume_ = 0.0;
};

}  // namespace dem
