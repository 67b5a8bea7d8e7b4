// Kernel bodies of core/solver_kernels.cpp, included once per instruction set inside a namespace
// and a `#pragma GCC target` region, after the definitions of the SIMD packs `Pack6` and `Pack3`
// for 6 and 3 load cases (void: none; the generic bodies then serve).
// SPDX-License-Identifier: MIT
// No include guard: meant to be included several times.

// acc += sign * K_so q_o: the gradient at the own sphere of half-bond h's energy when only its far
// end moves (by q_o). With du = w_o + n x (a_o theta_o) and dtheta = theta_o,
//   f = k_s du + (k_n - k_s)(n.du) n,  m = k_b dtheta + (k_t - k_b)(n.dtheta) n,
// and the own sphere gets (-f, a_s f x n - m).
template <int R>
DEM_ALWAYS_INLINE void pull(const HalfBond& h, const double* __restrict q, double* __restrict acc,
                            double sign) {
  const double nx = h.n[0], ny = h.n[1], nz = h.n[2];
  const double ao = h.lever_other, as = h.lever_own;
  const double ks = sign * h.shear, kx = sign * h.normal_excess;
  const double kb = sign * h.bending, kt = sign * h.twisting_excess;
#pragma omp simd
  for (int r = 0; r < R; ++r) {
    const double tx = q[3 * R + r], ty = q[4 * R + r], tz = q[5 * R + r];
    const double dux = q[r] + ao * (ny * tz - nz * ty);
    const double duy = q[R + r] + ao * (nz * tx - nx * tz);
    const double duz = q[2 * R + r] + ao * (nx * ty - ny * tx);
    const double un = kx * (nx * dux + ny * duy + nz * duz);
    const double fx = ks * dux + un * nx;
    const double fy = ks * duy + un * ny;
    const double fz = ks * duz + un * nz;
    const double tn = kt * (nx * tx + ny * ty + nz * tz);
    acc[r] -= fx;
    acc[R + r] -= fy;
    acc[2 * R + r] -= fz;
    acc[3 * R + r] += as * (fy * nz - fz * ny) - (kb * tx + tn * nx);
    acc[4 * R + r] += as * (fz * nx - fx * nz) - (kb * ty + tn * ny);
    acc[5 * R + r] += as * (fx * ny - fy * nx) - (kb * tz + tn * nz);
  }
}

// Software prefetch of a sphere's data a few spheres ahead (its half-bonds twice as far, since
// the neighbour prefetch reads them): the hardware prefetchers follow ascending streams but not
// the backward sweep's descending one (measured: the backward sweep took twice the forward one
// without this), and they cannot know the neighbours.
constexpr std::size_t kPrefetchDistance = 2;

DEM_ALWAYS_INLINE void prefetch_bytes(const void* p, std::size_t bytes) {
  const char* c = static_cast<const char*>(p);
  for (std::size_t k = 0; k < bytes; k += 64) __builtin_prefetch(c + k);
  if (bytes > 0) __builtin_prefetch(c + bytes - 1);  // the last line when c is not line-aligned
}

template <int R>
DEM_ALWAYS_INLINE void prefetch_row(const double* v, std::size_t s) {
  if (v) prefetch_bytes(v + s * 6 * R, 6 * R * sizeof(double));
}

// The rows of the far ends of half-bonds [k, end): neighbours sit in other tiles, far away in
// memory, and waiting for them was the main cost of the kernels beyond a few thousand spheres
// (the 68k product took half the time with this).
template <int R>
DEM_ALWAYS_INLINE void prefetch_neighbours(const HalfBond* half, std::uint32_t k, std::uint32_t end,
                                           const double* v) {
  for (; k < end; ++k) prefetch_row<R>(v, half[k].other);
}

// The layout's arrays, read once per kernel call.
struct LayoutView {
  const std::uint32_t* first;
  const std::uint32_t* upper;
  const HalfBond* half;
  const double* block;
};

DEM_ALWAYS_INLINE LayoutView view_of(const OperatorLayout& L) {
  return {L.first.data(), L.upper.data(), L.half.data(), L.block.data()};
}

// Prefetches ahead of the backward step at sphere s (the sweep descends to `begin`).
template <int R>
DEM_ALWAYS_INLINE void prefetch_backward(const LayoutView& view, const BackwardArgs& args,
                                         std::size_t begin, std::size_t s) {
  if (s >= begin + 2 * kPrefetchDistance) {
    const std::size_t a = s - 2 * kPrefetchDistance;
    prefetch_bytes(view.half + view.upper[a],
                   (view.first[a + 1] - view.upper[a]) * sizeof(HalfBond));
  }
  if (s >= begin + kPrefetchDistance) {
    const std::size_t a = s - kPrefetchDistance;
    prefetch_neighbours<R>(view.half, view.upper[a], view.first[a + 1], args.t);
    prefetch_bytes(args.inverse + kBlockStride * a, 21 * sizeof(double));
    prefetch_row<R>(args.v, a);
    if (args.r) {
      prefetch_bytes(view.block + kBlockStride * a, 21 * sizeof(double));
      prefetch_row<R>(args.r, a);
    }
    if (args.alpha) {
      prefetch_row<R>(args.p, a);
      prefetch_row<R>(args.x, a);
    }
  }
}

// Prefetches ahead of the forward step at sphere s (the sweep ascends to `end`).
template <int R>
DEM_ALWAYS_INLINE void prefetch_forward(const LayoutView& view, const ForwardArgs& args,
                                        std::size_t end, std::size_t s) {
  if (s + 2 * kPrefetchDistance < end) {
    const std::size_t a = s + 2 * kPrefetchDistance;
    prefetch_bytes(view.half + view.first[a], (view.upper[a] - view.first[a]) * sizeof(HalfBond));
  }
  if (s + kPrefetchDistance < end) {
    const std::size_t a = s + kPrefetchDistance;
    prefetch_neighbours<R>(view.half, view.first[a], view.upper[a], args.y);
    prefetch_bytes(args.inverse + kBlockStride * a, 21 * sizeof(double));
    if (args.t) {
      prefetch_bytes(view.block + kBlockStride * a, 21 * sizeof(double));
      prefetch_row<R>(args.t, a);
    }
    prefetch_row<R>(args.v, a);
    if (args.r) prefetch_row<R>(args.r, a);
  }
}

// Whether the backward step's direction update reads the old direction (some beta is not 0).
template <int R>
DEM_ALWAYS_INLINE bool reads_old_direction(const BackwardArgs& args) {
  bool has_beta = false;
  if (args.r)
    for (int k = 0; k < R; ++k) has_beta = has_beta || args.beta[k] != 0.0;
  return has_beta;
}

// out = M in for a packed symmetric 6x6 block M.
template <int R>
DEM_ALWAYS_INLINE void block_multiply(const double* __restrict M, const double* __restrict in,
                                      double* __restrict out) {
#pragma GCC unroll 6
  for (int d = 0; d < 6; ++d) {
#pragma omp simd
    for (int r = 0; r < R; ++r) {
      out[d * R + r] =
          M[packed_index(d, 0)] * in[r] + M[packed_index(d, 1)] * in[R + r] +
          M[packed_index(d, 2)] * in[2 * R + r] + M[packed_index(d, 3)] * in[3 * R + r] +
          M[packed_index(d, 4)] * in[4 * R + r] + M[packed_index(d, 5)] * in[5 * R + r];
    }
  }
}

template <int R>
DEM_ALWAYS_INLINE void apply_body(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                  double diagonal_scale, bool upper_only,
                                  const double* __restrict in, double* __restrict out) {
  const auto [first, upper, half, block] = view_of(L);
  for (std::size_t s = begin; s < end; ++s) {
    if (s + kPrefetchDistance < end) {
      const std::size_t a = s + kPrefetchDistance;
      prefetch_bytes(half + first[a], (first[a + 1] - first[a]) * sizeof(HalfBond));
      prefetch_bytes(block + kBlockStride * a, 21 * sizeof(double));
    }
    alignas(64) double acc[6 * R];
    block_multiply<R>(block + kBlockStride * s, in + s * 6 * R, acc);
    if (diagonal_scale != 1.0) {
#pragma omp simd
      for (int k = 0; k < 6 * R; ++k) acc[k] *= diagonal_scale;
    }
    for (std::uint32_t k = upper_only ? upper[s] : first[s]; k < first[s + 1]; ++k)
      pull<R>(half[k], in + std::size_t{half[k].other} * 6 * R, acc, 1.0);
    std::memcpy(out + s * 6 * R, acc, sizeof(acc));
  }
}

template <int R>
DEM_ALWAYS_INLINE void backward_body(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                     const BackwardArgs& args) {
  const LayoutView view = view_of(L);
  const auto [first, upper, half, block] = view;
  const double* inverse = args.inverse;
  const double *alpha = args.alpha, *p = args.p, *beta = args.beta;
  double *x = args.x, *r = args.r, *v = args.v, *t = args.t;
  const bool has_beta = reads_old_direction<R>(args);
  alignas(64) double sum[R] = {};
  for (std::size_t s = end; s-- > begin;) {
    prefetch_backward<R>(view, args, begin, s);
    alignas(64) double acc[6 * R];
    double* vs = v + s * 6 * R;
    if (alpha) {
      double *xs = x + s * 6 * R, *rs = r + s * 6 * R;
      const double* ps = p + s * 6 * R;
      for (int d = 0; d < 6; ++d)
#pragma omp simd
        for (int k = 0; k < R; ++k) {
          xs[d * R + k] += alpha[k] * vs[d * R + k];
          rs[d * R + k] -= alpha[k] * ps[d * R + k];
        }
    }
    if (r) {
      const double* rs = r + s * 6 * R;
      block_multiply<R>(block + kBlockStride * s, rs, acc);
      for (int d = 0; d < 6; ++d)
#pragma omp simd
        for (int k = 0; k < R; ++k) sum[k] += rs[d * R + k] * acc[d * R + k];
      if (has_beta) {
        for (int d = 0; d < 6; ++d)
#pragma omp simd
          for (int k = 0; k < R; ++k) acc[d * R + k] += beta[k] * vs[d * R + k];
      }
      std::memcpy(vs, acc, sizeof(acc));
    } else {
      std::memcpy(acc, vs, sizeof(acc));
    }
    for (std::uint32_t k = upper[s]; k < first[s + 1]; ++k)
      pull<R>(half[k], t + std::size_t{half[k].other} * 6 * R, acc, -1.0);
    block_multiply<R>(inverse + kBlockStride * s, acc, t + s * 6 * R);
  }
  if (r && args.dot)
    for (int k = 0; k < R; ++k) args.dot[k] += sum[k];
}

template <int R>
DEM_ALWAYS_INLINE void forward_body(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                    const ForwardArgs& args) {
  const LayoutView view = view_of(L);
  const auto [first, upper, half, block] = view;
  const double* inverse = args.inverse;
  const double c = args.c;
  const double *v = args.v, *t = args.t, *r = args.r;
  double *y = args.y, *s_out = args.s;
  alignas(64) double sum[3 * R] = {};
  for (std::size_t s = begin; s < end; ++s) {
    prefetch_forward<R>(view, args, end, s);
    alignas(64) double acc[6 * R], ts[6 * R], ys[6 * R];
    const double* vs = v + s * 6 * R;
    if (t) {
      std::memcpy(ts, t + s * 6 * R, sizeof(ts));
      block_multiply<R>(block + kBlockStride * s, ts, acc);
#pragma omp simd
      for (int k = 0; k < 6 * R; ++k) acc[k] = vs[k] - c * acc[k];
    } else {
      std::memcpy(acc, vs, sizeof(acc));
    }
    for (std::uint32_t k = first[s]; k < upper[s]; ++k)
      pull<R>(half[k], y + std::size_t{half[k].other} * 6 * R, acc, -1.0);
    block_multiply<R>(inverse + kBlockStride * s, acc, ys);
    std::memcpy(y + s * 6 * R, ys, sizeof(ys));
    if (s_out) {
      double* ss = s_out + s * 6 * R;
      for (int d = 0; d < 6; ++d)
#pragma omp simd
        for (int k = 0; k < R; ++k) {
          const double value = (t ? ts[d * R + k] : 0.0) + ys[d * R + k];
          ss[d * R + k] = value;
          sum[k] += vs[d * R + k] * value;
        }
      if (r) {
        alignas(64) double ds[6 * R];
        block_multiply<R>(block + kBlockStride * s, ss, ds);
        const double* rs = r + s * 6 * R;
        for (int d = 0; d < 6; ++d)
#pragma omp simd
          for (int k = 0; k < R; ++k) {
            sum[R + k] += rs[d * R + k] * ds[d * R + k];
            sum[2 * R + k] += ss[d * R + k] * ds[d * R + k];
          }
      }
    }
  }
  if (args.dot)
    for (int k = 0; k < (r ? 3 * R : R); ++k) args.dot[k] += sum[k];
}

// out_s = sum over half-bonds of the gradient at s of the affine relative displacement
// du = G_r l (no rotation): (-f, a_s f x n), f = k_s du + (k_n - k_s)(n.du) n, l = (a_s + a_o) n.
template <int R>
DEM_ALWAYS_INLINE void macro_body(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                  const double* G, double* out) {
  const std::uint32_t* first = L.first.data();
  const HalfBond* half = L.half.data();
  for (std::size_t s = begin; s < end; ++s) {
    alignas(64) double acc[6 * R] = {};
    for (std::uint32_t k = first[s]; k < first[s + 1]; ++k) {
      const HalfBond& h = half[k];
      const double nx = h.n[0], ny = h.n[1], nz = h.n[2], length = h.lever_own + h.lever_other;
#pragma omp simd
      for (int r = 0; r < R; ++r) {
        const double dux = length * (G[0 * R + r] * nx + G[1 * R + r] * ny + G[2 * R + r] * nz);
        const double duy = length * (G[3 * R + r] * nx + G[4 * R + r] * ny + G[5 * R + r] * nz);
        const double duz = length * (G[6 * R + r] * nx + G[7 * R + r] * ny + G[8 * R + r] * nz);
        const double un = h.normal_excess * (nx * dux + ny * duy + nz * duz);
        const double fx = h.shear * dux + un * nx;
        const double fy = h.shear * duy + un * ny;
        const double fz = h.shear * duz + un * nz;
        acc[r] -= fx;
        acc[R + r] -= fy;
        acc[2 * R + r] -= fz;
        acc[3 * R + r] += h.lever_own * (fy * nz - fz * ny);
        acc[4 * R + r] += h.lever_own * (fz * nx - fx * nz);
        acc[5 * R + r] += h.lever_own * (fx * ny - fy * nx);
      }
    }
    std::memcpy(out + s * 6 * R, acc, sizeof(acc));
  }
}

template <int R>
DEM_ALWAYS_INLINE void update_body(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                   const double* alpha, const double* __restrict p,
                                   const double* __restrict s, double* __restrict x,
                                   double* __restrict r, double* dot) {
  const double* block = L.block.data();
  alignas(64) double sum[R] = {};
  for (std::size_t b = begin; b < end; ++b) {
    const std::size_t row = b * 6 * R;
    for (int d = 0; d < 6; ++d)
#pragma omp simd
      for (int k = 0; k < R; ++k) {
        x[row + d * R + k] += alpha[k] * p[row + d * R + k];
        r[row + d * R + k] -= alpha[k] * s[row + d * R + k];
      }
    alignas(64) double dr[6 * R];
    block_multiply<R>(block + kBlockStride * b, r + row, dr);
    for (int d = 0; d < 6; ++d)
#pragma omp simd
      for (int k = 0; k < R; ++k) sum[k] += r[row + d * R + k] * dr[d * R + k];
  }
  for (int k = 0; k < R; ++k) dot[k] += sum[k];
}

// A sphere's 6 x R entries as six packs of the R = P::kLanes load cases, d = 0..5.
template <class P>
struct Row6 {
  P d[6];
};

template <class P>
DEM_ALWAYS_INLINE Row6<P> load_row(const double* p) {
  Row6<P> x;
  for (int d = 0; d < 6; ++d) x.d[d] = P::load(p + P::kLanes * d);
  return x;
}

template <class P>
DEM_ALWAYS_INLINE void store_row(const Row6<P>& x, double* p) {
  for (int d = 0; d < 6; ++d) x.d[d].store(p + P::kLanes * d);
}

// dot[k] += lane k of sum, k < P::kLanes.
template <class P>
DEM_ALWAYS_INLINE void add_lanes(P sum, double* dot) {
  alignas(64) double lanes[8];
  sum.store(lanes);
  for (int k = 0; k < P::kLanes; ++k) dot[k] += lanes[k];
}

// M x for a packed symmetric 6x6 block M.
template <class P>
DEM_ALWAYS_INLINE Row6<P> block_multiply6(const double* M, const Row6<P>& x) {
  Row6<P> out;
#pragma GCC unroll 6
  for (int d = 0; d < 6; ++d) {
    P sum = P::set1(M[packed_index(d, 0)]) * x.d[0];
#pragma GCC unroll 6
    for (int e = 1; e < 6; ++e) sum = P::fma(P::set1(M[packed_index(d, e)]), x.d[e], sum);
    out.d[d] = sum;
  }
  return out;
}

// acc += sign K_so q_o, as pull<R>.
template <class P>
DEM_ALWAYS_INLINE void pull6(const HalfBond& h, const double* q, Row6<P>& acc, double sign) {
  const P nx = P::set1(h.n[0]), ny = P::set1(h.n[1]), nz = P::set1(h.n[2]);
  const P ao = P::set1(h.lever_other), as = P::set1(h.lever_own);
  const P ks = P::set1(sign * h.shear), kx = P::set1(sign * h.normal_excess);
  const P kb = P::set1(sign * h.bending), kt = P::set1(sign * h.twisting_excess);
  const P tx = P::load(q + 3 * P::kLanes), ty = P::load(q + 4 * P::kLanes),
          tz = P::load(q + 5 * P::kLanes);
  const P dux = P::fma(ao, P::fms(ny, tz, nz * ty), P::load(q));
  const P duy = P::fma(ao, P::fms(nz, tx, nx * tz), P::load(q + P::kLanes));
  const P duz = P::fma(ao, P::fms(nx, ty, ny * tx), P::load(q + 2 * P::kLanes));
  const P un = kx * P::fma(nx, dux, P::fma(ny, duy, nz * duz));
  const P fx = P::fma(ks, dux, un * nx);
  const P fy = P::fma(ks, duy, un * ny);
  const P fz = P::fma(ks, duz, un * nz);
  const P tn = kt * P::fma(nx, tx, P::fma(ny, ty, nz * tz));
  acc.d[0] = acc.d[0] - fx;
  acc.d[1] = acc.d[1] - fy;
  acc.d[2] = acc.d[2] - fz;
  acc.d[3] = acc.d[3] + P::fms(as, P::fms(fy, nz, fz * ny), P::fma(kb, tx, tn * nx));
  acc.d[4] = acc.d[4] + P::fms(as, P::fms(fz, nx, fx * nz), P::fma(kb, ty, tn * ny));
  acc.d[5] = acc.d[5] + P::fms(as, P::fms(fx, ny, fy * nx), P::fma(kb, tz, tn * nz));
}

template <class P>
DEM_ALWAYS_INLINE void apply6(const OperatorLayout& L, std::size_t begin, std::size_t end,
                              double diagonal_scale, bool upper_only, const double* in,
                              double* out) {
  const auto [first, upper, half, block] = view_of(L);
  const P scale = P::set1(diagonal_scale);
  for (std::size_t s = begin; s < end; ++s) {
    if (s + 2 * kPrefetchDistance < end) {
      const std::size_t a = s + 2 * kPrefetchDistance;
      prefetch_bytes(half + first[a], (first[a + 1] - first[a]) * sizeof(HalfBond));
    }
    if (s + kPrefetchDistance < end) {
      const std::size_t a = s + kPrefetchDistance;
      prefetch_bytes(block + kBlockStride * a, 21 * sizeof(double));
      prefetch_neighbours<P::kLanes>(half, upper_only ? upper[a] : first[a], first[a + 1], in);
    }
    Row6<P> acc = block_multiply6<P>(block + kBlockStride * s, load_row<P>(in + s * 6 * P::kLanes));
    if (diagonal_scale != 1.0)
      for (int d = 0; d < 6; ++d) acc.d[d] = acc.d[d] * scale;
    for (std::uint32_t k = upper_only ? upper[s] : first[s]; k < first[s + 1]; ++k)
      pull6<P>(half[k], in + std::size_t{half[k].other} * 6 * P::kLanes, acc, 1.0);
    store_row(acc, out + s * 6 * P::kLanes);
  }
}

template <class P>
DEM_ALWAYS_INLINE void backward6(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                 const BackwardArgs& args) {
  const LayoutView view = view_of(L);
  const auto [first, upper, half, block] = view;
  const double* inverse = args.inverse;
  const double* p = args.p;
  double *x = args.x, *r = args.r, *v = args.v, *t = args.t;
  const bool has_beta = reads_old_direction<P::kLanes>(args);
  const P b = has_beta ? P::load(args.beta) : P::zero();
  const P a = args.alpha ? P::load(args.alpha) : P::zero();
  P sum = P::zero();
  for (std::size_t s = end; s-- > begin;) {
    prefetch_backward<P::kLanes>(view, args, begin, s);
    double* vs = v + s * 6 * P::kLanes;
    Row6<P> acc;
    if (r) {
      Row6<P> rs = load_row<P>(r + s * 6 * P::kLanes);
      if (args.alpha) {
        // The previous CG step: x += alpha v (the old direction), r -= alpha p (= Ah v).
        const Row6<P> old = load_row<P>(vs), ps = load_row<P>(p + s * 6 * P::kLanes);
        for (int d = 0; d < 6; ++d) {
          P::fma(a, old.d[d], P::load(x + s * 6 * P::kLanes + P::kLanes * d))
              .store(x + s * 6 * P::kLanes + P::kLanes * d);
          rs.d[d] = rs.d[d] - a * ps.d[d];
        }
        store_row(rs, r + s * 6 * P::kLanes);
      }
      acc = block_multiply6<P>(block + kBlockStride * s, rs);
      for (int d = 0; d < 6; ++d) sum = P::fma(rs.d[d], acc.d[d], sum);
      if (has_beta)
        for (int d = 0; d < 6; ++d) acc.d[d] = P::fma(b, P::load(vs + P::kLanes * d), acc.d[d]);
      store_row(acc, vs);
    } else {
      acc = load_row<P>(vs);
    }
    for (std::uint32_t k = upper[s]; k < first[s + 1]; ++k)
      pull6<P>(half[k], t + std::size_t{half[k].other} * 6 * P::kLanes, acc, -1.0);
    store_row(block_multiply6<P>(inverse + kBlockStride * s, acc), t + s * 6 * P::kLanes);
  }
  if (r && args.dot) add_lanes(sum, args.dot);
}

template <class P>
DEM_ALWAYS_INLINE void forward6(const OperatorLayout& L, std::size_t begin, std::size_t end,
                                const ForwardArgs& args) {
  const LayoutView view = view_of(L);
  const auto [first, upper, half, block] = view;
  const double* inverse = args.inverse;
  const double *v = args.v, *t = args.t, *r = args.r;
  double *y = args.y, *s_out = args.s;
  const P cc = P::set1(args.c);
  P sum = P::zero(), sum_rs = P::zero(), sum_ss = P::zero();
  for (std::size_t s = begin; s < end; ++s) {
    prefetch_forward<P::kLanes>(view, args, end, s);
    const Row6<P> vs = load_row<P>(v + s * 6 * P::kLanes);
    Row6<P> acc = vs, ts;
    if (t) {
      ts = load_row<P>(t + s * 6 * P::kLanes);
      const Row6<P> dt = block_multiply6<P>(block + kBlockStride * s, ts);
      for (int d = 0; d < 6; ++d) acc.d[d] = acc.d[d] - cc * dt.d[d];
    }
    for (std::uint32_t k = first[s]; k < upper[s]; ++k)
      pull6<P>(half[k], y + std::size_t{half[k].other} * 6 * P::kLanes, acc, -1.0);
    const Row6<P> ys = block_multiply6<P>(inverse + kBlockStride * s, acc);
    store_row(ys, y + s * 6 * P::kLanes);
    if (s_out) {
      Row6<P> value;
      for (int d = 0; d < 6; ++d) {
        value.d[d] = t ? ts.d[d] + ys.d[d] : ys.d[d];
        value.d[d].store(s_out + s * 6 * P::kLanes + P::kLanes * d);
        sum = P::fma(vs.d[d], value.d[d], sum);
      }
      if (r) {
        const Row6<P> ds = block_multiply6<P>(block + kBlockStride * s, value);
        for (int d = 0; d < 6; ++d) {
          sum_rs = P::fma(P::load(r + s * 6 * P::kLanes + P::kLanes * d), ds.d[d], sum_rs);
          sum_ss = P::fma(value.d[d], ds.d[d], sum_ss);
        }
      }
    }
  }
  if (args.dot) {
    add_lanes(sum, args.dot);
    if (r) {
      add_lanes(sum_rs, args.dot + P::kLanes);
      add_lanes(sum_ss, args.dot + 2 * P::kLanes);
    }
  }
}

template <class P>
DEM_ALWAYS_INLINE void macro6(const OperatorLayout& L, std::size_t begin, std::size_t end,
                              const double* G, double* out) {
  const std::uint32_t* first = L.first.data();
  const HalfBond* half = L.half.data();
  P g[9];
  for (int k = 0; k < 9; ++k) g[k] = P::load(G + P::kLanes * k);
  for (std::size_t s = begin; s < end; ++s) {
    Row6<P> acc;
    for (int d = 0; d < 6; ++d) acc.d[d] = P::zero();
    for (std::uint32_t k = first[s]; k < first[s + 1]; ++k) {
      const HalfBond& h = half[k];
      const P nx = P::set1(h.n[0]), ny = P::set1(h.n[1]), nz = P::set1(h.n[2]);
      const P length = P::set1(h.lever_own + h.lever_other), as = P::set1(h.lever_own);
      const P ks = P::set1(h.shear), kx = P::set1(h.normal_excess);
      const P dux = length * P::fma(g[0], nx, P::fma(g[1], ny, g[2] * nz));
      const P duy = length * P::fma(g[3], nx, P::fma(g[4], ny, g[5] * nz));
      const P duz = length * P::fma(g[6], nx, P::fma(g[7], ny, g[8] * nz));
      const P un = kx * P::fma(nx, dux, P::fma(ny, duy, nz * duz));
      const P fx = P::fma(ks, dux, un * nx);
      const P fy = P::fma(ks, duy, un * ny);
      const P fz = P::fma(ks, duz, un * nz);
      acc.d[0] = acc.d[0] - fx;
      acc.d[1] = acc.d[1] - fy;
      acc.d[2] = acc.d[2] - fz;
      acc.d[3] = P::fma(as, P::fms(fy, nz, fz * ny), acc.d[3]);
      acc.d[4] = P::fma(as, P::fms(fz, nx, fx * nz), acc.d[4]);
      acc.d[5] = P::fma(as, P::fms(fx, ny, fy * nx), acc.d[5]);
    }
    store_row(acc, out + s * 6 * P::kLanes);
  }
}

template <class P>
DEM_ALWAYS_INLINE void update6(const OperatorLayout& L, std::size_t begin, std::size_t end,
                               const double* alpha, const double* p, const double* s, double* x,
                               double* r, double* dot) {
  const double* block = L.block.data();
  const P a = P::load(alpha);
  P sum = P::zero();
  for (std::size_t b = begin; b < end; ++b) {
    Row6<P> rb;
    for (int d = 0; d < 6; ++d) {
      const std::size_t k = (b * 6 + d) * P::kLanes;
      P::fma(a, P::load(p + k), P::load(x + k)).store(x + k);
      rb.d[d] = P::load(r + k) - a * P::load(s + k);
      rb.d[d].store(r + k);
    }
    const Row6<P> dr = block_multiply6<P>(block + kBlockStride * b, rb);
    for (int d = 0; d < 6; ++d) sum = P::fma(rb.d[d], dr.d[d], sum);
  }
  add_lanes(sum, dot);
}

// Entry points: the pack bodies for R = 6 and R = 3 when this instruction set has packs for them.
template <int R>
using PackFor = std::conditional_t<R == 6, Pack6, std::conditional_t<R == 3, Pack3, void>>;

template <int R>
void apply(const OperatorLayout& L, std::size_t b, std::size_t e, double scale, bool upper_only,
           const double* in, double* out) {
  if constexpr (!std::is_void_v<PackFor<R>>)
    apply6<PackFor<R>>(L, b, e, scale, upper_only, in, out);
  else
    apply_body<R>(L, b, e, scale, upper_only, in, out);
}

template <int R>
void backward(const OperatorLayout& L, std::size_t b, std::size_t e, const BackwardArgs& args) {
  if constexpr (!std::is_void_v<PackFor<R>>)
    backward6<PackFor<R>>(L, b, e, args);
  else
    backward_body<R>(L, b, e, args);
}

template <int R>
void forward(const OperatorLayout& L, std::size_t b, std::size_t e, const ForwardArgs& args) {
  if constexpr (!std::is_void_v<PackFor<R>>)
    forward6<PackFor<R>>(L, b, e, args);
  else
    forward_body<R>(L, b, e, args);
}

template <int R>
void update(const OperatorLayout& L, std::size_t b, std::size_t e, const double* alpha,
            const double* p, const double* s, double* x, double* r, double* dot) {
  if constexpr (!std::is_void_v<PackFor<R>>)
    update6<PackFor<R>>(L, b, e, alpha, p, s, x, r, dot);
  else
    update_body<R>(L, b, e, alpha, p, s, x, r, dot);
}

template <int R>
void macro(const OperatorLayout& L, std::size_t b, std::size_t e, const double* G, double* out) {
  if constexpr (!std::is_void_v<PackFor<R>>)
    macro6<PackFor<R>>(L, b, e, G, out);
  else
    macro_body<R>(L, b, e, G, out);
}

template <int R>
SweepKernels<R> kernels(const char* isa) {
  return {&apply<R>, &backward<R>, &forward<R>, &update<R>, &macro<R>, isa};
}
