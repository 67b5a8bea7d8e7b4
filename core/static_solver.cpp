// Lockstep preconditioned conjugate gradients over the load cases of a periodic bond network.
// SPDX-License-Identifier: MIT
#include "core/static_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace dem {
namespace {

// Inverse of a diagonal block; a block that is only semi-definite (a sphere bonded to nothing but
// its own images) gets the pseudo-inverse, the missing directions being the null space.
Matrix6d invert_block(const Matrix6d& block) {
  Eigen::LLT<Matrix6d> llt(block);
  if (llt.info() == Eigen::Success) return llt.solve(Matrix6d::Identity());
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(block);
  const double cut = 1e-12 * eig.eigenvalues().cwiseAbs().maxCoeff();
  Vector6d inv = Vector6d::Zero();
  for (int k = 0; k < 6; ++k)
    if (eig.eigenvalues()[k] > cut) inv[k] = 1.0 / eig.eigenvalues()[k];
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

// Per-case dot products a_r . b_r of two R-wide vectors, in a fixed summation order.
template <int R>
std::array<double, R> dots(const std::vector<double>& a, const std::vector<double>& b,
                           std::size_t spheres) {
  const std::vector<double> s = deterministic_sum(spheres, R, [&](std::size_t p, double* acc) {
    const double* x = &a[p * 6 * R];
    const double* y = &b[p * 6 * R];
    for (int d = 0; d < 6; ++d)
      for (int r = 0; r < R; ++r) acc[r] += x[d * R + r] * y[d * R + r];
  });
  std::array<double, R> out;
  std::copy(s.begin(), s.end(), out.begin());
  return out;
}

// Per-case remaining-error estimate from the history of energy decreases of CG: the last decrease
// times rho/(1 - rho), rho the largest recent ratio of successive decreases.
struct ErrorEstimate {
  std::vector<double> decreases;
  double remaining() const {
    const std::size_t n = decreases.size();
    if (n < 3) return INFINITY;
    double rho = 0.0;
    for (std::size_t k = n - 2; k < n; ++k) {
      if (decreases[k - 1] > 0.0) rho = std::max(rho, decreases[k] / decreases[k - 1]);
    }
    rho = std::min(rho, 0.99);
    return decreases.back() * rho / (1.0 - rho);
  }
};

template <int R>
StaticSolution solve_cases(const BondOperator& op, const StaticSolverOptions& options) {
  const std::size_t spheres = op.sphere_count();
  const std::size_t entries = spheres * 6 * R;
  const double volume = op.volume();

  Eigen::Matrix3d strains[R];
  for (int r = 0; r < R; ++r) strains[r] = voigt_unit_strain(r);
  std::vector<double> load(entries), q(entries, 0.0), res(entries), z(entries), p(entries),
      s(entries);
  op.apply_macro<R>(strains, load.data());
  for (std::size_t k = 0; k < entries; ++k) res[k] = -load[k];

  std::vector<Matrix6d> inverse = op.diagonal_blocks();
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < spheres; ++b) inverse[b] = invert_block(inverse[b]);
  auto precondition_block = [&](std::size_t b) {
    Eigen::Map<const Eigen::Matrix<double, 6, R, Eigen::RowMajor>> rb(&res[b * 6 * R]);
    Eigen::Map<Eigen::Matrix<double, 6, R, Eigen::RowMajor>> zb(&z[b * 6 * R]);
    zb.noalias() = inverse[b] * rb;
  };

  const Matrix6d affine = op.affine_stiffness();
  const std::array<double, R> load_norm2 = dots<R>(load, load, spheres);
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < spheres; ++b) precondition_block(b);
  p = z;
  std::array<double, R> rz = dots<R>(res, z, spheres);
  std::array<ErrorEstimate, R> estimate;
  std::array<bool, R> done{};

  StaticSolution sol;
  sol.cases = R;
  int it = 0;
  double worst = INFINITY;
  for (; it < options.max_iterations; ++it) {
    // Errors are relative to the largest diagonal entry of the current C estimate.
    double scale = 0.0;
    for (int r = 0; r < R; ++r) {
      double relaxed = affine(r, r);
      for (double decrease : estimate[r].decreases) relaxed -= decrease;
      scale = std::max(scale, relaxed);
    }
    worst = 0.0;
    for (int r = 0; r < R; ++r) {
      // A load that vanishes (a lattice whose symmetry admits no relaxation) needs no iteration.
      if (!(rz[r] > 1e-300)) done[r] = true;
      if (!done[r]) worst = std::max(worst, estimate[r].remaining() / scale);
    }
    if (worst <= options.tolerance) break;
    op.apply<R>(p.data(), s.data());
    const std::array<double, R> ps = dots<R>(p, s, spheres);
    std::array<double, R> alpha{};
    for (int r = 0; r < R; ++r) {
      if (done[r] || !(ps[r] > 0.0)) continue;
      alpha[r] = rz[r] / ps[r];
      estimate[r].decreases.push_back(alpha[r] * rz[r] / volume);
    }
    // One fused pass: update q and the residual, precondition, and form r.z per case.
    const std::vector<double> rz_sum = deterministic_sum(spheres, R, [&](std::size_t b, double* acc) {
      const std::size_t row = b * 6 * R;
      for (int d = 0; d < 6; ++d)
        for (int r = 0; r < R; ++r) {
          q[row + d * R + r] += alpha[r] * p[row + d * R + r];
          res[row + d * R + r] -= alpha[r] * s[row + d * R + r];
        }
      precondition_block(b);
      for (int d = 0; d < 6; ++d)
        for (int r = 0; r < R; ++r) acc[r] += res[row + d * R + r] * z[row + d * R + r];
    });
    std::array<double, R> rz_new;
    std::copy(rz_sum.begin(), rz_sum.end(), rz_new.begin());
    std::array<double, R> beta{};
    for (int r = 0; r < R; ++r) beta[r] = (rz[r] > 0.0) ? rz_new[r] / rz[r] : 0.0;
    rz = rz_new;
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < spheres * 6; ++b)
      for (int r = 0; r < R; ++r) p[b * R + r] = z[b * R + r] + beta[r] * p[b * R + r];
  }
  sol.iterations = it;
  sol.converged = worst <= options.tolerance;
  sol.estimated_error = worst;

  // C from the energy of the final state; K q is the residual-consistent product.
  op.apply<R>(q.data(), s.data());
  const std::vector<double> cross = deterministic_sum(spheres, 2 * R * R, [&](std::size_t b,
                                                                              double* acc) {
    for (int d = 0; d < 6; ++d) {
      const std::size_t row = (b * 6 + d) * R;
      for (int k = 0; k < R; ++k)
        for (int l = 0; l < R; ++l) {
          acc[k * R + l] += load[row + k] * q[row + l];
          acc[R * R + k * R + l] += q[row + k] * s[row + l];
        }
    }
  });
  Eigen::Matrix<double, R, R> C;
  for (int k = 0; k < R; ++k)
    for (int l = 0; l < R; ++l)
      C(k, l) = affine(k, l) +
                (cross[k * R + l] + cross[l * R + k] + cross[R * R + k * R + l]) / volume;
  if (!C.allFinite()) throw NumericalError("static solver produced a non-finite stiffness");
  sol.asymmetry = (C - C.transpose()).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff();
  sol.C.topLeftCorner<R, R>() = 0.5 * (C + C.transpose());

  std::vector<double> gradient(entries);
  for (std::size_t k = 0; k < entries; ++k) gradient[k] = s[k] + load[k];
  const std::array<double, R> grad_norm2 = dots<R>(gradient, gradient, spheres);
  for (int r = 0; r < R; ++r) {
    if (load_norm2[r] > 0.0) {
      sol.relative_residual =
          std::max(sol.relative_residual, std::sqrt(grad_norm2[r] / load_norm2[r]));
    }
  }

  // Fields, with each spanning component's mean translation removed.
  const int components = op.component_count();
  sol.w.assign(R, std::vector<Eigen::Vector3d>(spheres));
  sol.theta.assign(R, std::vector<Eigen::Vector3d>(spheres));
  for (int r = 0; r < R; ++r) {
    std::vector<Eigen::Vector3d> mean(components, Eigen::Vector3d::Zero());
    std::vector<double> members(components, 0.0);
    for (std::size_t b = 0; b < spheres; ++b) {
      for (int a = 0; a < 3; ++a) {
        sol.w[r][b][a] = q[(b * 6 + a) * R + r];
        sol.theta[r][b][a] = q[(b * 6 + 3 + a) * R + r];
      }
      mean[op.component_of(b)] += sol.w[r][b];
      members[op.component_of(b)] += 1.0;
    }
    for (std::size_t b = 0; b < spheres; ++b)
      sol.w[r][b] -= mean[op.component_of(b)] / members[op.component_of(b)];
  }
  return sol;
}

}  // namespace

StaticSolution solve_static(const BondOperator& op, const StaticSolverOptions& options) {
  if (!(options.tolerance > 0.0) || options.max_iterations < 1) {
    throw std::invalid_argument("solve_static: tolerance must be > 0 and max_iterations >= 1");
  }
  return options.cases == LoadCases::all ? solve_cases<6>(op, options)
                                         : solve_cases<3>(op, options);
}

}  // namespace dem
