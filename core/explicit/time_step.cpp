// Critical time step bound and density scaling.
// SPDX-License-Identifier: MIT
#include "core/explicit/time_step.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

double max_eigenvalue(const Eigen::Matrix3d& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues()[2];
}

// lambda_max(S D S) for S = diag(s_t I, s_r I), and a cheap upper bound of it:
// lambda_max of [[a, b], [b, c]] with a, c the bounds of the diagonal blocks (Gershgorin rows)
// and b the Frobenius norm of the coupling block.
double scaled_bound(const Matrix6d& D, double st, double sr) {
  const double a = (st * st) * D.topLeftCorner<3, 3>().cwiseAbs().rowwise().sum().maxCoeff();
  const double c = (sr * sr) * D.bottomRightCorner<3, 3>().cwiseAbs().rowwise().sum().maxCoeff();
  const double b = st * sr * D.topRightCorner<3, 3>().norm();
  return 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
}

double scaled_max(const Matrix6d& D, double st, double sr) {
  Eigen::Matrix<double, 6, 1> s;
  s << st, st, st, sr, sr, sr;
  const Matrix6d S = s.asDiagonal() * D * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues()[5];
}

bool has_stiffness(const Matrix6d& D) { return D.diagonal().maxCoeff() > 0.0; }

// max over spheres of lambda_max(S_s D_s S_s) with per-sphere scalings; the exact 6x6 eigenvalue
// is computed only for spheres whose cheap bound can beat the current maximum.
double max_scaled_eigenvalue(const std::vector<Matrix6d>& blocks, const std::vector<double>& st,
                             const std::vector<double>& sr, std::size_t& arg) {
  std::vector<std::pair<double, std::size_t>> bound;
  bound.reserve(blocks.size());
  for (std::size_t s = 0; s < blocks.size(); ++s) {
    if (has_stiffness(blocks[s])) bound.emplace_back(scaled_bound(blocks[s], st[s], sr[s]), s);
  }
  std::sort(bound.begin(), bound.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  double best = 0.0;
  arg = bound.empty() ? 0 : bound.front().second;
  for (const auto& [u, s] : bound) {
    if (u <= best) break;
    const double e = scaled_max(blocks[s], st[s], sr[s]);
    if (e > best) {
      best = e;
      arg = s;
    }
  }
  return best;
}

}  // namespace

SphereInertia solid_sphere_inertia(const std::vector<double>& radius,
                                   const std::vector<double>& density) {
  if (radius.size() != density.size()) {
    throw std::invalid_argument("solid_sphere_inertia: one density per sphere is required");
  }
  SphereInertia in;
  in.mass.resize(radius.size());
  in.inertia.resize(radius.size());
  for (std::size_t s = 0; s < radius.size(); ++s) {
    const double r = radius[s], rho = density[s];
    if (!(r > 0.0) || !std::isfinite(r) || !(rho > 0.0) || !std::isfinite(rho)) {
      throw std::invalid_argument("solid_sphere_inertia: radius and density must be finite, > 0");
    }
    in.mass[s] = 4.0 / 3.0 * kPi * r * r * r * rho;
    in.inertia[s] = 0.4 * in.mass[s] * r * r;
  }
  return in;
}

CriticalTimeStep critical_time_step(const std::vector<Matrix6d>& blocks,
                                    const SphereInertia& inertia, double local_damping) {
  if (blocks.size() != inertia.mass.size() || blocks.size() != inertia.inertia.size()) {
    throw std::invalid_argument("critical_time_step: one block, mass and inertia per sphere");
  }
  if (!(local_damping >= 0.0 && local_damping < 1.0)) {
    throw std::invalid_argument("critical_time_step: local damping must be in [0, 1)");
  }
  std::vector<double> st(blocks.size()), sr(blocks.size());
  for (std::size_t s = 0; s < blocks.size(); ++s) {
    st[s] = 1.0 / std::sqrt(inertia.mass[s]);
    sr[s] = 1.0 / std::sqrt(inertia.inertia[s]);
  }
  CriticalTimeStep c;
  const double lambda = max_scaled_eigenvalue(blocks, st, sr, c.limiting_sphere);
  if (!(lambda > 0.0) || !std::isfinite(lambda)) {
    throw std::invalid_argument("critical_time_step: no sphere has any stiffness");
  }
  c.omega_bound = std::sqrt(2.0 * lambda);
  c.undamped = 2.0 / c.omega_bound;
  c.critical = c.undamped / std::sqrt(1.0 + local_damping);
  return c;
}

SphereInertia equalised_inertia(const std::vector<Matrix6d>& blocks, const SphereInertia& physical,
                                double dt, double safety, double local_damping) {
  if (!(dt > 0.0) || !(safety > 0.0 && safety <= 1.0)) {
    throw std::invalid_argument("equalised_inertia: dt must be > 0 and safety in (0, 1]");
  }
  const std::size_t n = blocks.size();
  std::vector<double> kt(n, 0.0), kr(n, 0.0), st(n, 1.0), sr(n, 1.0);
  for (std::size_t s = 0; s < n; ++s) {
    if (!has_stiffness(blocks[s])) continue;
    kt[s] = max_eigenvalue(blocks[s].topLeftCorner<3, 3>());
    kr[s] = max_eigenvalue(blocks[s].bottomRightCorner<3, 3>());
    st[s] = 1.0 / std::sqrt(kt[s]);
    sr[s] = 1.0 / std::sqrt(kr[s]);
  }
  std::size_t arg = 0;
  // With m = c kt, I = c kr: omega^2 <= 2 beta / c, beta = max lambda(S D S), S = diag(kt,
  // kr)^-1/2.
  const double beta = max_scaled_eigenvalue(blocks, st, sr, arg);
  const double undamped = dt * std::sqrt(1.0 + local_damping) / safety;
  const double c = 2.0 * beta * undamped * undamped / 4.0;
  SphereInertia scaled = physical;
  for (std::size_t s = 0; s < n; ++s) {
    if (kt[s] > 0.0 && kr[s] > 0.0) {
      scaled.mass[s] = c * kt[s];
      scaled.inertia[s] = c * kr[s];
    }
  }
  return scaled;
}

TimeStepChoice choose_time_step(double requested, const CriticalTimeStep& critical, double safety,
                                bool refuse) {
  if (!(safety > 0.0 && safety <= 1.0)) {
    std::ostringstream msg;
    msg << "time_step_safety must be in (0, 1], got " << safety;
    throw InputError(msg.str());
  }
  if (!(requested >= 0.0) || !std::isfinite(requested)) {
    std::ostringstream msg;
    msg << "time_step must be >= 0 s (0 = automatic), got " << requested;
    throw InputError(msg.str());
  }
  const double stable = safety * critical.critical;
  TimeStepChoice choice;
  std::ostringstream msg;
  msg.precision(4);
  if (requested == 0.0) {
    choice.dt = stable;
    msg << "time step " << stable << " s = safety " << safety << " x critical " << critical.critical
        << " s (stiffness bound, sphere " << critical.limiting_sphere << ")";
  } else if (requested > stable) {
    if (refuse) {
      msg << "time_step " << requested << " s is above the stable step " << stable << " s (safety "
          << safety << " x critical " << critical.critical << " s)";
      throw InputError(msg.str());
    }
    choice.dt = stable;
    choice.reduced = true;
    msg << "requested time step " << requested << " s is above the stable step; reduced to "
        << stable << " s = safety " << safety << " x critical " << critical.critical << " s";
  } else {
    choice.dt = requested;
    msg << "time step " << requested << " s as requested (stable up to " << stable << " s)";
  }
  choice.message = msg.str();
  return choice;
}

}  // namespace dem
