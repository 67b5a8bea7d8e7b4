// Co-rotational elastic bonds for explicit time stepping: forces, moments, energy and stress from
// the current sphere positions and orientations.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/bond_network.hpp"
#include "core/cell.hpp"

namespace dem {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Centre and orientation of one sphere, packed together for the bond loop.
struct SphereFrame {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< centre [m], never wrapped (pairs carry images)
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();  ///< rotation from the reference orientation [-]
};

/// What one bond or contact does to its two spheres.
struct PairLoad {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< on sphere i; sphere j gets -force [N]
  Eigen::Vector3d torque_i = Eigen::Vector3d::Zero();  ///< on sphere i about its centre [N m]
  Eigen::Vector3d torque_j = Eigen::Vector3d::Zero();  ///< on sphere j about its centre [N m]
};

/// Sums over a range of pairs that a measurement needs.
struct PairSums {
  Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();  ///< sum of f (x) l over the pairs [N m]
  double force_magnitude = 0.0;                      ///< sum of |f| over the pairs [N]
  double loaded_pairs = 0.0;                         ///< pairs that carry a force [-]
  double energy = 0.0;                               ///< elastic energy stored in the pairs [J]

  void add(const PairSums& other) {
    moment += other.moment;
    force_magnitude += other.force_magnitude;
    loaded_pairs += other.loaded_pairs;
    energy += other.energy;
  }
};

/// The bonds of a network with a geometrically exact, objective (co-rotational) version of the
/// linear bond law of BondOperator. Reference state: the positions the bonds were built from,
/// with every sphere at orientation Q = I. Bond b joins sphere i to image n of sphere j with
/// branch vector l = x_j + h n - x_i (h the current cell), reference length L0 = |l0| and
/// reference normal n0 = l0 / L0; its contact point sits mid-gap, at lever arms a_i = r_i + g/2
/// and a_j = r_j + g/2 (a_i + a_j = L0). With n = l / |l|:
///   d    = l - a_i Q_i n0 - a_j Q_j n0        (separation of the two material contact points)
///   u_n  = |l| - L0,    u_s = d - (d.n) n    (stretch and shear displacement)
///   f    = k_n A u_n n + k_s A u_s          (force on i, towards j when stretched) [N]
///   dth  = axial(Q_j Q_i^T - Q_i Q_j^T) / 2  (relative rotation; sin of its angle ~ the angle)
///   m    = k_n I (dth - (dth.n) n) + k_s J (dth.n) n   (moment on i; j gets -m) [N m]
///   t_i  = s a_i n x f + m,  t_j = s a_j n x f - m,    s = |l| / L0
/// The lever scaling s keeps angular momentum exact. Superposing a rigid rotation R on the
/// positions and orientations maps d, u_s, f, dth, m to R d, ..., R m and leaves u_n unchanged,
/// so the law is objective; a rigid rotation of the reference state loads no bond. Linearised
/// about the reference state it is exactly BondOperator's law: du = G l + w_j - w_i +
/// n x (a_i theta_i + a_j theta_j), f = k_s A du + (k_n A - k_s A)(n.du) n, dtheta = theta_j -
/// theta_i. The energy reported is 1/2 (k_n A u_n^2 + k_s A |u_s|^2 + k_n I |dth_b|^2 +
/// k_s J dth_t^2).
class ExplicitBonds {
 public:
  /// @throws std::invalid_argument if a bond names a sphere >= x.size(), x and radius differ in
  /// size, or a bond joins coincident centres.
  ExplicitBonds(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                const std::vector<double>& radius, const std::vector<Bond>& bonds);

  std::size_t size() const { return data_.size(); }
  std::uint32_t sphere_i(std::size_t b) const { return data_[b].i; }
  std::uint32_t sphere_j(std::size_t b) const { return data_[b].j; }
  /// Image shift of sphere j in bond b [-].
  Eigen::Vector3i image(std::size_t b) const { return image_shift_[data_[b].image]; }
  double rest_length(std::size_t b) const { return data_[b].rest; }  ///< L0 [m]

  /// Makes the image translations h n follow the current cell edge matrix h [m].
  void set_cell(const Eigen::Matrix3d& h);

  /// Loads of bonds [begin, end) into out[begin, end); with `sums`, also their stress moment,
  /// force magnitudes and (when `energy`) their elastic energy.
  void compute(std::size_t begin, std::size_t end, const SphereFrame* frames, PairLoad* out,
               PairSums* sums, bool energy) const;

  /// Adds each bond's contribution to the 6x6 stiffness block (translation, rotation) of its two
  /// spheres, linearised about the current geometry (the diagonal blocks of K; see
  /// BondOperator::diagonal_blocks).
  void add_diagonal_blocks(const SphereFrame* frames, std::vector<Matrix6d>& blocks) const;

  /// Affine (no relaxation) stiffness (1/V) sum (E_a l) . D (E_b l) at the current geometry, Voigt
  /// order 11 22 33 23 13 12 with engineering shear [Pa].
  Matrix6d affine_stiffness(const SphereFrame* frames, double volume) const;

 private:
  struct Data {
    std::uint32_t i, j, image, unused;
    double n0[3];                             // reference unit normal
    double lever_i, lever_j, rest;            // a_i / L0, a_j / L0 [-]; L0 [m]
    double normal, shear, bending, twisting;  // k_n A, k_s A [N/m]; k_n I, k_s J [N m]
  };
  Eigen::Vector3d branch(std::size_t b, const SphereFrame* frames) const;

  std::vector<Data> data_;
  std::vector<Eigen::Vector3i> image_shift_;  // distinct image shifts
  std::vector<double> image_offset_;          // h n for each, 3 per image [m]
};

/// Skew matrix N with N v = n x v.
Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& n);

/// 6x6 stiffness block that one pair gives sphere i (lever arm a along the unit normal n from i
/// to j), with translational stiffness k_n (along n) and k_s (across), and rotational stiffness
/// k_b (bending) and k_t (twisting): B^T D B with B = [[-I, a N], [0, -I]],
///   [[k_s I + (k_n - k_s) n n^T, -a k_s N], [a k_s N, a^2 k_s (I - n n^T) + k_b I + (k_t - k_b) n
///   n^T]].
Matrix6d pair_block(const Eigen::Vector3d& n, double a, double k_n, double k_s, double k_b,
                    double k_t);

}  // namespace dem
