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

// The bonds inside the cube: those that cross no periodic face.
std::vector<Bond> uncut_bonds(const std::vector<Bond>& bonds) {
  std::vector<Bond> inside;
  inside.reserve(bonds.size());
  for (const Bond& b : bonds)
    if (b.image.isZero()) inside.push_back(b);
  return inside;
}

// The sphere layers at the two faces normal to each axis: the loaded spheres whose centre lies
// within the layer thickness of the extreme centre coordinates, and the layers' mean coordinates.
struct FaceLayers {
  std::array<std::vector<char>, 3> bottom, top;  // per loaded sphere
  std::array<double, 3> bottom_mean{}, top_mean{};
  double distance(int d) const { return top_mean[d] - bottom_mean[d]; }
};

FaceLayers face_layers(const BondOperator& op, const std::vector<Eigen::Vector3d>& x,
                       const std::vector<double>& radius, double layer_thickness) {
  const std::size_t spheres = op.sphere_count();
  double mean_r = 0.0;
  for (std::size_t s = 0; s < spheres; ++s) mean_r += radius[op.sphere_of(s)];
  mean_r /= static_cast<double>(spheres);
  const double thickness = layer_thickness * 2.0 * mean_r;
  FaceLayers layers;
  for (int d = 0; d < 3; ++d) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t s = 0; s < spheres; ++s) {
      lo = std::min(lo, x[op.sphere_of(s)][d]);
      hi = std::max(hi, x[op.sphere_of(s)][d]);
    }
    layers.bottom[d].assign(spheres, 0);
    layers.top[d].assign(spheres, 0);
    std::size_t nb = 0, nt = 0;
    for (std::size_t s = 0; s < spheres; ++s) {
      const double c = x[op.sphere_of(s)][d];
      if (c < lo + thickness) {
        layers.bottom[d][s] = 1;
        layers.bottom_mean[d] += c;
        ++nb;
      } else if (c > hi - thickness) {
        layers.top[d][s] = 1;
        layers.top_mean[d] += c;
        ++nt;
      }
    }
    if (nb == 0 || nt == 0) throw InputError("free boundary: an empty platen layer");
    layers.bottom_mean[d] /= static_cast<double>(nb);
    layers.top_mean[d] /= static_cast<double>(nt);
  }
  return layers;
}

// Unknowns (s, dof, case) at (6 s + dof) R + case. Case r prescribes u_r on the r-layers: 0 at
// the bottom, delta_r at the top; q holds those values and 0 elsewhere.
struct PlatenLoading {
  std::vector<char> fixed;
  std::vector<double> q;
  std::array<double, 3> delta{};
};

std::size_t unknown(std::size_t sphere, int dof, int load_case) {
  return (sphere * 6 + dof) * kCases + load_case;
}

PlatenLoading platen_loading(const FaceLayers& layers, std::size_t spheres) {
  PlatenLoading loading;
  loading.fixed.assign(spheres * 6 * kCases, 0);
  loading.q.assign(spheres * 6 * kCases, 0.0);
  for (int r = 0; r < kCases; ++r) {
    loading.delta[r] = 1.0e-4 * layers.distance(r);
    for (std::size_t b = 0; b < spheres; ++b) {
      const std::size_t k = unknown(b, r, r);
      if (layers.bottom[r][b] || layers.top[r][b]) loading.fixed[k] = 1;
      if (layers.top[r][b]) loading.q[k] = loading.delta[r];
    }
  }
  return loading;
}

// Block-Jacobi preconditioner: a block with prescribed rows gets those rows and columns replaced
// by identity, and the prescribed entries of z are 0.
class MaskedBlockJacobi {
 public:
  MaskedBlockJacobi(const BondOperator& op, const std::vector<char>& fixed)
      : fixed_(fixed), inverse_(op.sphere_count()) {
    const std::vector<Matrix6d> blocks = op.diagonal_blocks();
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < blocks.size(); ++b) inverse_[b] = invert_semidefinite(blocks[b]);
    for (std::size_t b = 0; b < blocks.size(); ++b)
      for (int r = 0; r < kCases; ++r)
        if (fixed[unknown(b, r, r)]) {
          Matrix6d m = blocks[b];
          m.row(r).setZero();
          m.col(r).setZero();
          m(r, r) = 1.0;
          masked_[{b, r}] = invert_semidefinite(m);
        }
  }

  // z = M^-1 res on the rows of sphere b.
  void apply(std::size_t b, const double* res, double* z) const {
    for (int r = 0; r < kCases; ++r) {
      const bool is_fixed = fixed_[unknown(b, r, r)] != 0;
      const Matrix6d& inv = is_fixed ? masked_.at({b, r}) : inverse_[b];
      Vector6d rb;
      for (int d = 0; d < 6; ++d) rb[d] = res[unknown(b, d, r)];
      const Vector6d zb = inv * rb;
      for (int d = 0; d < 6; ++d) z[unknown(b, d, r)] = zb[d];
      if (is_fixed) z[unknown(b, r, r)] = 0.0;
    }
  }

 private:
  const std::vector<char>& fixed_;
  std::vector<Matrix6d> inverse_;
  std::map<std::pair<std::size_t, int>, Matrix6d> masked_;
};

// Solves for the free unknowns of the three cases in lockstep; returns the displacements and
// records the iterations and residual in `result`.
std::vector<double> solve_free_unknowns(const BondOperator& op, const PlatenLoading& loading,
                                        const FreeBoundaryOptions& options,
                                        FreeBoundaryResult& result) {
  constexpr int R = kCases;
  const std::size_t spheres = op.sphere_count();
  const std::size_t entries = spheres * 6 * R;
  const std::vector<char>& fixed = loading.fixed;
  std::vector<double> q = loading.q, res(entries), z(entries), p(entries), s(entries);
  op.apply<R>(q.data(), s.data());
  for (std::size_t k = 0; k < entries; ++k) res[k] = fixed[k] ? 0.0 : -s[k];
  const MaskedBlockJacobi jacobi(op, fixed);
  auto apply = [&](const double* in, double* out) {
    op.apply<R>(in, out);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k)
      if (fixed[k]) out[k] = 0.0;
  };
  auto precondition = [&](std::size_t b) { jacobi.apply(b, res.data(), z.data()); };
  ResidualControl control(res.data(), spheres, options.tolerance);
  result.iterations = detail::lockstep_pcg<R>(spheres, options.max_iterations,
                                              {q.data(), res.data(), z.data(), p.data(), s.data()},
                                              apply, precondition, control);
  result.relative_residual = control.worst_residual();
  result.converged = result.relative_residual <= options.tolerance;
  return q;
}

// E_r from the platen reaction (the energy gradient at the prescribed top-platen unknowns) and
// nu(r, e) from the mean lateral displacements of the e-layers.
LabTests tension_moduli(const BondOperator& op, const Cell& cell, const FaceLayers& layers,
                        const PlatenLoading& loading, const std::vector<double>& q) {
  const std::size_t spheres = op.sphere_count();
  std::vector<double> s(q.size());
  op.apply<kCases>(q.data(), s.data());
  LabTests tests;
  for (int r = 0; r < kCases; ++r) {
    double force = 0.0;
    for (std::size_t b = 0; b < spheres; ++b)
      if (layers.top[r][b]) force += s[unknown(b, r, r)];
    const double area = cell.volume() / cell.width(r);
    const double strain = loading.delta[r] / layers.distance(r);
    tests.E[r] = force / area / strain;
    for (int e = 0; e < 3; ++e) {
      if (e == r) continue;
      double u_bottom = 0.0, u_top = 0.0;
      std::size_t nb = 0, nt = 0;
      for (std::size_t b = 0; b < spheres; ++b) {
        const double u = q[unknown(b, e, r)];
        if (layers.bottom[e][b]) {
          u_bottom += u;
          ++nb;
        } else if (layers.top[e][b]) {
          u_top += u;
          ++nt;
        }
      }
      const double lateral = (u_top / nt - u_bottom / nb) / layers.distance(e);
      tests.nu(r, e) = -lateral / strain;
    }
  }
  return tests;
}

}  // namespace

FreeBoundaryResult free_boundary_tests(const Packing& packing, const std::vector<Bond>& bonds,
                                       const FreeBoundaryOptions& options) {
  FreeBoundaryResult result;
  const std::vector<Bond> inside = uncut_bonds(bonds);
  result.cut_bonds = bonds.size() - inside.size();
  // Positions in the primary cell, so that image-free bonds are the bonds inside the cube.
  std::vector<Eigen::Vector3d> x(packing.x.size());
  for (std::size_t p = 0; p < x.size(); ++p) x[p] = packing.x[p];
  const BondOperator op(packing.cell, x, packing.radius, inside, largest_cluster(x.size(), inside));
  result.spheres = op.sphere_count();
  result.bonds = op.bond_count();

  const FaceLayers layers = face_layers(op, x, packing.radius, options.layer_thickness);
  const PlatenLoading loading = platen_loading(layers, op.sphere_count());
  const std::vector<double> q = solve_free_unknowns(op, loading, options, result);
  result.tests = tension_moduli(op, packing.cell, layers, loading, q);
  result.isotropic = lab_average(result.tests);
  result.isotropic.G = 0.0;
  result.isotropic.K = 0.0;
  return result;
}

}  // namespace dem
