// BiCGStab on the per-bond 12x12 operators B_F^T D B_k of Yade's kinematics.
// SPDX-License-Identifier: MIT
#include "core/statics/ratcheting_solver.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace dem {
namespace {

using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// Relative contact translation and rotation (rows) from (w_i, theta_i, w_j, theta_j) (columns).
Matrix6x12 kinematics(const Eigen::Vector3d& n, double alpha, double arm_i, double arm_j) {
  const Eigen::Matrix3d nn = n * n.transpose();
  const Eigen::Matrix3d translation = nn + alpha * (Eigen::Matrix3d::Identity() - nn);
  Matrix6x12 B = Matrix6x12::Zero();
  B.block<3, 3>(0, 0) = -translation;
  B.block<3, 3>(0, 3) = arm_i * skew(n);
  B.block<3, 3>(0, 6) = translation;
  B.block<3, 3>(0, 9) = arm_j * skew(n);
  B.block<3, 3>(3, 3) = -Eigen::Matrix3d::Identity();
  B.block<3, 3>(3, 9) = Eigen::Matrix3d::Identity();
  return B;
}

struct BondTerms {
  std::uint32_t i = 0, j = 0;  // loaded-sphere indices
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  Matrix12d K = Matrix12d::Zero();          // B_F^T D B_k
  Eigen::Matrix<double, 3, 3> translation;  // of B_k: du -> contact translation
  Eigen::Matrix<double, 3, 12> force;       // D_t B_k rows: the force on i from the dofs
};

using Vector = Eigen::VectorXd;

class Operator {
 public:
  Operator(const BondOperator& op, const std::vector<Bond>& bonds,
           const std::vector<double>& radius, bool ratcheting)
      : size_(op.sphere_count()) {
    std::vector<std::uint32_t> dof_of(radius.size(), UINT32_MAX);
    for (std::size_t s = 0; s < op.sphere_count(); ++s) dof_of[op.sphere_of(s)] = s;
    terms_.reserve(op.bond_count());
    blocks_.assign(size_, Matrix6d::Zero());
    for (std::size_t b = 0; b < op.bond_count(); ++b) {
      const BondOperator::InputBond in = op.input_bond(b);
      const Bond& bond = bonds[in.index];
      BondTerms t;
      t.i = dof_of[bond.i];
      t.j = dof_of[bond.j];
      t.l = in.reversed ? Eigen::Vector3d(-op.branch(b)) : op.branch(b);
      const double d = t.l.norm();
      const Eigen::Vector3d n = t.l / d;
      const double ri = radius[bond.i], rj = radius[bond.j], half_gap = 0.5 * (d - ri - rj);
      const Matrix6x12 BF = kinematics(n, 1.0, ri + half_gap, rj + half_gap);
      const Matrix6x12 BK =
          ratcheting ? kinematics(n, (ri + rj) / d, ri, rj) : BF;
      const Eigen::Matrix3d nn = n * n.transpose(), P = Eigen::Matrix3d::Identity() - nn;
      Matrix6d D = Matrix6d::Zero();
      D.block<3, 3>(0, 0) = bond.normal * nn + bond.shear * P;
      D.block<3, 3>(3, 3) = bond.twisting * nn + bond.bending * P;
      t.K = BF.transpose() * D * BK;
      t.translation = BK.block<3, 3>(0, 6);
      t.force = D.block<3, 3>(0, 0) * BK.topRows<3>();
      blocks_[t.i] += t.K.block<6, 6>(0, 0);
      blocks_[t.j] += t.K.block<6, 6>(6, 6);
      if (t.i == t.j) {  // a bond to the sphere's own image
        blocks_[t.i] += t.K.block<6, 6>(0, 6) + t.K.block<6, 6>(6, 0);
      }
      terms_.push_back(t);
    }
    inverse_.resize(size_);
    for (std::size_t s = 0; s < size_; ++s)
      inverse_[s] = blocks_[s].completeOrthogonalDecomposition().pseudoInverse();
  }

  std::size_t dofs() const { return 6 * size_; }

  Vector apply(const Vector& x) const {
    Vector y = Vector::Zero(dofs());
    Eigen::Matrix<double, 12, 1> q;
    for (const BondTerms& t : terms_) {
      q << x.segment<6>(6 * t.i), x.segment<6>(6 * t.j);
      const Eigen::Matrix<double, 12, 1> f = t.K * q;
      y.segment<6>(6 * t.i) += f.head<6>();
      y.segment<6>(6 * t.j) += f.tail<6>();
    }
    return y;
  }

  // b = -K's response to the macro translation G l (entering as w_j does); `scale` = the norm
  // of the bonds' own contributions before they cancel at the spheres (the residual's yardstick:
  // b itself vanishes where symmetry leaves nothing to relax).
  Vector load(const Eigen::Matrix3d& G, double& scale) const {
    Vector b = Vector::Zero(dofs());
    double sum = 0.0;
    for (const BondTerms& t : terms_) {
      const Eigen::Vector3d Gl = G * t.l;
      const Eigen::Matrix<double, 12, 1> f = t.K.middleCols<3>(6) * Gl;
      b.segment<6>(6 * t.i) -= f.head<6>();
      b.segment<6>(6 * t.j) -= f.tail<6>();
      sum += f.squaredNorm();
    }
    scale = std::sqrt(sum);
    return b;
  }

  Vector precondition(const Vector& r) const {
    Vector z(dofs());
    for (std::size_t s = 0; s < size_; ++s) z.segment<6>(6 * s) = inverse_[s] * r.segment<6>(6 * s);
    return z;
  }

  // (1/V) sum f_b (x) l_b with f_b the force on i: the contact force of the bond's deformation.
  Eigen::Matrix3d stress(const Eigen::Matrix3d& G, const Vector& x, double volume) const {
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 12, 1> q;
    for (const BondTerms& t : terms_) {
      q << x.segment<6>(6 * t.i), x.segment<6>(6 * t.j);
      q.segment<3>(6) += G * t.l;
      const Eigen::Vector3d f = t.force * q;
      sigma += f * t.l.transpose();
    }
    return sigma / volume;
  }

 private:
  std::size_t size_;
  std::vector<BondTerms> terms_;
  std::vector<Matrix6d> blocks_, inverse_;
};

// Right-preconditioned BiCGStab from zero until |b - K x| <= tolerance * scale; returns the
// iterations and sets relative = |b - K x| / scale.
int bicgstab(const Operator& K, const Vector& b, double scale, Vector& x,
             const RatchetingSolverOptions& o, double& relative) {
  x = Vector::Zero(K.dofs());
  Vector r = b, r0 = b, p = Vector::Zero(K.dofs()), v = Vector::Zero(K.dofs());
  const double norm_b = scale;
  double rho = 1.0, alpha = 1.0, omega = 1.0;
  relative = b.norm() / norm_b;
  if (!(relative > o.tolerance)) return 0;
  for (int k = 1; k <= o.max_iterations; ++k) {
    const double rho_new = r0.dot(r);
    const double beta = (rho_new / rho) * (alpha / omega);
    rho = rho_new;
    p = r + beta * (p - omega * v);
    const Vector p_hat = K.precondition(p);
    v = K.apply(p_hat);
    alpha = rho / r0.dot(v);
    const Vector s = r - alpha * v;
    const Vector s_hat = K.precondition(s);
    const Vector t = K.apply(s_hat);
    omega = t.dot(s) / t.dot(t);
    x += alpha * p_hat + omega * s_hat;
    r = s - omega * t;
    // The true residual, so the stopping rule does not trust the recurrence.
    if (k % 10 == 0 || r.norm() <= o.tolerance * norm_b) {
      relative = (b - K.apply(x)).norm() / norm_b;
      if (relative <= o.tolerance) return k;
    }
  }
  return o.max_iterations;
}

Eigen::Matrix3d unit_voigt_strain(int k) {
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  static const int a[6] = {0, 1, 2, 1, 0, 0}, c[6] = {0, 1, 2, 2, 2, 1};
  if (k < 3) {
    G(a[k], c[k]) = 1.0;
  } else {
    G(a[k], c[k]) = G(c[k], a[k]) = 0.5;  // engineering shear strain 1
  }
  return G;
}

}  // namespace

RatchetingSolution solve_ratcheting(const BondOperator& op, const std::vector<Bond>& bonds,
                                    const std::vector<double>& radius,
                                    const RatchetingSolverOptions& options) {
  const Operator K(op, bonds, radius, options.avoid_granular_ratcheting);
  // The load cases are independent solves, each run start to end by one thread with serial
  // sums: in parallel over the cases, the result is bitwise that of a serial run for any thread
  // count (up to six threads busy).
  const int cases = options.cases;
  std::vector<int> iterations(cases, 0);
  std::vector<double> relative(cases, 0.0);
  std::vector<Eigen::Matrix3d> sigma(cases);
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < cases; ++k) {
    const Eigen::Matrix3d G = unit_voigt_strain(k);
    Vector x;
    double scale = 0.0;
    const Vector b = K.load(G, scale);
    iterations[k] = bicgstab(K, b, scale, x, options, relative[k]);
    sigma[k] = K.stress(G, x, op.volume());
  }
  RatchetingSolution out;
  out.converged = true;
  static const int a[6] = {0, 1, 2, 1, 0, 0}, c[6] = {0, 1, 2, 2, 2, 1};
  for (int k = 0; k < cases; ++k) {
    out.iterations = std::max(out.iterations, iterations[k]);
    out.relative_residual = std::max(out.relative_residual, relative[k]);
    out.converged = out.converged && relative[k] <= options.tolerance;
    for (int m = 0; m < 6; ++m)
      out.C(m, k) = 0.5 * (sigma[k](a[m], c[m]) + sigma[k](c[m], a[m]));
  }
  const double scale = out.C.cwiseAbs().maxCoeff();
  out.asymmetry = (out.C - out.C.transpose()).cwiseAbs().maxCoeff() / scale;
  return out;
}

}  // namespace dem
