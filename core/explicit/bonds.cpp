// Co-rotational elastic bonds: the per-bond kernel of the explicit path.
// SPDX-License-Identifier: MIT
#include "core/explicit/bonds.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "core/elasticity/voigt.hpp"
#include "core/explicit/simd.hpp"
#include "core/network/bond_material.hpp"

namespace dem {

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& n) {
  Eigen::Matrix3d N;
  N << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return N;
}

Matrix6d pair_block(const Eigen::Vector3d& n, double a, double k_n, double k_s, double k_b,
                    double k_t) {
  const Eigen::Matrix3d nn = n * n.transpose();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d N = cross_matrix(n);
  Matrix6d D;
  D.topLeftCorner<3, 3>() = k_s * I + (k_n - k_s) * nn;
  D.topRightCorner<3, 3>() = -a * k_s * N;
  D.bottomLeftCorner<3, 3>() = a * k_s * N;
  D.bottomRightCorner<3, 3>() = a * a * k_s * (I - nn) + k_b * I + (k_t - k_b) * nn;
  return D;
}

ExplicitBonds::ExplicitBonds(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                             const std::vector<double>& radius, const std::vector<Bond>& bonds,
                             ContactPoint point) {
  if (x.size() != radius.size()) {
    throw std::invalid_argument("ExplicitBonds: positions and radii differ in size");
  }
  std::map<std::array<int, 3>, std::uint32_t> image_index;
  data_.reserve(bonds.size());
  for (const Bond& b : bonds) {
    if (b.i >= x.size() || b.j >= x.size()) {
      throw std::invalid_argument("ExplicitBonds: bond (" + std::to_string(b.i) + ", " +
                                  std::to_string(b.j) + ") needs more than " +
                                  std::to_string(x.size()) + " spheres");
    }
    const std::array<int, 3> key{b.image[0], b.image[1], b.image[2]};
    auto it = image_index.find(key);
    if (it == image_index.end()) {
      it = image_index.emplace(key, static_cast<std::uint32_t>(image_shift_.size())).first;
      image_shift_.push_back(b.image);
    }
    const Eigen::Vector3d l = cell.branch(x[b.i], x[b.j], b.image);
    const double length = l.norm();
    if (!(length > 0.0)) {
      throw std::invalid_argument("ExplicitBonds: bond between coincident sphere centres");
    }
    Data d{};
    d.i = b.i;
    d.j = b.j;
    d.image = it->second;
    for (int a = 0; a < 3; ++a) d.n0[a] = l[a] / length;
    const ContactLevers levers = contact_levers(length, radius[b.i], radius[b.j], point);
    d.lever_i = levers.i / length;
    d.lever_j = levers.j / length;
    d.rest = length;
    d.normal = b.normal;
    d.shear = b.shear;
    d.bending = b.bending;
    d.twisting = b.twisting;
    data_.push_back(d);
  }
  // Sorted by sphere i, so that each sphere's i-side sum is formed inside one chunk.
  std::stable_sort(data_.begin(), data_.end(), [](const Data& a, const Data& b) {
    return a.i < b.i || (a.i == b.i && a.j < b.j);
  });
  chunk_start_.assign(1, 0);
  for (std::size_t b = 1; b < data_.size(); ++b) {
    if (b - chunk_start_.back() >= kChunkBonds && data_[b].i != data_[b - 1].i) {
      chunk_start_.push_back(b);
    }
  }
  if (!data_.empty()) chunk_start_.push_back(data_.size());
  has_i_.assign(x.size(), false);
  for (const Data& d : data_) has_i_[d.i] = true;
  j_start_.assign(x.size() + 1, 0);
  for (const Data& d : data_) ++j_start_[d.j + 1];
  for (std::size_t s = 0; s < x.size(); ++s) j_start_[s + 1] += j_start_[s];
  std::vector<std::size_t> fill(j_start_.begin(), j_start_.end() - 1);
  for (Data& d : data_) d.slot_j = static_cast<std::uint32_t>(fill[d.j]++);
  set_cell(cell.h());
}

void ExplicitBonds::set_cell(const Eigen::Matrix3d& h) {
  image_offset_.resize(3 * image_shift_.size());
  for (std::size_t k = 0; k < image_shift_.size(); ++k) {
    const Eigen::Vector3d t = h * image_shift_[k].cast<double>();
    for (int a = 0; a < 3; ++a) image_offset_[3 * k + a] = t[a];
  }
}

Eigen::Vector3d ExplicitBonds::branch(std::size_t b, const SphereFrame* frames) const {
  const Data& d = data_[b];
  return frames[d.j].x + Eigen::Map<const Eigen::Vector3d>(&image_offset_[3 * d.image]) -
         frames[d.i].x;
}

// Bonds ahead whose sphere-j frame is prefetched.
constexpr std::size_t kPrefetch = 8;

template <bool kMeasure>
[[gnu::always_inline]] inline void ExplicitBonds::compute_range(std::size_t begin, std::size_t end,
                                                                const SphereFrame* frames,
                                                                SphereLoad* on_i, SphereLoad* on_j,
                                                                PairSums* sums, bool energy) const {
  // Plain scalar code on raw arrays: the compiler keeps it all in registers, and each bond
  // reads its 96-byte record and the two 96-byte sphere frames once.
  double s00 = 0, s01 = 0, s02 = 0, s10 = 0, s11 = 0, s12 = 0, s20 = 0, s21 = 0, s22 = 0;
  double fsum = 0.0, esum = 0.0;
  // Running sum over the current run of bonds of equal sphere i.
  double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
  const double* offsets = image_offset_.data();
  for (std::size_t b = begin; b < end; ++b) {
    const Data& d = data_[b];
    if (b + kPrefetch < end) {  // sphere j of a later bond: its frame is the likely cache miss
      const char* ahead = reinterpret_cast<const char*>(&frames[data_[b + kPrefetch].j]);
      __builtin_prefetch(ahead);
      __builtin_prefetch(ahead + 64);
    }
    const SphereFrame& fi = frames[d.i];
    const SphereFrame& fj = frames[d.j];
    const double* xi = fi.x.data();
    const double* xj = fj.x.data();
    const double* t = offsets + 3 * d.image;
    const double lx = xj[0] + t[0] - xi[0];
    const double ly = xj[1] + t[1] - xi[1];
    const double lz = xj[2] + t[2] - xi[2];
    const double length = std::sqrt(lx * lx + ly * ly + lz * lz);
    const double inv = 1.0 / length;
    const double nx = lx * inv, ny = ly * inv, nz = lz * inv;
    // Q is column-major: Q(r, c) = q[r + 3 c].
    const double* qi = fi.Q.data();
    const double* qj = fj.Q.data();
    const double mx = d.n0[0], my = d.n0[1], mz = d.n0[2];
    const double pix = qi[0] * mx + qi[3] * my + qi[6] * mz;
    const double piy = qi[1] * mx + qi[4] * my + qi[7] * mz;
    const double piz = qi[2] * mx + qi[5] * my + qi[8] * mz;
    const double pjx = qj[0] * mx + qj[3] * my + qj[6] * mz;
    const double pjy = qj[1] * mx + qj[4] * my + qj[7] * mz;
    const double pjz = qj[2] * mx + qj[5] * my + qj[8] * mz;
    // Lever arms are stored relative to L0: a = lever L0 at rest, lever |l| for the torques.
    const double ai0 = d.lever_i * d.rest, aj0 = d.lever_j * d.rest;
    const double dx = lx - ai0 * pix - aj0 * pjx;
    const double dy = ly - ai0 * piy - aj0 * pjy;
    const double dz = lz - ai0 * piz - aj0 * pjz;
    const double un = length - d.rest;
    const double dn = dx * nx + dy * ny + dz * nz;
    const double usx = dx - dn * nx, usy = dy - dn * ny, usz = dz - dn * nz;
    const double fn = d.normal * un;
    const double fx = fn * nx + d.shear * usx;
    const double fy = fn * ny + d.shear * usy;
    const double fz = fn * nz + d.shear * usz;
    // R = Q_j Q_i^T, R(r, c) = sum_k Q_j(r, k) Q_i(c, k); only its skew part is needed.
    const double r21 = qj[2] * qi[1] + qj[5] * qi[4] + qj[8] * qi[7];
    const double r12 = qj[1] * qi[2] + qj[4] * qi[5] + qj[7] * qi[8];
    const double r02 = qj[0] * qi[2] + qj[3] * qi[5] + qj[6] * qi[8];
    const double r20 = qj[2] * qi[0] + qj[5] * qi[3] + qj[8] * qi[6];
    const double r10 = qj[1] * qi[0] + qj[4] * qi[3] + qj[7] * qi[6];
    const double r01 = qj[0] * qi[1] + qj[3] * qi[4] + qj[6] * qi[7];
    const double wx = 0.5 * (r21 - r12), wy = 0.5 * (r02 - r20), wz = 0.5 * (r10 - r01);
    const double wn = wx * nx + wy * ny + wz * nz;
    const double wbx = wx - wn * nx, wby = wy - wn * ny, wbz = wz - wn * nz;
    const double mt = d.twisting * wn;
    const double momx = d.bending * wbx + mt * nx;
    const double momy = d.bending * wby + mt * ny;
    const double momz = d.bending * wbz + mt * nz;
    const double ai = d.lever_i * length, aj = d.lever_j * length;
    const double cx = ny * fz - nz * fy, cy = nz * fx - nx * fz, cz = nx * fy - ny * fx;
    sfx += fx;
    sfy += fy;
    sfz += fz;
    stx += ai * cx + momx;
    sty += ai * cy + momy;
    stz += ai * cz + momz;
    if (b + 1 == end || data_[b + 1].i != d.i) {
      double* fo = on_i[d.i].force.data();
      double* to = on_i[d.i].torque.data();
      fo[0] = sfx;
      fo[1] = sfy;
      fo[2] = sfz;
      to[0] = stx;
      to[1] = sty;
      to[2] = stz;
      sfx = sfy = sfz = stx = sty = stz = 0.0;
    }
    double* fo = on_j[d.slot_j].force.data();
    double* to = on_j[d.slot_j].torque.data();
    fo[0] = -fx;
    fo[1] = -fy;
    fo[2] = -fz;
    to[0] = aj * cx - momx;
    to[1] = aj * cy - momy;
    to[2] = aj * cz - momz;
    if constexpr (kMeasure) {
      s00 += fx * lx;
      s01 += fx * ly;
      s02 += fx * lz;
      s10 += fy * lx;
      s11 += fy * ly;
      s12 += fy * lz;
      s20 += fz * lx;
      s21 += fz * ly;
      s22 += fz * lz;
      fsum += std::sqrt(fx * fx + fy * fy + fz * fz);
      if (energy) {
        esum += 0.5 * (d.normal * un * un + d.shear * (usx * usx + usy * usy + usz * usz) +
                       d.bending * (wbx * wbx + wby * wby + wbz * wbz) + d.twisting * wn * wn);
      }
    }
  }
  if constexpr (kMeasure) {
    Eigen::Matrix3d m;
    m << s00, s01, s02, s10, s11, s12, s20, s21, s22;
    sums->moment += m;
    sums->force_magnitude += fsum;
    sums->loaded_pairs += static_cast<double>(end - begin);
    sums->energy += esum;
  }
}

void ExplicitBonds::compute(std::size_t chunk, const SphereFrame* frames, SphereLoad* on_i,
                            SphereLoad* on_j, PairSums* sums, bool energy) const {
  const std::size_t begin = chunk_start_[chunk], end = chunk_start_[chunk + 1];
  if (has_avx2_fma()) {
    if (sums) {
      compute_range_avx2<true>(begin, end, frames, on_i, on_j, sums, energy);
    } else {
      compute_range_avx2<false>(begin, end, frames, on_i, on_j, nullptr, false);
    }
    return;
  }
  if (sums) {
    compute_range<true>(begin, end, frames, on_i, on_j, sums, energy);
  } else {
    compute_range<false>(begin, end, frames, on_i, on_j, nullptr, false);
  }
}

template <bool kMeasure>
void ExplicitBonds::compute_range_avx2(std::size_t begin, std::size_t end,
                                       const SphereFrame* frames, SphereLoad* on_i,
                                       SphereLoad* on_j, PairSums* sums, bool energy) const {
  compute_range<kMeasure>(begin, end, frames, on_i, on_j, sums, energy);
}

std::vector<PairLoad> ExplicitBonds::loads(const SphereFrame* frames) const {
  std::vector<PairLoad> out(data_.size());
  std::vector<SphereLoad> on_i(has_i_.size()), on_j(data_.size());
  for (std::size_t b = 0; b < data_.size(); ++b) {
    // One bond at a time, so that on_i holds that bond's own load; the same code as compute().
    if (has_avx2_fma()) {
      compute_range_avx2<false>(b, b + 1, frames, on_i.data(), on_j.data(), nullptr, false);
    } else {
      compute_range<false>(b, b + 1, frames, on_i.data(), on_j.data(), nullptr, false);
    }
    out[b].force = on_i[data_[b].i].force;
    out[b].torque_i = on_i[data_[b].i].torque;
    out[b].torque_j = on_j[data_[b].slot_j].torque;
  }
  return out;
}

void ExplicitBonds::add_diagonal_blocks(const SphereFrame* frames,
                                        std::vector<Matrix6d>& blocks) const {
  for (std::size_t b = 0; b < data_.size(); ++b) {
    const Data& d = data_[b];
    const Eigen::Vector3d n = branch(b, frames).normalized();
    if (d.i == d.j) {
      // A sphere bonded to its own image: translations cancel, B = [[0, (a_i + a_j) N], [0, 0]].
      const Eigen::Matrix3d N = cross_matrix(n);
      const Eigen::Matrix3d Dt =
          d.shear * Eigen::Matrix3d::Identity() + (d.normal - d.shear) * n * n.transpose();
      const double a = (d.lever_i + d.lever_j) * d.rest;
      blocks[d.i].bottomRightCorner<3, 3>() += a * a * N.transpose() * Dt * N;
      continue;
    }
    blocks[d.i] += pair_block(n, d.lever_i * d.rest, d.normal, d.shear, d.bending, d.twisting);
    blocks[d.j] += pair_block(-n, d.lever_j * d.rest, d.normal, d.shear, d.bending, d.twisting);
  }
}

Matrix6d ExplicitBonds::affine_stiffness(const SphereFrame* frames, double volume) const {
  Eigen::Matrix3d unit[6];
  for (int k = 0; k < 6; ++k) unit[k] = voigt_unit_strain(k);
  Matrix6d A = Matrix6d::Zero();
  for (std::size_t b = 0; b < data_.size(); ++b) {
    const Data& d = data_[b];
    const Eigen::Vector3d l = branch(b, frames);
    const Eigen::Vector3d n = l.normalized();
    const Eigen::Matrix3d D =
        d.shear * Eigen::Matrix3d::Identity() + (d.normal - d.shear) * n * n.transpose();
    Eigen::Matrix<double, 3, 6> affine;
    for (int k = 0; k < 6; ++k) affine.col(k) = unit[k] * l;
    A.noalias() += affine.transpose() * D * affine;
  }
  return A / volume;
}

}  // namespace dem
