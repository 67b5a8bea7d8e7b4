// Unbonded linear frictional contacts on a Verlet list.
// SPDX-License-Identifier: MIT
#include "core/explicit/contact_set.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/packing/neighbour_search.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

// Key of an unordered pair with its image, in the orientation find_neighbour_pairs uses: i < j,
// or i == j with the image lexicographically positive.
std::array<std::int64_t, 2> pair_key(std::uint32_t i, std::uint32_t j, Eigen::Vector3i image) {
  const bool positive =
      image[0] > 0 || (image[0] == 0 && (image[1] > 0 || (image[1] == 0 && image[2] >= 0)));
  if (i > j || (i == j && !positive)) {
    std::swap(i, j);
    image = -image;
  }
  const std::int64_t packed = (static_cast<std::int64_t>(image[0] + (1 << 20)) << 42) |
                              (static_cast<std::int64_t>(image[1] + (1 << 20)) << 21) |
                              static_cast<std::int64_t>(image[2] + (1 << 20));
  return {(static_cast<std::int64_t>(i) << 32) | j, packed};
}

}  // namespace

ContactSet::ContactSet(std::vector<double> radius, const std::vector<Bond>& bonds, double modulus,
                       double stiffness_ratio, double friction, double skin)
    : radius_(std::move(radius)),
      modulus_(modulus),
      ratio_(stiffness_ratio),
      friction_(friction),
      skin_(skin) {
  if (!(modulus > 0.0) || !std::isfinite(modulus) || !(stiffness_ratio > 0.0) ||
      !std::isfinite(stiffness_ratio) || !(friction >= 0.0) || !std::isfinite(friction) ||
      !(skin > 0.0) || !std::isfinite(skin)) {
    throw std::invalid_argument(
        "ContactSet: modulus, stiffness ratio and skin must be finite and > 0, friction >= 0");
  }
  bonded_.reserve(bonds.size());
  for (const Bond& b : bonds) bonded_.push_back(pair_key(b.i, b.j, b.image));
  std::sort(bonded_.begin(), bonded_.end());
  for (double r : radius_) max_radius_ = std::max(max_radius_, r);
}

void ContactSet::rebuild(const Cell& cell, const std::vector<SphereFrame>& frames) {
  std::vector<Eigen::Vector3d> x(frames.size());
  for (std::size_t s = 0; s < frames.size(); ++s) x[s] = frames[s].x;
  const std::vector<NeighbourPair> near = find_neighbour_pairs(cell, x, radius_, skin_);
  // Old springs by key, to carry them over.
  std::vector<std::pair<std::array<std::int64_t, 2>, std::size_t>> old;
  old.reserve(pairs_.size());
  for (std::size_t c = 0; c < pairs_.size(); ++c) {
    old.emplace_back(pair_key(pairs_[c].i, pairs_[c].j, pairs_[c].image), c);
  }
  std::sort(old.begin(), old.end());
  std::vector<Pair> next;
  next.reserve(near.size());
  for (const NeighbourPair& p : near) {
    const std::array<std::int64_t, 2> key = pair_key(p.i, p.j, p.image);
    if (std::binary_search(bonded_.begin(), bonded_.end(), key)) continue;
    Pair c;
    c.i = p.i;
    c.j = p.j;
    c.image = p.image;
    const double ri = radius_[p.i], rj = radius_[p.j], r = std::min(ri, rj);
    c.k_n = modulus_ * kPi * r * r / (ri + rj);
    c.k_s = c.k_n / ratio_;
    c.shear.setZero();
    c.normal = cell.branch(x[p.i], x[p.j], p.image).normalized();
    c.overlap = -p.surface_gap;
    auto it = std::lower_bound(old.begin(), old.end(), std::make_pair(key, std::size_t{0}));
    if (it != old.end() && it->first == key) {
      const Pair& before = pairs_[it->second];
      c.shear = before.shear;
      c.normal = before.normal;
      c.overlap = before.overlap;
    }
    next.push_back(c);
  }
  pairs_ = std::move(next);
}

std::size_t ContactSet::active() const {
  std::size_t n = 0;
  for (const Pair& c : pairs_) n += c.overlap > 0.0;
  return n;
}

double ContactSet::max_overlap() const {
  double m = 0.0;
  for (const Pair& c : pairs_) m = std::max(m, c.overlap);
  return m;
}

void ContactSet::compute(std::size_t begin, std::size_t end, const Eigen::Matrix3d& h,
                         const Eigen::Matrix3d& L, const SphereFrame* frames,
                         const Eigen::Vector3d* v, const Eigen::Vector3d* w, double dt,
                         PairLoad* out, PairSums* sums, bool energy) {
  // Spin of the affine field: the spheres' total angular velocity is w + axial(skew L).
  const Eigen::Vector3d spin(0.5 * (L(2, 1) - L(1, 2)), 0.5 * (L(0, 2) - L(2, 0)),
                             0.5 * (L(1, 0) - L(0, 1)));
  for (std::size_t k = begin; k < end; ++k) {
    Pair& c = pairs_[k];
    PairLoad& o = out[k];
    const Eigen::Vector3d l = frames[c.j].x + h * c.image.cast<double>() - frames[c.i].x;
    const double length = l.norm();
    const Eigen::Vector3d n = l / length;
    const double ri = radius_[c.i], rj = radius_[c.j];
    const double delta = ri + rj - length;
    if (!(delta > 0.0)) {
      c.overlap = delta;
      c.shear.setZero();
      c.normal = n;
      o.force.setZero();
      o.torque_i.setZero();
      o.torque_j.setZero();
      continue;
    }
    if (!(c.overlap > 0.0)) {  // a new contact starts with no shear force
      c.shear.setZero();
      c.normal = n;
    }
    const Eigen::Vector3d wi = w[c.i] + spin, wj = w[c.j] + spin;
    // Carry the shear force into the current tangent plane: the normal's own rotation, then the
    // mean spin of the two spheres about it.
    Eigen::Vector3d fs = c.shear;
    fs += c.normal.cross(n).cross(fs);
    fs += (0.5 * dt * (wi + wj).dot(n)) * n.cross(fs);
    fs -= fs.dot(n) * n;
    const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    const Eigen::Vector3d v_rel = L * l + v[c.j] - v[c.i] - (ai * wi + aj * wj).cross(n);
    const Eigen::Vector3d v_t = v_rel - v_rel.dot(n) * n;
    fs += c.k_s * dt * v_t;
    const double fn = c.k_n * delta;
    const double cap = friction_ * fn;
    const double fs_norm = fs.norm();
    if (fs_norm > cap) fs *= cap / fs_norm;
    c.shear = fs;
    c.normal = n;
    c.overlap = delta;
    const Eigen::Vector3d f = -fn * n + fs;
    const Eigen::Vector3d nf = n.cross(f);
    o.force = f;
    o.torque_i = ai * nf;
    o.torque_j = aj * nf;
    if (sums) {
      sums->moment.noalias() += f * l.transpose();
      sums->force_magnitude += f.norm();
      sums->loaded_pairs += 1.0;
      if (energy) sums->energy += 0.5 * (fn * delta + fs.squaredNorm() / c.k_s);
    }
  }
}

void ContactSet::add_diagonal_blocks(const Cell& cell, const SphereFrame* frames,
                                     std::vector<Matrix6d>& blocks) const {
  for (const Pair& c : pairs_) {
    const Eigen::Vector3d l = cell.branch(frames[c.i].x, frames[c.j].x, c.image);
    const Eigen::Vector3d n = l.normalized();
    if (c.i == c.j) {
      const Eigen::Matrix3d N = cross_matrix(n);
      const Eigen::Matrix3d Dt =
          c.k_s * Eigen::Matrix3d::Identity() + (c.k_n - c.k_s) * n * n.transpose();
      const double a = radius_[c.i] + radius_[c.j];
      blocks[c.i].bottomRightCorner<3, 3>() += a * a * N.transpose() * Dt * N;
      continue;
    }
    blocks[c.i] += pair_block(n, radius_[c.i], c.k_n, c.k_s, 0.0, 0.0);
    blocks[c.j] += pair_block(-n, radius_[c.j], c.k_n, c.k_s, 0.0, 0.0);
  }
}

}  // namespace dem
