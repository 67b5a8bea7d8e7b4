// Unbonded contacts for the explicit path: a linear frictional law between spheres that touch
// but carry no bond, on a Verlet list of candidate pairs.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/cell.hpp"
#include "core/explicit/bonds.hpp"
#include "core/explicit/options.hpp"
#include "core/network/bond_network.hpp"

namespace dem {

/// The candidate pairs of unbonded contacts and their shear springs. A candidate is a pair of
/// spheres (j at image n of i, as in NeighbourPair) with surface gap <= skin that is not bonded.
/// It is active while the spheres overlap, delta = r_i + r_j - |l| > 0. With n = l / |l| and
/// lever arms a_i = r_i - delta/2, a_j = r_j - delta/2 to the contact point:
///   normal:  f_n = -k_n delta n on sphere i (repulsive; j gets +k_n delta n) [N]
///   shear:   f_s, incremental: carried from the previous step's tangent plane to the current one
///            (rotated by n_old x n and by the mean spin of the two spheres about n, then
///            projected), plus k_s v_t dt with v_t the tangential velocity at the contact point of
///            j relative to i (affine field L l included), capped at |f_s| <= mu k_n delta.
///   torques: t_i = a_i n x f, t_j = a_j n x f, with f = f_n + f_s the force on i.
/// The update is objective: a rigid rotation of both spheres rotates f_s with them. A contact
/// that opens forgets its shear force.
class ContactSet {
 public:
  /// @param radius per sphere [m]; @param modulus E_c [Pa] and @param stiffness_ratio kappa [-]
  /// must be > 0; @param friction mu >= 0; @param skin Verlet skin [m] > 0.
  /// @throws std::invalid_argument for out-of-range parameters.
  ContactSet(std::vector<double> radius, const std::vector<Bond>& bonds, double modulus,
             double stiffness_ratio, double friction, double skin);

  /// Rebuilds the candidate list for the current positions and cell; shear springs of pairs that
  /// stay candidates are kept.
  void rebuild(const Cell& cell, const std::vector<SphereFrame>& frames);

  /// Forgets every candidate and spring (call rebuild() next).
  void clear() { pairs_.clear(); }

  std::size_t size() const { return pairs_.size(); }  ///< candidate pairs
  std::uint32_t sphere_i(std::size_t c) const { return pairs_[c].i; }
  std::uint32_t sphere_j(std::size_t c) const { return pairs_[c].j; }
  double skin() const { return skin_; }              ///< [m]
  double max_radius() const { return max_radius_; }  ///< [m]
  /// Candidates that were in contact at the last compute() [-].
  std::size_t active() const;
  /// Largest overlap delta at the last compute(), or 0 [m].
  double max_overlap() const;

  /// Loads of candidates [begin, end) into out[begin, end), given the cell h [m], the velocity
  /// gradient L [1/s] the last step moved with, the fluctuation velocities v [m/s] and angular
  /// velocities w [rad/s] of the last half step and the step dt [s]. Updates the shear springs.
  void compute(std::size_t begin, std::size_t end, const Eigen::Matrix3d& h,
               const Eigen::Matrix3d& L, const SphereFrame* frames, const Eigen::Vector3d* v,
               const Eigen::Vector3d* w, double dt, PairLoad* out, PairSums* sums, bool energy);

  /// Adds every candidate's stiffness to the 6x6 blocks of its spheres as if it were touching
  /// (k_n, k_s, no rotational stiffness), for the critical time step.
  void add_diagonal_blocks(const Cell& cell, const SphereFrame* frames,
                           std::vector<Matrix6d>& blocks) const;

 private:
  struct Pair {
    std::uint32_t i, j;
    Eigen::Vector3i image;
    double k_n, k_s;
    Eigen::Vector3d shear;   // shear force on i [N]
    Eigen::Vector3d normal;  // normal at the last compute
    double overlap;          // delta at the last compute, <= 0 when open [m]
  };
  std::vector<double> radius_;
  std::vector<std::array<std::int64_t, 2>> bonded_;  // sorted keys of bonded pairs
  double modulus_, ratio_, friction_, skin_, max_radius_ = 0.0;
  std::vector<Pair> pairs_;
};

}  // namespace dem
