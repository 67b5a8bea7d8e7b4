// Matrix-free stiffness operator of a linear elastic bond network in a periodic cell.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/cell.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/statics/operator_layout.hpp"
#include "core/types.hpp"

namespace dem {

/// Linearised bond network about its unstressed reference state. Each loaded sphere has six
/// degrees of freedom: fluctuation displacement w [m] and rotation theta [rad]; the displacement
/// of a sphere is u = G x + w for a macro displacement gradient G, and image n of sphere j moves by
/// G (x_j + h n) + w_j. A bond's contact point sits at lever arms a_i, a_j along the unit normal n
/// from the two centres, a_i + a_j = |l| (contact_levers: mid-gap a_i = r_i + g/2, g the surface
/// gap, or the bond midpoint a_i = a_j = |l|/2, as the contact law says), so
///   du = G l + w_j - w_i + n x (a_i theta_i + a_j theta_j),   dtheta = theta_j - theta_i,
/// and rigid motion (G skew, theta = axial vector of G) moves no bond.
///
/// Vectors hold R right-hand sides side by side: entry (s, d, r) at [(6 s + d) R + r], with
/// s the loaded-sphere index, d = 0..2 for w and 3..5 for theta. Loaded spheres are numbered in the
/// operator's sweep order (spatial tiles), not by original index: map them with sphere_of().
/// Products are formed per sphere (each sphere gathers its own bonds), so they are race-free and
/// bitwise identical for any thread count.
class BondOperator {
 public:
  /// `point`: where every bond's contact point sits (contact_point(law) in contact_law.hpp).
  BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
               const std::vector<double>& radius, const std::vector<Bond>& bonds,
               const NetworkTopology& topology, ContactPoint point = ContactPoint::mid_gap);
  /// The same on a given tile grid (`tiles` per axis, each 1 or even; tiles at least one bond
  /// wide, e.g. tile_grid of a bound on the bond extents): a distributed operator whose ranks
  /// own whole tiles, built on each rank from its part of the packing.
  /// @throws NumericalError if a bond joins non-adjacent tiles of the grid.
  BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
               const std::vector<double>& radius, const std::vector<Bond>& bonds,
               const NetworkTopology& topology, ContactPoint point,
               const std::array<int, 3>& tiles);

  /// The tile grid the operator chooses for bonds of fractional extent at most `extent` per axis
  /// and `spheres` loaded spheres: tiles at least `extent` wide, 1 or an even number per axis.
  static std::array<int, 3> tile_grid(const Eigen::Vector3d& extent, std::size_t spheres);

  /// Gives every bond the stiffnesses (normal, shear, bending, twisting) of `bonds`: the bond
  /// list of the construction with new stiffnesses, i.e. the same length and the same spheres and
  /// images in the same order (see restiffen_bonds in core/network/bond_stiffness.hpp). Geometry,
  /// tiling, colouring and sweep order are kept; the half-bonds and diagonal blocks are refilled
  /// by the constructor's own expressions, so the operator is bitwise the one a fresh
  /// construction from `bonds` gives (and so is every solve on it).
  /// @throws std::invalid_argument if `bonds` has another length or a bond joins other spheres
  /// than before (the images are not checked); the operator is then left unchanged.
  void restiffen(const std::vector<Bond>& bonds);

  std::size_t sphere_count() const { return sphere_of_dof_.size(); }  ///< loaded spheres
  /// Bonds between loaded spheres.
  std::size_t bond_count() const { return bond_half_.size() + self_bonds_.size(); }
  /// Colour phases of a Gauss-Seidel sweep: 8 with a tile grid, 1 for cells too small to tile.
  std::size_t colour_count() const {
    std::size_t phases = 0;
    for (int c = 0; c < 8; ++c) phases += layout_.colour_first[c + 1] > layout_.colour_first[c];
    return phases;
  }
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

  /// The part of affine_stiffness() of the bonds of the listed loaded spheres, each bond counted
  /// half at each listed end (a bond to the sphere's own image in full): over the parts of a
  /// partition of the spheres (the ranks' own spheres of a distributed operator, whose bonds are
  /// all there) the parts sum to the whole, to rounding [Pa].
  Matrix6d affine_stiffness_of(const std::vector<std::uint32_t>& spheres) const;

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

  /// Branch vector l of bond b in operator order [m]. Operator order: by lower-numbered loaded
  /// sphere and then far end, bonds to a sphere's own image last.
  Eigen::Vector3d branch(std::size_t b) const { return bond(b).l; }
  /// Bond b of the operator order as given to the constructor: its index in the bond list, and
  /// whether the operator runs it from the input's sphere j to its sphere i (it runs from the
  /// lower-numbered loaded sphere), which negates its f, m and l against those seen from i.
  struct InputBond {
    std::uint32_t index = 0;
    bool reversed = false;
  };
  InputBond input_bond(std::size_t b) const;

  /// Internal arrangement for the solver kernels.
  const detail::OperatorLayout& layout() const { return layout_; }

 private:
  struct BondData {
    std::uint32_t i = 0, j = 0;                                       // loaded-sphere indices
    std::uint32_t input = 0;                                          // input bond index
    Eigen::Vector3d n = Eigen::Vector3d::Zero();                      // unit normal from i to j
    Eigen::Vector3d l = Eigen::Vector3d::Zero();                      // branch vector [m]
    double lever_i = 0.0, lever_j = 0.0;                              // [m]
    double normal = 0.0, shear = 0.0, bending = 0.0, twisting = 0.0;  // [N/m], [N/m], [N m]
  };
  BondData bond(std::size_t b) const;  // bond b rebuilt from its half-bond

  BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
               const std::vector<double>& radius, const std::vector<Bond>& bonds,
               const NetworkTopology& topology, ContactPoint point,
               const std::array<int, 3>* tiles);  // the grid, or null: chosen from the bonds

  // Construction steps.
  static void check_inputs(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius,
                           const std::vector<Bond>& bonds, const NetworkTopology& topology);
  // Bond b = bonds[input] between loaded spheres dof_of[b.i] and dof_of[b.j], from the input
  // positions.
  static BondData bond_geometry(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                                const std::vector<double>& radius, const std::vector<Bond>& bonds,
                                std::uint32_t input, const std::vector<std::uint32_t>& dof_of,
                                ContactPoint point);
  // The half-bond of d seen from its end i (end 0) or j (end 1).
  static detail::HalfBond half_bond(const BondData& d, int end);
  // Half-bonds, diagonal blocks and bond order of the loaded bonds (dof_of[p]: loaded-sphere
  // number of sphere p, UINT32_MAX if unloaded); bonds to a sphere's own image go to self_bonds_.
  void build_half_bonds(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                        const std::vector<double>& radius, const std::vector<Bond>& bonds,
                        const std::vector<std::uint32_t>& dof_of, ContactPoint point);
  void add_self_bond_blocks();
  // Calls fn(d) for the bonds between spheres [begin, end) and a later sphere, in operator order.
  template <typename Fn>
  void for_each_pair_bond(std::size_t begin, std::size_t end, Fn fn) const;

  Buffer<std::uint32_t> bond_half_;   // bond b < bond_half_.size(): half-bond of its lower end
  Buffer<std::uint8_t> reversed_;     // bond b < bond_half_.size() runs from the input's j to i
  std::vector<BondData> self_bonds_;  // bonds from a sphere to its own image (tiny cells only)
  detail::OperatorLayout layout_;
  std::vector<std::uint32_t> sphere_of_dof_;
  std::vector<int> component_;
  int component_count_ = 0;
  std::size_t input_bonds_ = 0;  // length of the bond list of the construction
  double volume_ = 0.0;
};

}  // namespace dem
