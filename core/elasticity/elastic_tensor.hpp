// Virtual laboratory tests and symmetry projections of a 6x6 stiffness tensor.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>

#include "core/types.hpp"

namespace dem {

/// Results of the virtual laboratory tests of the paper (section 3.7), computed exactly from C
/// (Voigt order 11, 22, 33, 23, 13, 12; engineering shear strains).
struct LabTests {
  /// E_i from uniaxial tension along i with the two lateral normal stresses zero and the shear
  /// strains held at zero (the static counterpart of the servo-controlled test) [Pa].
  Eigen::Vector3d E = Eigen::Vector3d::Zero();
  /// nu(i, j) = -eps_j / eps_i in that test (the uniaxial Poisson ratio); diagonal 0 [-].
  Eigen::Matrix3d nu = Eigen::Matrix3d::Zero();
  /// G_23, G_13, G_12 from simple shear with every other strain held at zero: C44, C55, C66 [Pa].
  Eigen::Vector3d G = Eigen::Vector3d::Zero();
};

/// Isotropic moduli; K is the bulk modulus [Pa], nu dimensionless.
struct IsotropicModuli {
  double E = 0.0, nu = 0.0, G = 0.0, K = 0.0;
};

/// @throws NumericalError if the normal 3x3 block of C is not positive definite.
LabTests lab_tests(const Matrix6d& C);

/// Uniaxial tests from the normal 3x3 block only (E and nu; G left 0).
LabTests uniaxial_tests(const Eigen::Matrix3d& normal_block);

/// The paper's isotropic values: E = mean of the three E_i, nu = mean of the six uniaxial
/// nu_ij = -eps_lat/eps_ax, G = mean of the three simple-shear G_ij; K = E / (3 (1 - 2 nu)).
IsotropicModuli lab_average(const LabTests& tests);

/// Paper Eq. 3: the cubic tensor C11 = E(1-nu)/((1+nu)(1-2nu)), C12 = E nu/((1+nu)(1-2nu)),
/// C44 = G, built from the lab-test averages [Pa].
Matrix6d cubic_tensor(const IsotropicModuli& lab);

/// Paper Eq. 4: the orthotropic tensor built from the nine lab values E_i, nu_ij, G_ij (the
/// inverse of the orthotropic compliance S_ii = 1/E_i, S_ij = -nu_ij/E_i, S_44 = 1/G_23, ...).
Matrix6d orthotropic_tensor(const LabTests& tests);

/// Voigt (uniform strain) isotropic average of C: K_V, G_V from the tensor invariants.
IsotropicModuli voigt_average(const Matrix6d& C);
/// Reuss (uniform stress) isotropic average from S = C^-1.
IsotropicModuli reuss_average(const Matrix6d& C);
/// Hill average: K and G the means of the Voigt and Reuss values.
IsotropicModuli hill_average(const Matrix6d& C);

/// The cubic means C11 = (C11 + C22 + C33) / 3, C12 = (C12 + C13 + C23) / 3,
/// C44 = (C44 + C55 + C66) / 3 of a tensor [Pa].
Eigen::Vector3d cubic_means(const Matrix6d& C);

/// Zener ratio 2 C44 / (C11 - C12) with cubic means of the entries; 1 for isotropy [-].
double zener_ratio(const Matrix6d& C);
/// Universal anisotropy index A^U = 5 G_V/G_R + K_V/K_R - 6 >= 0; 0 for isotropy [-].
double universal_anisotropy(const Matrix6d& C);
/// Distance of C from its Voigt isotropic projection in the tensor (Mandel) norm, relative to
/// |C| [-].
double isotropy_distance(const Matrix6d& C);

/// Isotropic stiffness from E and nu [Pa].
Matrix6d isotropic_tensor(double E, double nu);

/// Moduli completed from K and G: E = 9KG/(3K+G), nu = (3K-2G)/(2(3K+G)).
IsotropicModuli from_bulk_shear(double K, double G);

}  // namespace dem
