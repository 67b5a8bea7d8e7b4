// BiCGStab on the per-bond 12x12 operators B_F^T D B_k of Yade's kinematics.
// SPDX-License-Identifier: MIT
#include "core/statics/ratcheting_solver.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/parallel.hpp"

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

  // y_c = K x_c for several vectors at once: each bond's K is read once for all of them (the
  // solve is bound by reading K), and every y_c gets the sums a single product would give.
  std::vector<Vector> apply(const std::vector<const Vector*>& x) const {
    std::vector<Vector> y(x.size(), Vector::Zero(dofs()));
    Eigen::Matrix<double, 12, 1> q;
    for (const BondTerms& t : terms_) {
      for (std::size_t c = 0; c < x.size(); ++c) {
        q << x[c]->segment<6>(6 * t.i), x[c]->segment<6>(6 * t.j);
        const Eigen::Matrix<double, 12, 1> f = t.K * q;
        y[c].segment<6>(6 * t.i) += f.head<6>();
        y[c].segment<6>(6 * t.j) += f.tail<6>();
      }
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

// Right-preconditioned BiCGStab from zero for one load case, run until |b - K x| <= tolerance *
// scale, as steps around the products with K so that several cases can share them (lockstep).
class CaseSolve {
 public:
  CaseSolve(const Operator& K, Vector b, double scale, const RatchetingSolverOptions& o)
      : K_(K), o_(o), b_(std::move(b)), norm_b_(scale) {
    x = Vector::Zero(K.dofs());
    r_ = b_;
    r0_ = b_;
    p_ = Vector::Zero(K.dofs());
    v_ = Vector::Zero(K.dofs());
    relative = b_.norm() / norm_b_;
    is_done = !(relative > o.tolerance);
  }

  // Iteration `k` up to the first product: the vector to multiply by K.
  const Vector& direction(int k) {
    iterations = k;
    const double rho_new = r0_.dot(r_);
    const double beta = (rho_new / rho_) * (alpha_ / omega_);
    rho_ = rho_new;
    p_ = r_ + beta * (p_ - omega_ * v_);
    p_hat_ = K_.precondition(p_);
    return p_hat_;
  }
  // With v = K p_hat: the vector of the second product.
  const Vector& half_step(Vector v) {
    v_ = std::move(v);
    alpha_ = rho_ / r0_.dot(v_);
    s_ = r_ - alpha_ * v_;
    s_hat_ = K_.precondition(s_);
    return s_hat_;
  }
  // With t = K s_hat: the step; true if the true residual is to be checked (K x wanted).
  bool step(const Vector& t) {
    omega_ = t.dot(s_) / t.dot(t);
    x += alpha_ * p_hat_ + omega_ * s_hat_;
    r_ = s_ - omega_ * t;
    // The true residual, so the stopping rule does not trust the recurrence.
    const bool is_check = iterations % 10 == 0 || r_.norm() <= o_.tolerance * norm_b_;
    if (!is_check && iterations == o_.max_iterations) is_done = true;
    return is_check;
  }
  void check(const Vector& Kx) {
    relative = (b_ - Kx).norm() / norm_b_;
    if (relative <= o_.tolerance || iterations == o_.max_iterations) is_done = true;
  }

  Vector x;
  double relative = 0.0;  // |b - K x| / scale at the last check
  int iterations = 0;
  bool is_done = false;

 private:
  const Operator& K_;
  const RatchetingSolverOptions& o_;
  Vector b_, r_, r0_, p_, v_, p_hat_, s_, s_hat_;
  double norm_b_, rho_ = 1.0, alpha_ = 1.0, omega_ = 1.0;
};

// Runs the cases in lockstep, the products of all unfinished ones in one pass over K. Each case
// follows its own iterates and stops on its own, exactly as if it ran alone.
void solve_in_lockstep(const Operator& K, std::vector<CaseSolve*> cases, int max_iterations) {
  for (int k = 1; k <= max_iterations; ++k) {
    std::vector<CaseSolve*> active;
    for (CaseSolve* c : cases)
      if (!c->is_done) active.push_back(c);
    if (active.empty()) return;
    std::vector<const Vector*> in;
    for (CaseSolve* c : active) in.push_back(&c->direction(k));
    std::vector<Vector> out = K.apply(in);
    for (std::size_t c = 0; c < active.size(); ++c)
      in[c] = &active[c]->half_step(std::move(out[c]));
    out = K.apply(in);
    std::vector<CaseSolve*> checked;
    in.clear();
    for (std::size_t c = 0; c < active.size(); ++c) {
      if (active[c]->step(out[c])) {
        checked.push_back(active[c]);
        in.push_back(&active[c]->x);
      }
    }
    if (checked.empty()) continue;
    const std::vector<Vector> Kx = K.apply(in);
    for (std::size_t c = 0; c < checked.size(); ++c) checked[c]->check(Kx[c]);
  }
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
  // The load cases are independent solves. Each runs with serial sums in its own order, in
  // lockstep with the others of its thread (sharing the passes over K), so the result is
  // bitwise that of one case at a time for any thread count: the cases are split into one
  // contiguous group per thread (up to six threads busy).
  const int cases = options.cases;
  std::vector<CaseSolve> solves;
  std::vector<Eigen::Matrix3d> G(cases);
  solves.reserve(cases);
  for (int k = 0; k < cases; ++k) {
    G[k] = unit_voigt_strain(k);
    double scale = 0.0;
    Vector b = K.load(G[k], scale);
    solves.emplace_back(K, std::move(b), scale, options);
  }
  const int groups = std::max(1, std::min(cases, max_threads()));
#pragma omp parallel for schedule(static, 1) num_threads(groups)
  for (int g = 0; g < groups; ++g) {
    std::vector<CaseSolve*> mine;
    for (int k = g * cases / groups; k < (g + 1) * cases / groups; ++k) mine.push_back(&solves[k]);
    solve_in_lockstep(K, mine, options.max_iterations);
  }
  std::vector<int> iterations(cases, 0);
  std::vector<double> relative(cases, 0.0);
  std::vector<Eigen::Matrix3d> sigma(cases);
  for (int k = 0; k < cases; ++k) {
    iterations[k] = solves[k].iterations;
    relative[k] = solves[k].relative;
    sigma[k] = K.stress(G[k], solves[k].x, op.volume());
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
