// Matrix-free bond stiffness operator. Spheres are numbered by spatial tile and every product is
// gathered per sphere, so a parallel sweep is race-free and its sums do not depend on the thread
// count.
// SPDX-License-Identifier: MIT
#include "core/statics/bond_operator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/statics/solver_kernels.hpp"

namespace dem {
namespace {

// Tile size: large tiles sweep closer to the natural (Morton) order, which converges a little
// better (68k spheres: C error 3.7e-6 instead of 4.8e-6 after 15 iterations with 400 instead of
// 24 spheres per tile) and keep more neighbours in cache, while a tile's data (~2.6 kB per sphere)
// should stay in L2 and each colour needs enough tiles to balance the threads. So tiles hold
// about N / (8 kTilesPerColour) spheres, clamped to [kMinTileSpheres, kMaxTileSpheres].
constexpr std::size_t kMinTileSpheres = 48;
constexpr std::size_t kMaxTileSpheres = 256;
constexpr std::size_t kTilesPerColour = 16;
constexpr int kMaxTilesPerAxis = 256;

// Own-sphere diagonal block of one half-bond with unit normal n and own lever a:
//   [[Du, -a k_s N], [a k_s N, a^2 k_s (I - n n^T) + Dt]],
// Du = k_s I + (k_n - k_s) n n^T, Dt = k_b I + (k_t - k_b) n n^T, N the cross-product matrix of n
// (from B^T D B with B = [[-I, a N], [0, -I]], using Du N = k_s N and N^T N = I - n n^T).
void add_own_block(const detail::HalfBond& h, double* M) {
  const double* n = h.n;
  const double a = h.lever_own, ks = h.shear;
  const double N[3][3] = {{0.0, -n[2], n[1]}, {n[2], 0.0, -n[0]}, {-n[1], n[0], 0.0}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double nn = n[r] * n[c], id = (r == c) ? 1.0 : 0.0;
      M[6 * r + c] += ks * id + h.normal_excess * nn;
      M[6 * r + 3 + c] -= a * ks * N[r][c];
      M[6 * (3 + r) + c] += a * ks * N[r][c];
      M[6 * (3 + r) + 3 + c] += a * a * ks * (id - nn) + h.bending * id + h.twisting_excess * nn;
    }
}

}  // namespace

BondOperator::BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                           const std::vector<double>& radius, const std::vector<Bond>& bonds,
                           const NetworkTopology& topology)
    : volume_(cell.volume()) {
  if (topology.component.size() != x.size() || radius.size() != x.size()) {
    throw std::invalid_argument("BondOperator: positions, radii and topology differ in size");
  }
  if (topology.spanning_components == 0) {
    throw NumericalError(
        "bond network does not span the periodic cell: no bonded cluster connects to its own "
        "images in three independent directions (raise the gap ratio or densify the packing)");
  }
  component_count_ = static_cast<int>(topology.spanning_components);

  // Loaded spheres in original order first (provisional numbering).
  std::vector<std::uint32_t> provisional(x.size(), UINT32_MAX);
  std::vector<std::uint32_t> original;
  for (std::size_t p = 0; p < x.size(); ++p) {
    if (topology.component[p] >= 0) {
      provisional[p] = static_cast<std::uint32_t>(original.size());
      original.push_back(static_cast<std::uint32_t>(p));
    }
  }
  const std::size_t spheres = original.size();

  // Geometry of a loaded bond from the input (computed again where needed rather than stored).
  for (const Bond& b : bonds) {
    if (b.i >= x.size() || b.j >= x.size()) {
      throw std::invalid_argument("BondOperator: a bond names a sphere beyond the packing");
    }
  }
  auto geometry = [&](const Bond& b) {
    BondData d;
    d.i = provisional[b.i];
    d.j = provisional[b.j];
    d.l = cell.branch(x[b.i], x[b.j], b.image);
    const double length = d.l.norm();
    if (!(length > 0.0)) throw NumericalError("bond between coincident sphere centres");
    d.n = d.l / length;
    const double half_gap = 0.5 * (length - radius[b.i] - radius[b.j]);
    d.lever_i = radius[b.i] + half_gap;
    d.lever_j = radius[b.j] + half_gap;
    d.normal = b.normal;
    d.shear = b.shear;
    d.bending = b.bending;
    d.twisting = b.twisting;
    return d;
  };
  auto is_loaded = [&](const Bond& b) { return provisional[b.i] != UINT32_MAX; };
  auto is_self = [&](const Bond& b) { return b.i == b.j; };

  // Tile grid in fractional coordinates: n_d tiles along edge d, each at least as wide as the
  // largest fractional extent of a bond, and 1 or even so that the colours alternate around the
  // periodic cell.
  const Eigen::Matrix3d& h_inv = cell.h_inverse();
  std::vector<Eigen::Vector3d> fractional(spheres);
  for (std::size_t s = 0; s < spheres; ++s) {
    const Eigen::Vector3d f = h_inv * x[original[s]];
    for (int a = 0; a < 3; ++a) fractional[s][a] = f[a] - std::floor(f[a]);
  }
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  for (const Bond& b : bonds) {
    if (!is_loaded(b) || is_self(b)) continue;
    extent = extent.cwiseMax((h_inv * cell.branch(x[b.i], x[b.j], b.image)).cwiseAbs());
  }
  std::array<int, 3> tiles{{1, 1, 1}};
  for (int a = 0; a < 3; ++a) {
    const double allowed =
        extent[a] > 0.0 ? std::floor((1.0 - 1e-9) / extent[a]) : double(kMaxTilesPerAxis);
    const int n = static_cast<int>(std::min<double>(allowed, kMaxTilesPerAxis));
    tiles[a] = n >= 2 ? n - n % 2 : 1;
  }
  const std::size_t target =
      std::clamp(spheres / (8 * kTilesPerColour), kMinTileSpheres, kMaxTileSpheres);
  while (tiles[0] * tiles[1] * tiles[2] > 1 &&
         spheres < target * std::size_t(tiles[0] * tiles[1] * tiles[2])) {
    const int a = static_cast<int>(std::max_element(tiles.begin(), tiles.end()) - tiles.begin());
    tiles[a] = tiles[a] > 2 ? tiles[a] - 2 : 1;
  }
  std::vector<std::array<int, 3>> coord(spheres);
  auto place = [&]() {
    for (std::size_t s = 0; s < spheres; ++s)
      for (int a = 0; a < 3; ++a)
        coord[s][a] = std::min(tiles[a] - 1, static_cast<int>(fractional[s][a] * tiles[a]));
  };
  place();
  // Guard against rounding at tile faces: every bond must join the same or adjacent tiles.
  bool adjacent = true;
  for (const Bond& b : bonds) {
    if (!is_loaded(b) || is_self(b)) continue;
    const std::uint32_t i = provisional[b.i], j = provisional[b.j];
    for (int a = 0; a < 3 && adjacent; ++a) {
      if (tiles[a] < 3) continue;
      const int diff = ((coord[j][a] - coord[i][a]) % tiles[a] + tiles[a]) % tiles[a];
      adjacent = diff == 0 || diff == 1 || diff == tiles[a] - 1;
    }
  }
  if (!adjacent) {
    tiles = {{1, 1, 1}};
    place();
  }
  layout_.tiles_per_axis = tiles;

  // Tile rank: by colour (parities), then lexicographic (z, y, x) within the colour.
  const std::size_t tile_count = std::size_t(tiles[0]) * tiles[1] * tiles[2];
  std::vector<std::uint32_t> rank_of_tile(tile_count);
  {
    std::vector<std::uint32_t> per_colour(8, 0);
    auto colour_of = [](int tx, int ty, int tz) {
      return (tx & 1) | (ty & 1) << 1 | (tz & 1) << 2;
    };
    for (int tz = 0; tz < tiles[2]; ++tz)
      for (int ty = 0; ty < tiles[1]; ++ty)
        for (int tx = 0; tx < tiles[0]; ++tx) ++per_colour[colour_of(tx, ty, tz)];
    layout_.colour_first[0] = 0;
    for (int c = 0; c < 8; ++c)
      layout_.colour_first[c + 1] = layout_.colour_first[c] + per_colour[c];
    std::vector<std::uint32_t> fill(layout_.colour_first.begin(), layout_.colour_first.end() - 1);
    for (int tz = 0; tz < tiles[2]; ++tz)
      for (int ty = 0; ty < tiles[1]; ++ty)
        for (int tx = 0; tx < tiles[0]; ++tx)
          rank_of_tile[(std::size_t(tz) * tiles[1] + ty) * tiles[0] + tx] =
              fill[colour_of(tx, ty, tz)]++;
  }
  std::vector<std::uint32_t> tile_of(spheres);
  layout_.tile_first.assign(tile_count + 1, 0);
  for (std::size_t s = 0; s < spheres; ++s) {
    tile_of[s] =
        rank_of_tile[(std::size_t(coord[s][2]) * tiles[1] + coord[s][1]) * tiles[0] + coord[s][0]];
    ++layout_.tile_first[tile_of[s] + 1];
  }
  for (std::size_t t = 0; t < tile_count; ++t) layout_.tile_first[t + 1] += layout_.tile_first[t];

  // Final numbering: stable by tile rank.
  std::vector<std::uint32_t> final_of(spheres);
  {
    std::vector<std::uint32_t> fill(layout_.tile_first.begin(), layout_.tile_first.end() - 1);
    for (std::size_t s = 0; s < spheres; ++s) final_of[s] = fill[tile_of[s]]++;
  }
  sphere_of_dof_.resize(spheres);
  component_.resize(spheres);
  for (std::size_t s = 0; s < spheres; ++s) {
    sphere_of_dof_[final_of[s]] = original[s];
    component_[final_of[s]] = topology.component[original[s]];
  }

  // Half-bonds, grouped per own sphere and sorted by far end; bonds to a sphere's own image apart.
  layout_.spheres = spheres;
  layout_.first.assign(spheres + 1, 0);
  std::size_t pair_bonds = 0;
  for (const Bond& b : bonds) {
    if (!is_loaded(b)) continue;  // a bond of an excluded cluster
    if (is_self(b)) {
      BondData d = geometry(b);
      d.i = d.j = final_of[d.i];
      self_bonds_.push_back(d);
      continue;
    }
    ++layout_.first[final_of[provisional[b.i]] + 1];
    ++layout_.first[final_of[provisional[b.j]] + 1];
    ++pair_bonds;
  }
  if (2 * pair_bonds >= std::size_t{UINT32_MAX}) {
    throw std::invalid_argument("BondOperator: more than 2^31 bonds");
  }
  for (std::size_t s = 0; s < spheres; ++s) layout_.first[s + 1] += layout_.first[s];
  layout_.half.resize(layout_.first[spheres]);
  {
    Buffer<std::uint32_t> fill(layout_.first.begin(), layout_.first.end() - 1);
    for (const Bond& b : bonds) {
      if (!is_loaded(b) || is_self(b)) continue;
      BondData d = geometry(b);
      d.i = final_of[d.i];
      d.j = final_of[d.j];
      for (int end = 0; end < 2; ++end) {
        detail::HalfBond hb;
        const double sign = end == 0 ? 1.0 : -1.0;
        hb.other = end == 0 ? d.j : d.i;
        for (int a = 0; a < 3; ++a) hb.n[a] = sign * d.n[a];
        hb.lever_own = end == 0 ? d.lever_i : d.lever_j;
        hb.lever_other = end == 0 ? d.lever_j : d.lever_i;
        hb.shear = d.shear;
        hb.normal_excess = d.normal - d.shear;
        hb.bending = d.bending;
        hb.twisting_excess = d.twisting - d.bending;
        layout_.half[fill[end == 0 ? d.i : d.j]++] = hb;
      }
    }
  }
  layout_.upper.resize(spheres);
  layout_.block.resize(detail::kBlockStride * spheres);
  const detail::HalfBond* half = layout_.half.data();
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < spheres; ++s) {
    detail::HalfBond* begin = layout_.half.data() + layout_.first[s];
    detail::HalfBond* end = layout_.half.data() + layout_.first[s + 1];
    for (detail::HalfBond* a = begin + 1; a < end; ++a) {  // insertion sort: short and stable
      const detail::HalfBond key = *a;
      detail::HalfBond* b = a;
      for (; b > begin && (b - 1)->other > key.other; --b) *b = *(b - 1);
      *b = key;
    }
    std::uint32_t k = layout_.first[s];
    while (k < layout_.first[s + 1] && half[k].other < s) ++k;
    layout_.upper[s] = k;
    double M[36] = {};
    for (std::uint32_t q = layout_.first[s]; q < layout_.first[s + 1]; ++q)
      add_own_block(half[q], M);
    double* packed = &layout_.block[detail::kBlockStride * s];
    std::fill(packed, packed + detail::kBlockStride, 0.0);
    for (int r = 0; r < 6; ++r)
      for (int c = r; c < 6; ++c)
        packed[detail::packed_index(r, c)] = 0.5 * (M[6 * r + c] + M[6 * c + r]);
  }
  // Bond b of the operator order: the half-bond of its lower-numbered end.
  bond_half_.reserve(pair_bonds);
  for (std::size_t s = 0; s < spheres; ++s)
    for (std::uint32_t k = layout_.upper[s]; k < layout_.first[s + 1]; ++k) bond_half_.push_back(k);

  // A bond to the sphere's own image: du = (a_i + a_j) n x theta, so its block is
  // (a_i + a_j)^2 k_s (I - n n^T) on the rotations.
  for (const BondData& d : self_bonds_) {
    const double L = d.lever_i + d.lever_j;
    double* packed = &layout_.block[detail::kBlockStride * d.i];
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c)
        packed[detail::packed_index(3 + r, 3 + c)] +=
            L * L * d.shear * ((r == c ? 1.0 : 0.0) - d.n[r] * d.n[c]);
  }
}

template <int R>
void BondOperator::apply(const double* in, double* out) const {
  const auto& kernel = detail::sweep_kernels<R>();
  const std::size_t tiles = layout_.tile_count();
#pragma omp parallel for schedule(static)
  for (std::size_t t = 0; t < tiles; ++t)
    kernel.apply(layout_, layout_.tile_first[t], layout_.tile_first[t + 1], 1.0, false, in, out);
}

template <int R>
void BondOperator::apply_macro(const Eigen::Matrix3d* G, double* out) const {
  alignas(64) double gradient[9 * R];
  for (int r = 0; r < R; ++r)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) gradient[(3 * a + b) * R + r] = G[r](a, b);
  const auto& kernel = detail::sweep_kernels<R>();
  const std::size_t tiles = layout_.tile_count();
#pragma omp parallel for schedule(static)
  for (std::size_t t = 0; t < tiles; ++t)
    kernel.macro(layout_, layout_.tile_first[t], layout_.tile_first[t + 1], gradient, out);
  // A bond to the sphere's own image acts on it from both ends: i gets (-f, a_i f x n) and j
  // gets (f, a_j f x n) with f from du = G l, so the sphere gets (0, (a_i + a_j) f x n).
  for (const BondData& d : self_bonds_) {
    double* o = out + std::size_t{d.i} * 6 * R;
    for (int r = 0; r < R; ++r) {
      const Eigen::Vector3d du = G[r] * d.l;
      const Eigen::Vector3d f = d.shear * du + (d.normal - d.shear) * d.n.dot(du) * d.n;
      const Eigen::Vector3d moment = (d.lever_i + d.lever_j) * f.cross(d.n);
      for (int a = 0; a < 3; ++a) o[(3 + a) * R + r] += moment[a];
    }
  }
}

template <typename Fn>
void BondOperator::for_each_pair_bond(std::size_t begin, std::size_t end, Fn fn) const {
  for (std::size_t s = begin; s < end; ++s)
    for (std::uint32_t k = layout_.upper[s]; k < layout_.first[s + 1]; ++k) {
      const detail::HalfBond& h = layout_.half[k];
      BondData d;
      d.i = static_cast<std::uint32_t>(s);
      d.j = h.other;
      d.n = Eigen::Vector3d(h.n[0], h.n[1], h.n[2]);
      d.l = (h.lever_own + h.lever_other) * d.n;
      d.lever_i = h.lever_own;
      d.lever_j = h.lever_other;
      d.shear = h.shear;
      d.normal = h.shear + h.normal_excess;
      d.bending = h.bending;
      d.twisting = h.bending + h.twisting_excess;
      fn(d);
    }
}

BondOperator::BondData BondOperator::bond(std::size_t b) const {
  if (b >= bond_half_.size()) return self_bonds_.at(b - bond_half_.size());
  const std::uint32_t k = bond_half_[b];
  // The own sphere: the last s with first[s] <= k.
  const std::uint32_t* first = layout_.first.data();
  const std::size_t s =
      static_cast<std::size_t>(std::upper_bound(first, first + sphere_count() + 1, k) - first) - 1;
  BondData d;
  std::size_t offset = k - layout_.upper[s];
  for_each_pair_bond(s, s + 1, [&](const BondData& e) {
    if (offset-- == 0) d = e;
  });
  return d;
}

Matrix6d BondOperator::affine_stiffness() const {
  // A_kl = sum_b (e_k l) . Du (e_l l) over the Voigt unit strains e_k (engineering shear:
  // e_23 = e_32 = 1/2). With l = L n, b_k = e_k n and g_k = n . b_k:
  //   A_kl = sum_b L^2 (k_s b_k . b_l + (k_n - k_s) g_k g_l),
  // g = (n0^2, n1^2, n2^2, n1 n2, n0 n2, n0 n1), and b_k . b_l from the products of n.
  // Summed in fixed chunks of spheres so the result does not depend on the thread count.
  auto add = [](const double* n, double length, double shear, double excess, double* acc) {
    const double n00 = n[0] * n[0], n11 = n[1] * n[1], n22 = n[2] * n[2];
    const double n01 = n[0] * n[1], n02 = n[0] * n[2], n12 = n[1] * n[2];
    const double g[6] = {n00, n11, n22, n12, n02, n01};
    const double D[6][6] = {
        {n00, 0.0, 0.0, 0.0, 0.5 * n02, 0.5 * n01},
        {0.0, n11, 0.0, 0.5 * n12, 0.0, 0.5 * n01},
        {0.0, 0.0, n22, 0.5 * n12, 0.5 * n02, 0.0},
        {0.0, 0.5 * n12, 0.5 * n12, 0.25 * (n11 + n22), 0.25 * n01, 0.25 * n02},
        {0.5 * n02, 0.0, 0.5 * n02, 0.25 * n01, 0.25 * (n00 + n22), 0.25 * n12},
        {0.5 * n01, 0.5 * n01, 0.0, 0.25 * n02, 0.25 * n12, 0.25 * (n00 + n11)}};
    const double w1 = shear * length * length, w2 = excess * length * length;
    int m = 0;
    for (int k = 0; k < 6; ++k)
      for (int l = k; l < 6; ++l) acc[m++] += w1 * D[k][l] + w2 * g[k] * g[l];
  };
  std::vector<double> sum = deterministic_sum(sphere_count(), 21, [&](std::size_t s, double* acc) {
    for (std::uint32_t k = layout_.upper[s]; k < layout_.first[s + 1]; ++k) {
      const detail::HalfBond& h = layout_.half[k];
      add(h.n, h.lever_own + h.lever_other, h.shear, h.normal_excess, acc);
    }
  });
  for (const BondData& d : self_bonds_) {
    const double n[3] = {d.n.x(), d.n.y(), d.n.z()};
    add(n, d.l.norm(), d.shear, d.normal - d.shear, sum.data());
  }
  Matrix6d A;
  int m = 0;
  for (int k = 0; k < 6; ++k)
    for (int l = k; l < 6; ++l) A(k, l) = A(l, k) = sum[m++];
  return A / volume_;
}

std::vector<Matrix6d> BondOperator::diagonal_blocks() const {
  std::vector<Matrix6d> blocks(sphere_count());
  for (std::size_t s = 0; s < blocks.size(); ++s)
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        blocks[s](r, c) = layout_.block[detail::kBlockStride * s + detail::packed_index(r, c)];
  return blocks;
}

void BondOperator::bond_forces(const Eigen::Matrix3d& G, const std::vector<Eigen::Vector3d>& w,
                               const std::vector<Eigen::Vector3d>& theta,
                               std::vector<Eigen::Vector3d>& f,
                               std::vector<Eigen::Vector3d>& m) const {
  if (w.size() != sphere_count() || theta.size() != sphere_count()) {
    throw std::invalid_argument("bond_forces: one w and one theta per loaded sphere");
  }
  f.resize(bond_count());
  m.resize(bond_count());
  std::size_t b = 0;
  auto forces = [&](const BondData& d) {
    const Eigen::Vector3d phi = d.lever_i * theta[d.i] + d.lever_j * theta[d.j];
    const Eigen::Vector3d du = G * d.l + w[d.j] - w[d.i] + d.n.cross(phi);
    const Eigen::Vector3d dt = theta[d.j] - theta[d.i];
    f[b] = d.shear * du + (d.normal - d.shear) * d.n.dot(du) * d.n;
    m[b] = d.bending * dt + (d.twisting - d.bending) * d.n.dot(dt) * d.n;
    ++b;
  };
  for_each_pair_bond(0, sphere_count(), forces);
  for (const BondData& d : self_bonds_) forces(d);
}

Eigen::Matrix3d BondOperator::love_weber_stress(const std::vector<Eigen::Vector3d>& f) const {
  if (f.size() != bond_count()) throw std::invalid_argument("love_weber_stress: one f per bond");
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  std::size_t b = 0;
  auto add = [&](const BondData& d) { sigma.noalias() += f[b++] * d.l.transpose(); };
  for_each_pair_bond(0, sphere_count(), add);
  for (const BondData& d : self_bonds_) add(d);
  return sigma / volume_;
}

template void BondOperator::apply<1>(const double*, double*) const;
template void BondOperator::apply<3>(const double*, double*) const;
template void BondOperator::apply<6>(const double*, double*) const;
template void BondOperator::apply_macro<1>(const Eigen::Matrix3d*, double*) const;
template void BondOperator::apply_macro<3>(const Eigen::Matrix3d*, double*) const;
template void BondOperator::apply_macro<6>(const Eigen::Matrix3d*, double*) const;

}  // namespace dem
