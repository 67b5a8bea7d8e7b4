// Lab tests, averages and symmetry projections of stiffness tensors.
// SPDX-License-Identifier: MIT
#include "core/elasticity/elastic_tensor.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/error.hpp"

namespace dem {

IsotropicModuli from_bulk_shear(double K, double G) {
  IsotropicModuli m;
  m.K = K;
  m.G = G;
  m.E = 9.0 * K * G / (3.0 * K + G);
  m.nu = (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G));
  return m;
}

LabTests uniaxial_tests(const Eigen::Matrix3d& normal_block) {
  Eigen::LLT<Eigen::Matrix3d> llt(normal_block);
  if (llt.info() != Eigen::Success) {
    throw NumericalError("lab tests: the normal block of C is not positive definite");
  }
  const Eigen::Matrix3d S = llt.solve(Eigen::Matrix3d::Identity());
  LabTests t;
  for (int i = 0; i < 3; ++i) {
    t.E[i] = 1.0 / S(i, i);
    for (int j = 0; j < 3; ++j)
      if (j != i) t.nu(i, j) = -S(i, j) / S(i, i);
  }
  return t;
}

LabTests lab_tests(const Matrix6d& C) {
  LabTests t = uniaxial_tests(C.topLeftCorner<3, 3>());
  t.G = C.diagonal().tail<3>();
  return t;
}

IsotropicModuli lab_average(const LabTests& t) {
  IsotropicModuli m;
  m.E = t.E.mean();
  m.nu = t.nu.sum() / 6.0;
  m.G = t.G.mean();
  m.K = m.E / (3.0 * (1.0 - 2.0 * m.nu));
  return m;
}

Matrix6d isotropic_tensor(double E, double nu) {
  const double f = E / ((1.0 + nu) * (1.0 - 2.0 * nu));
  Matrix6d C = Matrix6d::Zero();
  C.topLeftCorner<3, 3>().setConstant(f * nu);
  for (int i = 0; i < 3; ++i) {
    C(i, i) = f * (1.0 - nu);
    C(i + 3, i + 3) = 0.5 * E / (1.0 + nu);
  }
  return C;
}

Matrix6d cubic_tensor(const IsotropicModuli& lab) {
  Matrix6d C = isotropic_tensor(lab.E, lab.nu);
  for (int i = 3; i < 6; ++i) C(i, i) = lab.G;
  return C;
}

Matrix6d orthotropic_tensor(const LabTests& t) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    S(i, i) = 1.0 / t.E[i];
    for (int j = 0; j < 3; ++j)
      if (j != i) S(i, j) = -t.nu(i, j) / t.E[i];
  }
  S = 0.5 * (S + S.transpose());  // nu_ij/E_i = nu_ji/E_j holds exactly for a symmetric C
  Matrix6d C = Matrix6d::Zero();
  C.topLeftCorner<3, 3>() = S.inverse();
  for (int i = 0; i < 3; ++i) C(i + 3, i + 3) = t.G[i];
  return C;
}

IsotropicModuli voigt_average(const Matrix6d& C) {
  const double a = C(0, 0) + C(1, 1) + C(2, 2);
  const double b = C(0, 1) + C(0, 2) + C(1, 2);
  const double c = C(3, 3) + C(4, 4) + C(5, 5);
  return from_bulk_shear((a + 2.0 * b) / 9.0, (a - b + 3.0 * c) / 15.0);
}

IsotropicModuli reuss_average(const Matrix6d& C) {
  const Matrix6d S = C.inverse();
  const double a = S(0, 0) + S(1, 1) + S(2, 2);
  const double b = S(0, 1) + S(0, 2) + S(1, 2);
  const double c = S(3, 3) + S(4, 4) + S(5, 5);
  return from_bulk_shear(1.0 / (a + 2.0 * b), 15.0 / (4.0 * a - 4.0 * b + 3.0 * c));
}

IsotropicModuli hill_average(const Matrix6d& C) {
  const IsotropicModuli v = voigt_average(C), r = reuss_average(C);
  return from_bulk_shear(0.5 * (v.K + r.K), 0.5 * (v.G + r.G));
}

Eigen::Vector3d cubic_means(const Matrix6d& C) {
  return {(C(0, 0) + C(1, 1) + C(2, 2)) / 3.0, (C(0, 1) + C(0, 2) + C(1, 2)) / 3.0,
          (C(3, 3) + C(4, 4) + C(5, 5)) / 3.0};
}

double zener_ratio(const Matrix6d& C) {
  const Eigen::Vector3d c = cubic_means(C);
  return 2.0 * c[2] / (c[0] - c[1]);
}

double universal_anisotropy(const Matrix6d& C) {
  const IsotropicModuli v = voigt_average(C), r = reuss_average(C);
  return 5.0 * v.G / r.G + v.K / r.K - 6.0;
}

double isotropy_distance(const Matrix6d& C) {
  Matrix6d mandel_scale = Matrix6d::Ones();
  mandel_scale.topRightCorner<3, 3>().setConstant(std::sqrt(2.0));
  mandel_scale.bottomLeftCorner<3, 3>().setConstant(std::sqrt(2.0));
  mandel_scale.bottomRightCorner<3, 3>().setConstant(2.0);
  const IsotropicModuli v = voigt_average(C);
  const Matrix6d iso = isotropic_tensor(v.E, v.nu);
  return (C - iso).cwiseProduct(mandel_scale).norm() / C.cwiseProduct(mandel_scale).norm();
}

}  // namespace dem
