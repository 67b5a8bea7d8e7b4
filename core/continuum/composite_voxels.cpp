// SPDX-License-Identifier: MIT
#include "core/continuum/composite_voxels.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/elasticity/voigt.hpp"
#include "core/error.hpp"

namespace dem {
namespace {

const double kSqrt2 = std::sqrt(2.0);

Eigen::Matrix3d tensor_of(const Vector6d& m) {
  Eigen::Matrix3d t;
  t << m(0), m(5) / kSqrt2, m(4) / kSqrt2, m(5) / kSqrt2, m(1), m(3) / kSqrt2, m(4) / kSqrt2,
      m(3) / kSqrt2, m(2);
  return t;
}

Vector6d mandel_of(const Eigen::Matrix3d& t) {
  Vector6d m;
  m << t(0, 0), t(1, 1), t(2, 2), kSqrt2 * t(1, 2), kSqrt2 * t(0, 2), kSqrt2 * t(0, 1);
  return m;
}

// sym(a ⊗ n) in Mandel form.
Vector6d sym_dyad(const Eigen::Vector3d& a, const Eigen::Vector3d& n) {
  return mandel_of(0.5 * (a * n.transpose() + n * a.transpose()));
}

// Length of [lo, hi] inside [a, b].
double overlap(double lo, double hi, double a, double b) {
  return std::max(0.0, std::min(hi, b) - std::max(lo, a));
}

struct PartialVoxel {
  std::size_t voxel;
  double fraction;
  Eigen::Vector3d normal;
};

}  // namespace

Matrix6d laminate_stiffness(const Matrix6d& Ca, const Matrix6d& Cb, double fa,
                            const Eigen::Vector3d& n) {
  if (!(fa >= 0.0 && fa <= 1.0)) throw std::invalid_argument("laminate: fraction not in [0, 1]");
  if (!(std::abs(n.norm() - 1.0) < 1e-9)) throw std::invalid_argument("laminate: |n| != 1");
  if (fa == 0.0) return Cb;
  if (fa == 1.0) return Ca;
  const double fb = 1.0 - fa;
  const Matrix6d dC = Ca - Cb;
  // Acoustic tensor of the "crossed" mixture; K a = (C_hat : sym(a ⊗ n)) n.
  const Matrix6d C_hat = fb * Ca + fa * Cb;
  Eigen::Matrix3d K;
  for (int i = 0; i < 3; ++i)
    K.col(i) = tensor_of(C_hat * sym_dyad(Eigen::Vector3d::Unit(i), n)) * n;
  const Eigen::Matrix3d K_inv = K.inverse();
  Matrix6d C = fa * Ca + fb * Cb;
  for (int k = 0; k < 6; ++k) {
    // The jump a of the displacement gradient that restores traction continuity for strain e_k.
    const Eigen::Vector3d a = -K_inv * (tensor_of(dC.col(k)) * n);
    C.col(k) += fa * fb * dC * sym_dyad(a, n);
  }
  return 0.5 * (C + C.transpose());
}

VoxelMaterials voxelise_inclusions(const Cell& cell, const Inclusions& inclusions,
                                   const Matrix6d& matrix_voigt, const Matrix6d& inclusion_voigt,
                                   int resolution, int columns) {
  const Eigen::Matrix3d& h = cell.h();
  const double edge = h(0, 0);
  if (!((h - edge * Eigen::Matrix3d::Identity()).norm() <= 1e-12 * edge) || !(edge > 0.0))
    throw InputError("continuum reference: the cell must be an axis-aligned cube");
  if (resolution < 2) {
    std::ostringstream msg;
    msg << "resolution must be >= 2 voxels per edge, got " << resolution;
    throw InputError(msg.str());
  }
  if (columns < 1) throw InputError("voxel columns must be >= 1");
  const double voxel = edge / resolution;
  const double R = inclusions.radius;
  if (!inclusions.centre.empty() && !(R + voxel < 0.5 * edge)) {
    std::ostringstream msg;
    msg << "continuum reference: inclusion radius " << R << " m plus one voxel (" << voxel
        << " m) must stay below half the cell edge (" << 0.5 * edge << " m)";
    throw InputError(msg.str());
  }
  const std::size_t n = static_cast<std::size_t>(resolution);
  const auto wrap = [n](long i) {
    const long m = static_cast<long>(n);
    return static_cast<std::size_t>(((i % m) + m) % m);
  };

  std::vector<char> full(n * n * n, 0);
  std::vector<PartialVoxel> partial;
  for (const Eigen::Vector3d& c : inclusions.centre) {
    Eigen::Vector3i lo, hi;
    for (int d = 0; d < 3; ++d) {
      lo(d) = static_cast<int>(std::floor((c(d) - R) / voxel));
      hi(d) = static_cast<int>(std::floor((c(d) + R) / voxel));
    }
    for (int i = lo(0); i <= hi(0); ++i)
      for (int j = lo(1); j <= hi(1); ++j)
        for (int k = lo(2); k <= hi(2); ++k) {
          const Eigen::Vector3d corner = voxel * Eigen::Vector3d(i, j, k);
          Eigen::Vector3d near, far;
          for (int d = 0; d < 3; ++d) {
            near(d) = std::clamp(c(d), corner(d), corner(d) + voxel) - c(d);
            far(d) = std::max(std::abs(corner(d) - c(d)), std::abs(corner(d) + voxel - c(d)));
          }
          if (near.squaredNorm() >= R * R) continue;
          const std::size_t index = (wrap(i) * n + wrap(j)) * n + wrap(k);
          if (far.squaredNorm() <= R * R) {
            full[index] = 1;
            continue;
          }
          // Columns along x, each cut exactly by the sphere.
          double inside = 0.0;
          for (int a = 0; a < columns; ++a)
            for (int b = 0; b < columns; ++b) {
              const double y = corner(1) + (a + 0.5) * voxel / columns - c(1);
              const double z = corner(2) + (b + 0.5) * voxel / columns - c(2);
              const double rho2 = y * y + z * z;
              if (rho2 >= R * R) continue;
              const double half = std::sqrt(R * R - rho2);
              inside += overlap(c(0) - half, c(0) + half, corner(0), corner(0) + voxel);
            }
          const Eigen::Vector3d radial = corner + 0.5 * voxel * Eigen::Vector3d::Ones() - c;
          const double r = radial.norm();
          partial.push_back(
              {index, inside / (voxel * columns * columns),
               r > 1e-12 * voxel ? Eigen::Vector3d(radial / r) : Eigen::Vector3d::UnitX()});
        }
  }

  VoxelMaterials out;
  out.resolution = resolution;
  out.edge = edge;
  out.material.assign(n * n * n, 0);
  out.stiffness = {voigt_to_mandel(matrix_voigt), voigt_to_mandel(inclusion_voigt)};
  const bool void_phase = inclusion_voigt.isZero(0.0);
  double inclusion_voxels = 0.0;
  for (std::size_t v = 0; v < full.size(); ++v)
    if (full[v]) {
      out.material[v] = 1;
      inclusion_voxels += 1.0;
    }
  // A voxel cut by two inclusions adds their fractions and takes the larger one's normal.
  std::stable_sort(partial.begin(), partial.end(),
                   [](const PartialVoxel& a, const PartialVoxel& b) { return a.voxel < b.voxel; });
  for (std::size_t p = 0; p < partial.size();) {
    const std::size_t v = partial[p].voxel;
    double fraction = 0.0, largest = -1.0;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
    for (; p < partial.size() && partial[p].voxel == v; ++p) {
      fraction += partial[p].fraction;
      if (partial[p].fraction > largest) {
        largest = partial[p].fraction;
        normal = partial[p].normal;
      }
    }
    if (full[v]) continue;
    fraction = std::min(fraction, 1.0);
    inclusion_voxels += fraction;
    if (fraction <= 0.0) continue;
    if (fraction >= 1.0) {
      out.material[v] = 1;
      continue;
    }
    out.material[v] = static_cast<std::uint32_t>(out.stiffness.size());
    // A laminate with a void layer has no normal stiffness at any fraction, which would grow a
    // pore by a shell of voxels: a voxel cut by a pore keeps its matrix fraction of the stiffness.
    out.stiffness.push_back(
        void_phase ? (1.0 - fraction) * out.stiffness[0]
                   : laminate_stiffness(out.stiffness[1], out.stiffness[0], fraction, normal));
    ++out.composite_voxels;
  }
  out.inclusion_fraction = inclusion_voxels / static_cast<double>(n * n * n);
  return out;
}

}  // namespace dem
