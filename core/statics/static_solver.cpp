// Lockstep preconditioned conjugate gradients over the load cases of a periodic bond network.
// SPDX-License-Identifier: MIT
#include "core/statics/static_solver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/elasticity/voigt.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/statics/block_inverse.hpp"
#include "core/statics/energy_stop_rule.hpp"
#include "core/statics/lockstep_pcg.hpp"
#include "core/statics/solver_buffer.hpp"
#include "core/statics/solver_kernels.hpp"

namespace dem {
namespace {

using RowBlock = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;

Matrix6d unpack(const double* packed) {
  Matrix6d M;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) M(r, c) = packed[detail::packed_index(r, c)];
  return M;
}

// Per-tile partial sums added in tile order: the same rounding for any thread count.
template <int R>
std::array<double, R> sum_partials(const Buffer<double>& partial, std::size_t tiles) {
  std::array<double, R> total{};
  for (std::size_t t = 0; t < tiles; ++t)
    for (int r = 0; r < R; ++r) total[r] += partial[t * R + r];
  return total;
}

// Convergence bookkeeping shared by the preconditioned CG variants (the Control of
// detail::lockstep_pcg). Each CG step lowers the energy by alpha gamma / 2, i.e. the diagonal
// C_rr by alpha gamma / V.
template <int R>
struct Monitor {
  double tolerance = 0.0;         // of the error estimate, relative to the largest C_rr [-]
  double volume = 0.0;            // cell volume [m^3]
  std::array<double, R> start{};  // diagonal of C at the initial guess [Pa]
  std::array<detail::ErrorEstimate, R> estimate;
  std::array<bool, R> done{};
  double worst = INFINITY;
  int persistence = 1;  // iterations the estimate must stay below the tolerance
  int below = 0;        // consecutive iterations it has so far

  bool met() const { return below >= persistence; }

  // Errors are relative to the largest diagonal entry of the current C estimate.
  bool converged(const std::array<double, R>& gamma) {
    double scale = 0.0;
    for (int r = 0; r < R; ++r) {
      double relaxed = start[r];
      for (double decrease : estimate[r].decreases) relaxed -= decrease;
      scale = std::max(scale, relaxed);
    }
    worst = 0.0;
    for (int r = 0; r < R; ++r) {
      // A load that vanishes (a lattice whose symmetry admits no relaxation) needs no iteration.
      if (!(gamma[r] > 1e-300)) done[r] = true;
      if (!done[r]) worst = std::max(worst, estimate[r].remaining() / scale);
    }
    below = worst <= tolerance ? below + 1 : 0;
    // A problem that needs no iteration at all (every load vanishes) is converged at once.
    if (worst == 0.0) below = persistence;
    return met();
  }

  // Step lengths for the active cases (0 for the others), recording the energy decreases.
  std::array<double, R> step(const std::array<double, R>& gamma,
                             const std::array<double, R>& curvature) {
    std::array<double, R> alpha{};
    for (int r = 0; r < R; ++r) {
      if (done[r] || !(curvature[r] > 0.0)) continue;
      alpha[r] = gamma[r] / curvature[r];
      estimate[r].decreases.push_back(alpha[r] * gamma[r] / volume);
    }
    return alpha;
  }

  std::array<double, R> direction_weights(const std::array<double, R>& gamma_new,
                                          const std::array<double, R>& gamma) const {
    std::array<double, R> beta{};
    for (int r = 0; r < R; ++r)
      beta[r] = (!done[r] && gamma[r] > 0.0) ? gamma_new[r] / gamma[r] : 0.0;
    return beta;
  }
};

struct IterationResult {
  int iterations = 0;
  bool converged = false;
  double estimated_error = 0.0;
};

template <int R>
IterationResult iteration_result(int iterations, const Monitor<R>& monitor) {
  IterationResult out;
  out.iterations = iterations;
  out.converged = monitor.met();
  out.estimated_error = monitor.worst;
  return out;
}

// Block-Jacobi PCG on K q = b (b = -load), q holding the initial guess on entry and kq = K q then.
template <int R>
IterationResult block_jacobi(const BondOperator& op, const StaticSolverOptions& options,
                             const Buffer<double>& load, Buffer<double>& q,
                             const Buffer<double>& kq, bool has_guess, Monitor<R>& monitor) {
  const std::size_t spheres = op.sphere_count();
  const std::size_t entries = spheres * 6 * R;
  const detail::OperatorLayout& layout = op.layout();
  Buffer<double> res(entries), z(entries), p(entries), s(entries), inverse(36 * spheres);
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < spheres; ++b) {
    Eigen::Map<RowBlock> target(&inverse[36 * b]);
    target = invert_semidefinite(unpack(&layout.block[detail::kBlockStride * b]));
  }
  if (has_guess) {  // kq holds K q0
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k) res[k] = -load[k] - kq[k];
  } else {
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k) res[k] = -load[k];
  }
  auto apply = [&](const double* in, double* out) { op.apply<R>(in, out); };
  auto precondition_block = [&](std::size_t b) {
    Eigen::Map<const Eigen::Matrix<double, 6, R, Eigen::RowMajor>> rb(&res[b * 6 * R]);
    Eigen::Map<Eigen::Matrix<double, 6, R, Eigen::RowMajor>> zb(&z[b * 6 * R]);
    zb.noalias() = Eigen::Map<const RowBlock>(&inverse[36 * b]) * rb;
  };
  const int iterations = detail::lockstep_pcg<R>(
      spheres, options.max_iterations, {q.data(), res.data(), z.data(), p.data(), s.data()}, apply,
      precondition_block, monitor);
  return iteration_result(iterations, monitor);
}

enum class Sweep { forward, backward };

// Calls visit(tile) for the tiles of each colour in turn (0 to 7 forward, 7 to 0 backward) from
// inside a parallel region; the tiles of one colour run in parallel, dynamically scheduled as
// their costs vary. Colour 0 is mapped statically and ends a backward sweep without a barrier:
// with the same static mapping in the next forward sweep's colour 0, each thread then only reads
// the tiles it just wrote (colour 0 has no earlier neighbours).
template <typename Visit>
void for_each_tile_by_colour(const std::array<std::uint32_t, 9>& colour_first, Sweep sweep,
                             Visit visit) {
  for (int k = 0; k < 8; ++k) {
    const int colour = sweep == Sweep::forward ? k : 7 - k;
    const std::size_t begin = colour_first[colour], end = colour_first[colour + 1];
    if (colour != 0) {
#pragma omp for schedule(dynamic, 1)
      for (std::size_t tile = begin; tile < end; ++tile) visit(tile);
    } else if (sweep == Sweep::backward) {
#pragma omp for schedule(static) nowait
      for (std::size_t tile = begin; tile < end; ++tile) visit(tile);
    } else {
#pragma omp for schedule(static)
      for (std::size_t tile = begin; tile < end; ++tile) visit(tile);
    }
  }
}

// SSOR-preconditioned CG with Eisenstat's trick. With D the block diagonal of K, L its strictly
// lower block triangle in sweep order, Dw = D / omega, Lw = Dw + L and U = Dw + L^T = Lw^T,
// CG runs on  Ah xh = bh,  Ah = Lw^-1 K U^-1 (symmetric: U^-T = Lw^-1),  bh = Lw^-1 b,
// q = U^-1 xh, with the block preconditioner D: this is PCG on K with the SSOR preconditioner
// M = Lw Dw^-1 U omega/(2 - omega) up to a constant, and has the same energy. Since
// K = Lw + U - c D with c = (2 - omega)/omega,
//   Ah v = t + Lw^-1 (v - c D t),  t = U^-1 v,
// one backward and one forward Gauss-Seidel sweep: each bond is visited twice, as in a product.
// The sweeps run colour by colour over the tiles (OperatorLayout); the CG update of xh and rh
// and the direction update p = D r + beta p are folded into the backward sweep.
// `q` holds the initial guess on entry and the solution on exit; `s` holds K q on entry if there
// is a guess, and is scratch. `load` is
// released once the residual is formed (the caller forms it again): fresh memory is expensive
// (first touch of a page costs more than a pass over it on virtual machines).
// What every step of ssor() reads: the operator's layout and kernels, the block inverses and the
// relaxation.
template <int R>
struct SsorSweeps {
  const detail::OperatorLayout& layout;
  const detail::SweepKernels<R>& kernel;
  const double* inverse;
  double omega, c;  // c = (2 - omega) / omega
  const std::uint32_t* tile_first() const { return layout.tile_first.data(); }
  std::size_t tiles() const { return layout.tile_count(); }
};

// rh = Lw^-1 s and xh = U q0 (xh = 0 without a guess), s holding b - K q0.
template <int R>
void ssor_transformed_start(const SsorSweeps<R>& w, const Buffer<double>& s,
                            const Buffer<double>& q, bool has_guess, Buffer<double>& rh,
                            Buffer<double>& xh) {
  const std::uint32_t* tile_first = w.tile_first();
#pragma omp parallel
  {
    detail::ForwardArgs args;
    args.inverse = w.inverse;
    args.c = w.c;
    args.v = s.data();
    args.y = rh.data();
    for_each_tile_by_colour(w.layout.colour_first, Sweep::forward, [&](std::size_t tile) {
      w.kernel.forward(w.layout, tile_first[tile], tile_first[tile + 1], args);
    });
#pragma omp for schedule(static)
    for (std::size_t tile = 0; tile < w.tiles(); ++tile) {
      if (has_guess) {
        w.kernel.apply(w.layout, tile_first[tile], tile_first[tile + 1], 1.0 / w.omega, true,
                       q.data(), xh.data());
      } else {
        std::fill(xh.begin() + std::size_t{tile_first[tile]} * 6 * R,
                  xh.begin() + std::size_t{tile_first[tile + 1]} * 6 * R, 0.0);
      }
    }
  }
}

// gamma = rh . D rh per case (the preconditioned residual is D rh).
template <int R>
std::array<double, R> block_weighted_norms(const detail::OperatorLayout& layout,
                                           std::size_t spheres, const Buffer<double>& rh) {
  const std::vector<double> sum = deterministic_sum(spheres, R, [&](std::size_t b, double* acc) {
    Eigen::Map<const Eigen::Matrix<double, 6, R, Eigen::RowMajor>> rb(&rh[b * 6 * R]);
    const Eigen::Matrix<double, 6, R, Eigen::RowMajor> zb =
        unpack(&layout.block[detail::kBlockStride * b]) * rb;
    for (int r = 0; r < R; ++r) acc[r] += rb.col(r).dot(zb.col(r));
  });
  std::array<double, R> gamma{};
  std::copy(sum.begin(), sum.end(), gamma.begin());
  return gamma;
}

// The CG scalars of one iteration from the forward sweep's per-tile sums (ph . s, rh . D s,
// s . D s): the step alpha, then gamma_{k+1} = gamma_k - 2 alpha (s . D rh) + alpha^2 (s . D s)
// and the direction weight beta.
template <int R>
void ssor_scalars(const Buffer<double>& forward_partial, std::size_t tiles, Monitor<R>& monitor,
                  std::array<double, R>& gamma, std::array<double, R>& alpha,
                  std::array<double, R>& beta) {
  std::array<double, 3 * R> sums{};
  for (std::size_t tile = 0; tile < tiles; ++tile)
    for (int k = 0; k < 3 * R; ++k) sums[k] += forward_partial[tile * 3 * R + k];
  std::array<double, R> curvature, gamma_next;
  for (int r = 0; r < R; ++r) curvature[r] = sums[r];
  alpha = monitor.step(gamma, curvature);
  for (int r = 0; r < R; ++r) {
    gamma_next[r] = gamma[r] - 2.0 * alpha[r] * sums[R + r] + alpha[r] * alpha[r] * sums[2 * R + r];
    // Cancellation can only matter at the rounding level; never let it flip the sign.
    if (!(gamma_next[r] > 0.0)) gamma_next[r] = 0.0;
  }
  beta = monitor.direction_weights(gamma_next, gamma);
  gamma = gamma_next;
}

// The last pending step (xh += alpha ph, rh -= alpha s), then q = U^-1 xh.
template <int R>
void ssor_finish(const SsorSweeps<R>& w, bool pending, const std::array<double, R>& alpha,
                 const Buffer<double>& ph, const Buffer<double>& s, Buffer<double>& xh,
                 Buffer<double>& rh, Buffer<double>& q) {
  const std::uint32_t* tile_first = w.tile_first();
#pragma omp parallel
  {
    if (pending) {
#pragma omp for schedule(static)
      for (std::size_t tile = 0; tile < w.tiles(); ++tile) {
        double dot[R] = {};
        w.kernel.update(w.layout, tile_first[tile], tile_first[tile + 1], alpha.data(), ph.data(),
                        s.data(), xh.data(), rh.data(), dot);
      }
    }
    detail::BackwardArgs back;
    back.inverse = w.inverse;
    back.v = xh.data();
    back.t = q.data();
    for_each_tile_by_colour(w.layout.colour_first, Sweep::backward, [&](std::size_t tile) {
      w.kernel.backward(w.layout, tile_first[tile], tile_first[tile + 1], back);
    });
  }
}

// SSOR-preconditioned CG with Eisenstat's trick. With D the block diagonal of K, L its strictly
// lower block triangle in sweep order, Dw = D / omega, Lw = Dw + L and U = Dw + L^T = Lw^T,
// CG runs on  Ah xh = bh,  Ah = Lw^-1 K U^-1 (symmetric: U^-T = Lw^-1),  bh = Lw^-1 b,
// q = U^-1 xh, with the block preconditioner D: this is PCG on K with the SSOR preconditioner
// M = Lw Dw^-1 U omega/(2 - omega) up to a constant, and has the same energy. Since
// K = Lw + U - c D with c = (2 - omega)/omega,
//   Ah v = t + Lw^-1 (v - c D t),  t = U^-1 v,
// one backward and one forward Gauss-Seidel sweep: each bond is visited twice, as in a product.
// The sweeps run colour by colour over the tiles (OperatorLayout); the CG update of xh and rh
// and the direction update p = D r + beta p are folded into the backward sweep.
// `q` holds the initial guess on entry and the solution on exit; `s` holds K q on entry if there
// is a guess, and is scratch. `load` is
// released once the residual is formed (the caller forms it again): fresh memory is expensive
// (first touch of a page costs more than a pass over it on virtual machines).
template <int R>
IterationResult ssor(const BondOperator& op, const StaticSolverOptions& options,
                     Buffer<double>& load, Buffer<double>& q, Buffer<double>& s, bool has_guess,
                     Monitor<R>& monitor, const Buffer<double>& inverse) {
  const std::size_t entries = op.sphere_count() * 6 * R;
  const double omega = options.relaxation;
  const SsorSweeps<R> w{op.layout(), detail::sweep_kernels<R>(), inverse.data(), omega,
                        (2.0 - omega) / omega};
  const std::size_t tiles = w.tiles();
  const std::uint32_t* tile_first = w.tile_first();

  // s = b - K q0 (s holds the caller's K q0 with a guess).
  if (has_guess) {
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k) s[k] = -load[k] - s[k];
  } else {
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k) s[k] = -load[k];
  }
  Buffer<double>().swap(load);
  Buffer<double> rh(entries), xh(entries), ph(entries);
  ssor_transformed_start(w, s, q, has_guess, rh, xh);
  Buffer<double>& t = q;  // q is free once rh and xh are formed
  std::array<double, R> gamma = block_weighted_norms<R>(w.layout, op.sphere_count(), rh);

  // Iteration k: the backward sweep first completes step k-1 (xh += alpha ph, rh -= alpha s, both
  // per sphere) and forms the exact gamma_k = rh . D rh per tile; beta_k must be known before that
  // sweep, so it comes from gamma_k = gamma_{k-1} - 2 alpha (s . D rh) + alpha^2 (s . D s), whose
  // two sums the forward sweep of step k-1 forms. This saves a pass over six arrays per iteration.
  Buffer<double> gamma_partial(tiles * R), forward_partial(tiles * 3 * R);
  std::array<double, R> beta{};  // 0: the first direction is D rh
  std::array<double, R> alpha{};
  bool pending = false;  // step `alpha` not yet applied to xh and rh
  bool stop = false;
  int it = 0;
#pragma omp parallel
  for (;;) {
#pragma omp single
    stop = it >= options.max_iterations || monitor.converged(gamma);
    if (stop) break;
    // [xh += alpha ph, rh -= alpha s], ph = D rh + beta ph, t = U^-1 ph.
    detail::BackwardArgs back;
    back.inverse = w.inverse;
    if (pending) {
      back.alpha = alpha.data();
      back.p = s.data();
      back.x = xh.data();
    }
    back.r = rh.data();
    back.beta = beta.data();
    back.v = ph.data();
    back.t = t.data();
    for_each_tile_by_colour(w.layout.colour_first, Sweep::backward, [&](std::size_t tile) {
      back.dot = &gamma_partial[tile * R];
      std::fill(back.dot, back.dot + R, 0.0);
      w.kernel.backward(w.layout, tile_first[tile], tile_first[tile + 1], back);
    });
    // s = t + Lw^-1 (ph - c D t) = Ah ph; per tile ph . s, rh . D s and s . D s.
    detail::ForwardArgs fwd;
    fwd.inverse = w.inverse;
    fwd.c = w.c;
    fwd.v = ph.data();
    fwd.t = t.data();
    fwd.y = t.data();
    fwd.s = s.data();
    fwd.r = rh.data();
    for_each_tile_by_colour(w.layout.colour_first, Sweep::forward, [&](std::size_t tile) {
      fwd.dot = &forward_partial[tile * 3 * R];
      std::fill(fwd.dot, fwd.dot + 3 * R, 0.0);
      w.kernel.forward(w.layout, tile_first[tile], tile_first[tile + 1], fwd);
    });
#pragma omp single
    {
      if (pending) gamma = sum_partials<R>(gamma_partial, tiles);
      ssor_scalars<R>(forward_partial, tiles, monitor, gamma, alpha, beta);
      pending = true;
      ++it;
    }
  }
  ssor_finish<R>(w, pending, alpha, ph, s, xh, rh, q);
  return iteration_result(it, monitor);
}

template <int R>
StaticSolution solve_cases(const BondOperator& op, const StaticSolverOptions& options) {
  const std::size_t spheres = op.sphere_count();
  const std::size_t entries = spheres * 6 * R;
  const double volume = op.volume();
  const detail::OperatorLayout& layout = op.layout();

  Eigen::Matrix3d strains[R];
  for (int r = 0; r < R; ++r) strains[r] = voigt_unit_strain(r);
  Buffer<double> load(entries), q(entries), s(entries);
  op.apply_macro<R>(strains, load.data());
  const Matrix6d affine = op.affine_stiffness();

  const StaticSolution* guess = options.initial_guess;
  if (guess) {
    if (guess->cases != R || guess->w.size() != std::size_t(R) ||
        guess->theta.size() != std::size_t(R)) {
      throw std::invalid_argument(
          "solve_static: the initial guess has a different number of cases");
    }
    for (int r = 0; r < R; ++r)
      if (guess->w[r].size() != spheres || guess->theta[r].size() != spheres) {
        throw std::invalid_argument(
            "solve_static: the initial guess has a different number of loaded spheres");
      }
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < spheres; ++b)
      for (int r = 0; r < R; ++r)
        for (int a = 0; a < 3; ++a) {
          q[(b * 6 + a) * R + r] = guess->w[r][b][a];
          q[(b * 6 + 3 + a) * R + r] = guess->theta[r][b][a];
        }
  } else {
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < entries; ++k) q[k] = 0.0;
  }

  Monitor<R> monitor;
  monitor.tolerance = options.tolerance;
  monitor.volume = volume;
  for (int r = 0; r < R; ++r) monitor.start[r] = affine(r, r);
  monitor.persistence = detail::stop_persistence(layout);
  if (guess) {
    // C_rr at the guess: affine + (2 f.q + q.K q) / V.
    op.apply<R>(q.data(), s.data());
    const std::array<double, R> fq = detail::case_dots<R>(load.data(), q.data(), spheres);
    const std::array<double, R> qkq = detail::case_dots<R>(q.data(), s.data(), spheres);
    for (int r = 0; r < R; ++r) monitor.start[r] += (2.0 * fq[r] + qkq[r]) / volume;
  }

  // SSOR needs every diagonal block to be definite.
  bool use_ssor = options.preconditioner != Preconditioner::block_jacobi;
  Buffer<double> inverse;
  if (use_ssor) {
    inverse.resize(detail::kBlockStride * spheres);
    int singular = 0;
#pragma omp parallel for schedule(static) reduction(+ : singular)
    for (std::size_t b = 0; b < spheres; ++b)
      if (!detail::invert_definite_block(&layout.block[detail::kBlockStride * b], options.relaxation,
                                 &inverse[detail::kBlockStride * b]))
        ++singular;
    if (singular > 0) {
      if (options.preconditioner == Preconditioner::ssor) {
        throw std::invalid_argument(
            "solve_static: SSOR needs definite diagonal blocks; a sphere is bonded only to its "
            "own images (use Preconditioner::block_jacobi or automatic)");
      }
      use_ssor = false;
    }
  }
  const IterationResult run =
      use_ssor ? ssor<R>(op, options, load, q, s, guess != nullptr, monitor, inverse)
               : block_jacobi<R>(op, options, load, q, s, guess != nullptr, monitor);

  if (load.empty()) {  // released by the solver
    load.resize(entries);
    op.apply_macro<R>(strains, load.data());
  }

  StaticSolution sol;
  sol.cases = R;
  sol.iterations = run.iterations;
  sol.converged = run.converged;
  sol.estimated_error = run.estimated_error;

  // C from the energy of the final state; K q is the residual-consistent product.
  op.apply<R>(q.data(), s.data());
  using Rows = Eigen::Map<const Eigen::Matrix<double, 6, R, Eigen::RowMajor>>;
  const std::vector<double> cross =
      deterministic_sum(spheres, 2 * R * R + 2 * R, [&](std::size_t b, double* acc) {
        const Rows f(&load[b * 6 * R]), qb(&q[b * 6 * R]), kq(&s[b * 6 * R]);
        Eigen::Map<Eigen::Matrix<double, R, R>> fq(acc), qkq(acc + R * R);
        fq.noalias() += f.transpose() * qb;
        qkq.noalias() += qb.transpose() * kq;
        Eigen::Map<Eigen::Matrix<double, R, 1>>(acc + 2 * R * R) +=
            (kq + f).colwise().squaredNorm().transpose();
        Eigen::Map<Eigen::Matrix<double, R, 1>>(acc + 2 * R * R + R) +=
            f.colwise().squaredNorm().transpose();
      });
  // fq(k, l) = f_k . q_l, qkq(k, l) = q_k . K q_l.
  const Eigen::Map<const Eigen::Matrix<double, R, R>> fq(&cross[0]), qkq(&cross[R * R]);
  const Eigen::Matrix<double, R, R> C =
      affine.topLeftCorner<R, R>() + (fq + fq.transpose() + qkq) / volume;
  if (!C.allFinite()) throw NumericalError("static solver produced a non-finite stiffness");
  sol.asymmetry = (C - C.transpose()).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff();
  sol.C.topLeftCorner<R, R>() = 0.5 * (C + C.transpose());
  for (int r = 0; r < R; ++r) {
    const double load_norm2 = cross[2 * R * R + R + r];
    if (load_norm2 > 0.0) {
      sol.relative_residual =
          std::max(sol.relative_residual, std::sqrt(cross[2 * R * R + r] / load_norm2));
    }
  }

  if (!options.keep_fields) return sol;
  // Fields, with each spanning component's mean translation removed.
  const int components = op.component_count();
  std::vector<std::array<double, 3 * R>> mean(components);
  std::vector<double> members(components, 0.0);
  for (auto& m : mean) m.fill(0.0);
  for (std::size_t b = 0; b < spheres; ++b) {
    const int comp = op.component_of(b);
    members[comp] += 1.0;
    for (int a = 0; a < 3; ++a)
      for (int r = 0; r < R; ++r) mean[comp][a * R + r] += q[(b * 6 + a) * R + r];
  }
  for (int comp = 0; comp < components; ++comp)
    for (double& m : mean[comp]) m /= members[comp];
  sol.w.resize(R);
  sol.theta.resize(R);
  for (int r = 0; r < R; ++r) {
    sol.w[r].resize(spheres);
    sol.theta[r].resize(spheres);
  }
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < spheres; ++b) {
    const int comp = op.component_of(b);
    for (int r = 0; r < R; ++r)
      for (int a = 0; a < 3; ++a) {
        sol.w[r][b][a] = q[(b * 6 + a) * R + r] - mean[comp][a * R + r];
        sol.theta[r][b][a] = q[(b * 6 + 3 + a) * R + r];
      }
  }
  return sol;
}

}  // namespace

StaticSolution solve_static(const BondOperator& op, const StaticSolverOptions& options) {
  if (!(options.tolerance > 0.0) || options.max_iterations < 1) {
    throw std::invalid_argument("solve_static: tolerance must be > 0 and max_iterations >= 1");
  }
  if (!(options.relaxation > 0.0 && options.relaxation < 2.0)) {
    throw std::invalid_argument("solve_static: relaxation must be in (0, 2)");
  }
  if (options.backend) return options.backend(op, options);
  return options.cases == LoadCases::all ? solve_cases<6>(op, options)
                                         : solve_cases<3>(op, options);
}

}  // namespace dem
