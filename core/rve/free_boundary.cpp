// Free-cube tension tests: conjugate gradients with prescribed (Dirichlet) degrees of freedom on
// top of the matrix-free BondOperator.
// SPDX-License-Identifier: MIT
#include "core/rve/free_boundary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/statics/block_inverse.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/lockstep_pcg.hpp"

namespace dem {
namespace {

constexpr int kCases = 3;

// Stopping rule and step weights of the lockstep CG (detail::lockstep_pcg): stop once every
// case's residual norm has fallen to `tolerance` of its initial value.
class ResidualControl {
 public:
  ResidualControl(const double* res, std::size_t spheres, double tolerance)
      : res_(res),
        spheres_(spheres),
        tolerance_(tolerance),
        initial_(detail::case_dots<kCases>(res, res, spheres)) {}

  // The largest |res_r| / |res_r at the start| over the cases.
  double worst_residual() const {
    const std::array<double, kCases> now = detail::case_dots<kCases>(res_, res_, spheres_);
    double worst = 0.0;
    for (int r = 0; r < kCases; ++r)
      if (initial_[r] > 0.0) worst = std::max(worst, std::sqrt(now[r] / initial_[r]));
    return worst;
  }
  bool converged(const std::array<double, kCases>&) const {
    return !(worst_residual() > tolerance_);
  }
  std::array<double, kCases> step(const std::array<double, kCases>& rz,
                                  const std::array<double, kCases>& curvature) const {
    std::array<double, kCases> alpha{};
    for (int r = 0; r < kCases; ++r) alpha[r] = curvature[r] > 0.0 ? rz[r] / curvature[r] : 0.0;
    return alpha;
  }
  std::array<double, kCases> direction_weights(const std::array<double, kCases>& rz_new,
                                               const std::array<double, kCases>& rz) const {
    std::array<double, kCases> beta{};
    for (int r = 0; r < kCases; ++r) beta[r] = rz[r] > 0.0 ? rz_new[r] / rz[r] : 0.0;
    return beta;
  }

 private:
  const double* res_;
  std::size_t spheres_;
  double tolerance_;
  std::array<double, kCases> initial_;  // res . res at the start
};

// The largest connected cluster of the cut network, described as a one-component topology so
// that BondOperator treats it as the loaded set (its rigid motions are the null space of K).
NetworkTopology largest_cluster(std::size_t n, const std::vector<Bond>& bonds) {
  std::vector<std::vector<std::uint32_t>> adjacent(n);
  for (const Bond& b : bonds) {
    adjacent[b.i].push_back(b.j);
    adjacent[b.j].push_back(b.i);
  }
  std::vector<int> label(n, -1);
  std::vector<std::size_t> size;
  std::vector<std::uint32_t> queue;
  for (std::size_t root = 0; root < n; ++root) {
    if (label[root] >= 0 || adjacent[root].empty()) continue;
    const int id = static_cast<int>(size.size());
    queue.assign(1, static_cast<std::uint32_t>(root));
    label[root] = id;
    for (std::size_t head = 0; head < queue.size(); ++head)
      for (std::uint32_t q : adjacent[queue[head]])
        if (label[q] < 0) {
          label[q] = id;
          queue.push_back(q);
        }
    size.push_back(queue.size());
  }
  if (size.empty()) throw InputError("free boundary: the cut cube has no bonded cluster");
  const int best = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  NetworkTopology topo;
  topo.component.assign(n, -1);
  for (std::size_t p = 0; p < n; ++p)
    if (label[p] == best) topo.component[p] = 0;
  topo.spanning_components = 1;
  topo.loaded_spheres = size[best];
  return topo;
}

}  // namespace

FreeBoundaryResult free_boundary_tests(const Packing& packing, const std::vector<Bond>& bonds,
                                       const FreeBoundaryOptions& options) {
  FreeBoundaryResult result;
  std::vector<Bond> inside;
  inside.reserve(bonds.size());
  for (const Bond& b : bonds) {
    if (b.image.isZero()) {
      inside.push_back(b);
    } else {
      ++result.cut_bonds;
    }
  }
  // Positions in the primary cell, so that image-free bonds are the bonds inside the cube.
  std::vector<Eigen::Vector3d> x(packing.x.size());
  for (std::size_t p = 0; p < x.size(); ++p) x[p] = packing.x[p];
  const NetworkTopology topo = largest_cluster(x.size(), inside);
  const BondOperator op(packing.cell, x, packing.radius, inside, topo);
  const std::size_t spheres = op.sphere_count();
  result.spheres = spheres;
  result.bonds = op.bond_count();

  // Layers: bottom/top along each axis, within `thickness` of the extreme centre coordinates.
  double mean_r = 0.0;
  for (std::size_t s = 0; s < spheres; ++s) mean_r += packing.radius[op.sphere_of(s)];
  mean_r /= static_cast<double>(spheres);
  const double thickness = options.layer_thickness * 2.0 * mean_r;
  std::array<std::vector<char>, 3> bottom, top;
  std::array<double, 3> bottom_mean{}, top_mean{};
  for (int d = 0; d < 3; ++d) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t s = 0; s < spheres; ++s) {
      lo = std::min(lo, x[op.sphere_of(s)][d]);
      hi = std::max(hi, x[op.sphere_of(s)][d]);
    }
    bottom[d].assign(spheres, 0);
    top[d].assign(spheres, 0);
    std::size_t nb = 0, nt = 0;
    for (std::size_t s = 0; s < spheres; ++s) {
      const double c = x[op.sphere_of(s)][d];
      if (c < lo + thickness) {
        bottom[d][s] = 1;
        bottom_mean[d] += c;
        ++nb;
      } else if (c > hi - thickness) {
        top[d][s] = 1;
        top_mean[d] += c;
        ++nt;
      }
    }
    if (nb == 0 || nt == 0) throw InputError("free boundary: an empty platen layer");
    bottom_mean[d] /= static_cast<double>(nb);
    top_mean[d] /= static_cast<double>(nt);
  }

  // Unknowns (s, dof, case) at (6 s + dof) * 3 + case; case r prescribes u_r on the r-layers.
  constexpr int R = kCases;
  const std::size_t entries = spheres * 6 * R;
  std::vector<char> fixed(entries, 0);
  std::vector<double> q(entries, 0.0), res(entries), z(entries), p(entries), s(entries);
  std::array<double, 3> delta{};
  for (int r = 0; r < R; ++r) {
    delta[r] = 1.0e-4 * (top_mean[r] - bottom_mean[r]);
    for (std::size_t b = 0; b < spheres; ++b) {
      const std::size_t k = (b * 6 + r) * R + r;
      if (bottom[r][b] || top[r][b]) fixed[k] = 1;
      if (top[r][b]) q[k] = delta[r];
    }
  }
  op.apply<R>(q.data(), s.data());
  for (std::size_t k = 0; k < entries; ++k) res[k] = fixed[k] ? 0.0 : -s[k];

  // Block-Jacobi: a block with prescribed rows gets those rows and columns replaced by identity.
  const std::vector<Matrix6d> blocks = op.diagonal_blocks();
  std::vector<Matrix6d> inverse(spheres);
  std::map<std::pair<std::size_t, int>, Matrix6d> masked;
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < spheres; ++b) inverse[b] = invert_semidefinite(blocks[b]);
  for (std::size_t b = 0; b < spheres; ++b)
    for (int r = 0; r < R; ++r)
      if (fixed[(b * 6 + r) * R + r]) {
        Matrix6d m = blocks[b];
        m.row(r).setZero();
        m.col(r).setZero();
        m(r, r) = 1.0;
        masked[{b, r}] = invert_semidefinite(m);
      }
  auto apply = [&](const double* in, double* out) {
    op.apply<R>(in, out);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k)
      if (fixed[k]) out[k] = 0.0;
  };
  auto precondition = [&](std::size_t b) {
    for (int r = 0; r < R; ++r) {
      const bool is_fixed = fixed[(b * 6 + r) * R + r] != 0;
      const Matrix6d& inv = is_fixed ? masked.at({b, r}) : inverse[b];
      Vector6d rb;
      for (int d = 0; d < 6; ++d) rb[d] = res[(b * 6 + d) * R + r];
      const Vector6d zb = inv * rb;
      for (int d = 0; d < 6; ++d) z[(b * 6 + d) * R + r] = zb[d];
      if (is_fixed) z[(b * 6 + r) * R + r] = 0.0;
    }
  };
  ResidualControl control(res.data(), spheres, options.tolerance);
  result.iterations = detail::lockstep_pcg<R>(spheres, options.max_iterations,
                                              {q.data(), res.data(), z.data(), p.data(), s.data()},
                                              apply, precondition, control);
  result.relative_residual = control.worst_residual();
  result.converged = result.relative_residual <= options.tolerance;

  // Reactions: the energy gradient at the prescribed top-platen unknowns.
  op.apply<R>(q.data(), s.data());
  for (int r = 0; r < R; ++r) {
    double force = 0.0;
    for (std::size_t b = 0; b < spheres; ++b)
      if (top[r][b]) force += s[(b * 6 + r) * R + r];
    const double area = packing.cell.volume() / packing.cell.width(r);
    const double strain = delta[r] / (top_mean[r] - bottom_mean[r]);
    result.tests.E[r] = force / area / strain;
    for (int e = 0; e < 3; ++e) {
      if (e == r) continue;
      double u_bottom = 0.0, u_top = 0.0;
      std::size_t nb = 0, nt = 0;
      for (std::size_t b = 0; b < spheres; ++b) {
        const double u = q[(b * 6 + e) * R + r];
        if (bottom[e][b]) {
          u_bottom += u;
          ++nb;
        } else if (top[e][b]) {
          u_top += u;
          ++nt;
        }
      }
      const double lateral = (u_top / nt - u_bottom / nb) / (top_mean[e] - bottom_mean[e]);
      result.tests.nu(r, e) = -lateral / strain;
    }
  }
  result.isotropic = lab_average(result.tests);
  result.isotropic.G = 0.0;
  result.isotropic.K = 0.0;
  return result;
}

}  // namespace dem
