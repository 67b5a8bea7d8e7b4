// Co-rotational elastic bonds for explicit time stepping: forces, moments, energy and stress from
// the current sphere positions and orientations.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/cell.hpp"
#include "core/explicit/simd.hpp"
#include "core/network/bond_network.hpp"
#include "core/types.hpp"

namespace dem {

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

/// Resultant force and torque on one sphere [N], [N m].
struct SphereLoad {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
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
/// reference normal n0 = l0 / L0; its contact point sits at lever arms a_i, a_j (a_i + a_j = L0:
/// mid-gap a_i = r_i + g/2, or the bond midpoint L0/2, contact_levers). With n = l / |l|:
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
  /// size, or a bond joins coincident centres. `point`: the contact law's contact point.
  ExplicitBonds(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                const std::vector<double>& radius, const std::vector<Bond>& bonds,
                ContactPoint point = ContactPoint::mid_gap);

  /// Bonds in the order they are kept: sorted by sphere i (then j), which need not be the order
  /// they were given in.
  std::size_t size() const { return data_.size(); }
  std::uint32_t sphere_i(std::size_t b) const { return data_[b].i; }
  std::uint32_t sphere_j(std::size_t b) const { return data_[b].j; }
  /// Image shift of sphere j in bond b [-].
  Eigen::Vector3i image(std::size_t b) const { return image_shift_[data_[b].image]; }
  double rest_length(std::size_t b) const { return data_[b].rest; }  ///< L0 [m]

  /// Makes the image translations h n follow the current cell edge matrix h [m].
  void set_cell(const Eigen::Matrix3d& h);

  /// Work units: chunk c holds bonds [chunk_begin(c), chunk_begin(c + 1)), whole runs of bonds
  /// of equal sphere i, about kChunkBonds of them.
  std::size_t chunk_count() const { return chunk_start_.size() - 1; }
  std::size_t chunk_begin(std::size_t c) const { return chunk_start_[c]; }
  /// Whether sphere s is sphere i of any bond (then compute() writes its on_i entry).
  bool is_sphere_i(std::size_t s) const { return s < has_i_.size() && has_i_[s]; }
  /// The slots of on_j that hold the loads on sphere s as sphere j: [j_begin(s), j_begin(s + 1)).
  std::size_t j_begin(std::size_t s) const { return j_start_[s]; }

  /// Loads of the bonds of chunk c: on_i[s] = the sum over the chunk's bonds with sphere i = s
  /// of what they do to s (every such bond lies in this chunk), and what each bond does to its
  /// sphere j (-f, t_j) in that sphere's slot of on_j (see j_begin). With `sums`, also the
  /// stress moment, force magnitudes and (when `energy`) the elastic energy of the chunk. A
  /// sphere's resultant is then on_i[s] plus its contiguous on_j slots, summed in a fixed order:
  /// half the traffic of storing both ends of every bond, and a streaming read.
  void compute(std::size_t chunk, const SphereFrame* frames, SphereLoad* on_i, SphereLoad* on_j,
               PairSums* sums, bool energy) const;

  /// Per-bond loads of all bonds (force on i, torques on i and j), for checks and output.
  std::vector<PairLoad> loads(const SphereFrame* frames) const;

  static constexpr std::size_t kChunkBonds = 2048;

  /// Adds each bond's contribution to the 6x6 stiffness block (translation, rotation) of its two
  /// spheres, linearised about the current geometry (the diagonal blocks of K; see
  /// BondOperator::diagonal_blocks).
  void add_diagonal_blocks(const SphereFrame* frames, std::vector<Matrix6d>& blocks) const;

  /// Affine (no relaxation) stiffness (1/V) sum (E_a l) . D (E_b l) at the current geometry, Voigt
  /// order 11 22 33 23 13 12 with engineering shear [Pa].
  Matrix6d affine_stiffness(const SphereFrame* frames, double volume) const;

 private:
  struct Data {
    std::uint32_t i, j, image, slot_j;        // slot_j: where the load on j goes in on_j
    double n0[3];                             // reference unit normal
    double lever_i, lever_j, rest;            // a_i / L0, a_j / L0 [-]; L0 [m]
    double normal, shear, bending, twisting;  // k_n A, k_s A [N/m]; k_n I, k_s J [N m]
  };
  Eigen::Vector3d branch(std::size_t b, const SphereFrame* frames) const;

  template <bool kMeasure>
  void compute_range(std::size_t begin, std::size_t end, const SphereFrame* frames,
                     SphereLoad* on_i, SphereLoad* on_j, PairSums* sums, bool energy) const;
  // compute_range built for AVX2 + FMA, used when the CPU has them (explicit_simd.hpp).
  template <bool kMeasure>
#if DEM_EXPLICIT_AVX2
  DEM_EXPLICIT_AVX2_CLONE
#endif
      void
      compute_range_avx2(std::size_t begin, std::size_t end, const SphereFrame* frames,
                         SphereLoad* on_i, SphereLoad* on_j, PairSums* sums, bool energy) const;

  std::vector<Data> data_;
  std::vector<std::size_t> chunk_start_;
  std::vector<bool> has_i_;
  std::vector<std::size_t> j_start_;          // per sphere, first slot in on_j (CSR by sphere j)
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
