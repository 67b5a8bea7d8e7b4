// Matrix-free bond stiffness operator, coloured so that a parallel sweep is race-free and its sums
// do not depend on the thread count.
// SPDX-License-Identifier: MIT
#include "core/bond_operator.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <stdexcept>

#include "core/error.hpp"

namespace dem {
namespace {

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& n) {
  Eigen::Matrix3d N;
  N << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return N;
}

// Greedy edge colouring: each bond gets the lowest colour not yet used at either end.
std::vector<int> colour_bonds(std::size_t spheres, const std::vector<std::uint32_t>& ends_i,
                              const std::vector<std::uint32_t>& ends_j) {
  std::vector<std::vector<int>> used(spheres);
  std::vector<int> colour(ends_i.size());
  for (std::size_t b = 0; b < ends_i.size(); ++b) {
    const auto& ui = used[ends_i[b]];
    const auto& uj = used[ends_j[b]];
    int c = 0;
    while (std::find(ui.begin(), ui.end(), c) != ui.end() ||
           std::find(uj.begin(), uj.end(), c) != uj.end()) {
      ++c;
    }
    colour[b] = c;
    used[ends_i[b]].push_back(c);
    if (ends_j[b] != ends_i[b]) used[ends_j[b]].push_back(c);
  }
  return colour;
}

}  // namespace

Eigen::Matrix3d voigt_unit_strain(int k) {
  if (k < 0 || k > 5) throw std::invalid_argument("voigt_unit_strain: case must be 0..5");
  Eigen::Matrix3d e = Eigen::Matrix3d::Zero();
  if (k < 3) {
    e(k, k) = 1.0;
  } else {
    const int a = (k == 3) ? 1 : 0, b = (k == 5) ? 1 : 2;
    e(a, b) = e(b, a) = 0.5;
  }
  return e;
}

BondOperator::BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                           const std::vector<double>& radius, const std::vector<Bond>& bonds,
                           const NetworkTopology& topology)
    : volume_(cell.volume()) {
  if (topology.component.size() != x.size() || radius.size() != x.size()) {
    throw std::invalid_argument("BondOperator: positions, radii and topology differ in size");
  }
  if (topology.spanning_components == 0) {
    throw NumericalError(
        "bond network does not span the periodic cell: no bonded cluster connects to its own "
        "images in three independent directions (raise the gap ratio or densify the packing)");
  }
  component_count_ = static_cast<int>(topology.spanning_components);
  std::vector<std::uint32_t> dof_of(x.size(), UINT32_MAX);
  for (std::size_t p = 0; p < x.size(); ++p) {
    if (topology.component[p] >= 0) {
      dof_of[p] = static_cast<std::uint32_t>(sphere_of_dof_.size());
      sphere_of_dof_.push_back(static_cast<std::uint32_t>(p));
      component_.push_back(topology.component[p]);
    }
  }

  std::vector<BondData> loaded;
  loaded.reserve(bonds.size());
  for (const Bond& b : bonds) {
    if (dof_of[b.i] == UINT32_MAX) continue;  // a bond of an excluded cluster
    BondData d;
    d.i = dof_of[b.i];
    d.j = dof_of[b.j];
    d.l = cell.branch(x[b.i], x[b.j], b.image);
    const double length = d.l.norm();
    if (!(length > 0.0)) throw NumericalError("bond between coincident sphere centres");
    d.n = d.l / length;
    const double half_gap = 0.5 * (length - radius[b.i] - radius[b.j]);
    d.lever_i = radius[b.i] + half_gap;
    d.lever_j = radius[b.j] + half_gap;
    d.normal = b.normal;
    d.shear = b.shear;
    d.bending = b.bending;
    d.twisting = b.twisting;
    loaded.push_back(d);
  }
  std::vector<std::uint32_t> ends_i(loaded.size()), ends_j(loaded.size());
  for (std::size_t b = 0; b < loaded.size(); ++b) {
    ends_i[b] = loaded[b].i;
    ends_j[b] = loaded[b].j;
  }
  const std::vector<int> colour = colour_bonds(sphere_of_dof_.size(), ends_i, ends_j);
  const int colours = loaded.empty() ? 0 : *std::max_element(colour.begin(), colour.end()) + 1;
  color_start_.assign(colours + 1, 0);
  for (int c : colour) ++color_start_[c + 1];
  for (int c = 0; c < colours; ++c) color_start_[c + 1] += color_start_[c];
  bonds_.resize(loaded.size());
  std::vector<std::size_t> fill(color_start_.begin(), color_start_.end() - 1);
  for (std::size_t b = 0; b < loaded.size(); ++b) bonds_[fill[colour[b]]++] = loaded[b];
}

namespace {

// Force and moment of one bond from its relative displacement du and rotation dt, then the
// energy gradient added to the two spheres: i gets (-f, a_i f x n - m), j gets (f, a_j f x n + m).
template <int R>
inline void bond_gradient(const double nx, const double ny, const double nz, const double ai,
                          const double aj, const double normal, const double shear,
                          const double bending, const double twisting, const double* du,
                          const double* dt, double* oi, double* oj) {
#pragma omp simd
  for (int r = 0; r < R; ++r) {
    const double dux = du[r], duy = du[R + r], duz = du[2 * R + r];
    const double un = nx * dux + ny * duy + nz * duz;
    const double fx = shear * dux + (normal - shear) * un * nx;
    const double fy = shear * duy + (normal - shear) * un * ny;
    const double fz = shear * duz + (normal - shear) * un * nz;
    const double dtx = dt[r], dty = dt[R + r], dtz = dt[2 * R + r];
    const double tn = nx * dtx + ny * dty + nz * dtz;
    const double mx = bending * dtx + (twisting - bending) * tn * nx;
    const double my = bending * dty + (twisting - bending) * tn * ny;
    const double mz = bending * dtz + (twisting - bending) * tn * nz;
    const double cx = fy * nz - fz * ny, cy = fz * nx - fx * nz, cz = fx * ny - fy * nx;
    oi[r] -= fx;
    oi[R + r] -= fy;
    oi[2 * R + r] -= fz;
    oi[3 * R + r] += ai * cx - mx;
    oi[4 * R + r] += ai * cy - my;
    oi[5 * R + r] += ai * cz - mz;
    oj[r] += fx;
    oj[R + r] += fy;
    oj[2 * R + r] += fz;
    oj[3 * R + r] += aj * cx + mx;
    oj[4 * R + r] += aj * cy + my;
    oj[5 * R + r] += aj * cz + mz;
  }
}

}  // namespace

template <int R>
void BondOperator::apply(const double* in, double* out) const {
  const std::size_t entries = sphere_count() * 6 * R;
  const std::size_t colours = color_count();
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < entries; ++k) out[k] = 0.0;
    for (std::size_t c = 0; c < colours; ++c) {
#pragma omp for schedule(static)
      for (std::size_t b = color_start_[c]; b < color_start_[c + 1]; ++b) {
        const BondData& d = bonds_[b];
        const double* qi = in + d.i * 6 * R;
        const double* qj = in + d.j * 6 * R;
        const double nx = d.n.x(), ny = d.n.y(), nz = d.n.z();
        alignas(64) double du[3 * R], dt[3 * R];
#pragma omp simd
        for (int r = 0; r < R; ++r) {
          const double px = d.lever_i * qi[3 * R + r] + d.lever_j * qj[3 * R + r];
          const double py = d.lever_i * qi[4 * R + r] + d.lever_j * qj[4 * R + r];
          const double pz = d.lever_i * qi[5 * R + r] + d.lever_j * qj[5 * R + r];
          du[r] = qj[r] - qi[r] + (ny * pz - nz * py);
          du[R + r] = qj[R + r] - qi[R + r] + (nz * px - nx * pz);
          du[2 * R + r] = qj[2 * R + r] - qi[2 * R + r] + (nx * py - ny * px);
          dt[r] = qj[3 * R + r] - qi[3 * R + r];
          dt[R + r] = qj[4 * R + r] - qi[4 * R + r];
          dt[2 * R + r] = qj[5 * R + r] - qi[5 * R + r];
        }
        bond_gradient<R>(nx, ny, nz, d.lever_i, d.lever_j, d.normal, d.shear, d.bending,
                         d.twisting, du, dt, out + d.i * 6 * R, out + d.j * 6 * R);
      }
    }
  }
}

template <int R>
void BondOperator::apply_macro(const Eigen::Matrix3d* G, double* out) const {
  const std::size_t entries = sphere_count() * 6 * R;
  std::fill(out, out + entries, 0.0);
  const std::size_t colours = color_count();
#pragma omp parallel
  for (std::size_t c = 0; c < colours; ++c) {
#pragma omp for schedule(static)
    for (std::size_t b = color_start_[c]; b < color_start_[c + 1]; ++b) {
      const BondData& d = bonds_[b];
      alignas(64) double du[3 * R], dt[3 * R] = {};
      for (int r = 0; r < R; ++r) {
        const Eigen::Vector3d affine = G[r] * d.l;
        for (int a = 0; a < 3; ++a) du[a * R + r] = affine[a];
      }
      bond_gradient<R>(d.n.x(), d.n.y(), d.n.z(), d.lever_i, d.lever_j, d.normal, d.shear,
                       d.bending, d.twisting, du, dt, out + d.i * 6 * R, out + d.j * 6 * R);
    }
  }
}

Matrix6d BondOperator::affine_stiffness() const {
  Matrix6d A = Matrix6d::Zero();
  Eigen::Matrix3d unit[6];
  for (int k = 0; k < 6; ++k) unit[k] = voigt_unit_strain(k);
  for (const BondData& d : bonds_) {
    const Eigen::Matrix3d Du = d.shear * Eigen::Matrix3d::Identity() +
                               (d.normal - d.shear) * d.n * d.n.transpose();
    Eigen::Matrix<double, 3, 6> affine;
    for (int k = 0; k < 6; ++k) affine.col(k) = unit[k] * d.l;
    A.noalias() += affine.transpose() * Du * affine;
  }
  return A / volume_;
}

std::vector<Matrix6d> BondOperator::diagonal_blocks() const {
  std::vector<Matrix6d> blocks(sphere_count(), Matrix6d::Zero());
  for (const BondData& d : bonds_) {
    Matrix6d D = Matrix6d::Zero();
    const Eigen::Matrix3d nn = d.n * d.n.transpose();
    D.topLeftCorner<3, 3>() = d.shear * Eigen::Matrix3d::Identity() + (d.normal - d.shear) * nn;
    D.bottomRightCorner<3, 3>() =
        d.bending * Eigen::Matrix3d::Identity() + (d.twisting - d.bending) * nn;
    const Eigen::Matrix3d N = cross_matrix(d.n);
    Matrix6d Bi = Matrix6d::Zero(), Bj = Matrix6d::Zero();
    Bi.topLeftCorner<3, 3>() = -Eigen::Matrix3d::Identity();
    Bi.topRightCorner<3, 3>() = d.lever_i * N;
    Bi.bottomRightCorner<3, 3>() = -Eigen::Matrix3d::Identity();
    Bj.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity();
    Bj.topRightCorner<3, 3>() = d.lever_j * N;
    Bj.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity();
    if (d.i == d.j) {
      const Matrix6d B = Bi + Bj;
      blocks[d.i].noalias() += B.transpose() * D * B;
    } else {
      blocks[d.i].noalias() += Bi.transpose() * D * Bi;
      blocks[d.j].noalias() += Bj.transpose() * D * Bj;
    }
  }
  return blocks;
}

void BondOperator::bond_forces(const Eigen::Matrix3d& G, const std::vector<Eigen::Vector3d>& w,
                               const std::vector<Eigen::Vector3d>& theta,
                               std::vector<Eigen::Vector3d>& f,
                               std::vector<Eigen::Vector3d>& m) const {
  if (w.size() != sphere_count() || theta.size() != sphere_count()) {
    throw std::invalid_argument("bond_forces: one w and one theta per loaded sphere");
  }
  f.resize(bonds_.size());
  m.resize(bonds_.size());
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    const BondData& d = bonds_[b];
    const Eigen::Vector3d phi = d.lever_i * theta[d.i] + d.lever_j * theta[d.j];
    const Eigen::Vector3d du = G * d.l + w[d.j] - w[d.i] + d.n.cross(phi);
    const Eigen::Vector3d dt = theta[d.j] - theta[d.i];
    f[b] = d.shear * du + (d.normal - d.shear) * d.n.dot(du) * d.n;
    m[b] = d.bending * dt + (d.twisting - d.bending) * d.n.dot(dt) * d.n;
  }
}

Eigen::Matrix3d BondOperator::love_weber_stress(const std::vector<Eigen::Vector3d>& f) const {
  if (f.size() != bonds_.size()) throw std::invalid_argument("love_weber_stress: one f per bond");
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (std::size_t b = 0; b < bonds_.size(); ++b) sigma.noalias() += f[b] * bonds_[b].l.transpose();
  return sigma / volume_;
}

template void BondOperator::apply<1>(const double*, double*) const;
template void BondOperator::apply<3>(const double*, double*) const;
template void BondOperator::apply<6>(const double*, double*) const;
template void BondOperator::apply_macro<1>(const Eigen::Matrix3d*, double*) const;
template void BondOperator::apply_macro<3>(const Eigen::Matrix3d*, double*) const;
template void BondOperator::apply_macro<6>(const Eigen::Matrix3d*, double*) const;

}  // namespace dem
