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
#include "core/network/bond_material.hpp"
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
// Added to the packed upper triangle P only: the block is exactly symmetric term by term (N is
// antisymmetric, nn = n_r n_c = n_c n_r), so the lower triangle would repeat these sums bitwise.
void add_own_block(const detail::HalfBond& h, double* P) {
  const double* n = h.n;
  const double a = h.lever_own, ks = h.shear;
  const double N[3][3] = {{0.0, -n[2], n[1]}, {n[2], 0.0, -n[0]}, {-n[1], n[0], 0.0}};
#pragma GCC unroll 3
  for (int r = 0; r < 3; ++r) {
#pragma GCC unroll 3
    for (int c = r; c < 3; ++c) {
      const double nn = n[r] * n[c], id = (r == c) ? 1.0 : 0.0;
      P[detail::packed_index(r, c)] += ks * id + h.normal_excess * nn;
      P[detail::packed_index(3 + r, 3 + c)] +=
          a * a * ks * (id - nn) + h.bending * id + h.twisting_excess * nn;
    }
#pragma GCC unroll 3
    for (int c = 0; c < 3; ++c) P[detail::packed_index(r, 3 + c)] -= a * ks * N[r][c];
  }
}

// Loaded spheres in original order: the provisional numbering, before tiling.
struct LoadedSpheres {
  std::vector<std::uint32_t> index_of;  // provisional number of sphere p, UINT32_MAX if unloaded
  std::vector<std::uint32_t> original;  // sphere of provisional number s
  // A bond of the loaded set (its ends lie in one cluster, so one end decides).
  bool has(const Bond& b) const { return index_of[b.i] != UINT32_MAX; }
};

LoadedSpheres list_loaded_spheres(const NetworkTopology& topology) {
  LoadedSpheres loaded;
  loaded.index_of.assign(topology.component.size(), UINT32_MAX);
  for (std::size_t p = 0; p < topology.component.size(); ++p) {
    if (topology.component[p] >= 0) {
      loaded.index_of[p] = static_cast<std::uint32_t>(loaded.original.size());
      loaded.original.push_back(static_cast<std::uint32_t>(p));
    }
  }
  return loaded;
}

bool is_self(const Bond& b) { return b.i == b.j; }

// The tile grid and the tile of each loaded sphere (provisional order).
struct TilePlan {
  std::array<int, 3> tiles{{1, 1, 1}};
  std::vector<std::array<int, 3>> coord;
};

// Tiles per axis: each at least as wide as the largest fractional extent of a bond and 1 or even
// (so that the colours alternate around the periodic cell), then coarsened until the tiles hold
// about the target number of spheres.
std::array<int, 3> tiles_per_axis(const Eigen::Vector3d& extent, std::size_t spheres) {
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
  return tiles;
}

std::vector<std::array<int, 3>> place_in_tiles(const std::vector<Eigen::Vector3d>& fractional,
                                               const std::array<int, 3>& tiles) {
  std::vector<std::array<int, 3>> coord(fractional.size());
  for (std::size_t s = 0; s < fractional.size(); ++s)
    for (int a = 0; a < 3; ++a)
      coord[s][a] = std::min(tiles[a] - 1, static_cast<int>(fractional[s][a] * tiles[a]));
  return coord;
}

// Guard against rounding at tile faces: every bond must join the same or adjacent tiles.
bool bonds_join_adjacent_tiles(const TilePlan& plan, const std::vector<Bond>& bonds,
                               const LoadedSpheres& loaded) {
  int distant = 0;  // bonds across non-adjacent tiles (a count: the same for any thread count)
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(bonds.size());
#pragma omp parallel for schedule(static) reduction(+ : distant)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const Bond& b = bonds[k];
    if (!loaded.has(b) || is_self(b)) continue;
    const std::uint32_t i = loaded.index_of[b.i], j = loaded.index_of[b.j];
    for (int a = 0; a < 3; ++a) {
      const int n = plan.tiles[a];
      if (n < 3) continue;
      // Tile coordinates lie in [0, n), so one wrap makes the difference periodic.
      int diff = plan.coord[j][a] - plan.coord[i][a];
      if (diff < 0) diff += n;
      if (!(diff == 0 || diff == 1 || diff == n - 1)) {
        ++distant;
        break;
      }
    }
  }
  return distant == 0;
}

// Tile grid in fractional coordinates and the tile of each loaded sphere; a single tile when
// rounding puts a bond across non-adjacent tiles. The loops run in parallel: the maximum and the
// count they reduce to are exact, so the plan does not depend on the thread count.
// A given grid (`given`, a distributed operator's) is used as it is; a bond across non-adjacent
// tiles is then an error.
TilePlan plan_tiles(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                    const std::vector<Bond>& bonds, const LoadedSpheres& loaded,
                    const std::array<int, 3>* given) {
  const Eigen::Matrix3d& h_inv = cell.h_inverse();
  const std::size_t spheres = loaded.original.size();
  std::vector<Eigen::Vector3d> fractional(spheres);
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < spheres; ++s) {
    const Eigen::Vector3d f = h_inv * x[loaded.original[s]];
    for (int a = 0; a < 3; ++a) fractional[s][a] = f[a] - std::floor(f[a]);
  }
  if (given) {
    TilePlan plan;
    plan.tiles = *given;
    plan.coord = place_in_tiles(fractional, plan.tiles);
    if (!bonds_join_adjacent_tiles(plan, bonds, loaded)) {
      throw NumericalError("BondOperator: a bond joins non-adjacent tiles of the given grid");
    }
    return plan;
  }
  double extent[3] = {0.0, 0.0, 0.0};
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(bonds.size());
#pragma omp parallel for schedule(static) reduction(max : extent[:3])
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const Bond& b = bonds[k];
    if (!loaded.has(b) || is_self(b)) continue;
    const Eigen::Vector3d e = (h_inv * cell.branch(x[b.i], x[b.j], b.image)).cwiseAbs();
    for (int a = 0; a < 3; ++a) extent[a] = std::max(extent[a], e[a]);
  }
  TilePlan plan;
  plan.tiles = tiles_per_axis(Eigen::Vector3d(extent[0], extent[1], extent[2]), spheres);
  plan.coord = place_in_tiles(fractional, plan.tiles);
  if (!bonds_join_adjacent_tiles(plan, bonds, loaded)) {
    plan.tiles = {{1, 1, 1}};
    plan.coord = place_in_tiles(fractional, plan.tiles);
  }
  return plan;
}

// Tile rank: by colour (parities), then lexicographic (z, y, x) within the colour. Sets
// layout.colour_first.
std::vector<std::uint32_t> rank_tiles(const std::array<int, 3>& tiles,
                                      detail::OperatorLayout& layout) {
  const std::size_t tile_count = std::size_t(tiles[0]) * tiles[1] * tiles[2];
  std::vector<std::uint32_t> rank_of_tile(tile_count);
  std::vector<std::uint32_t> per_colour(8, 0);
  auto colour_of = [](int tx, int ty, int tz) { return (tx & 1) | (ty & 1) << 1 | (tz & 1) << 2; };
  for (int tz = 0; tz < tiles[2]; ++tz)
    for (int ty = 0; ty < tiles[1]; ++ty)
      for (int tx = 0; tx < tiles[0]; ++tx) ++per_colour[colour_of(tx, ty, tz)];
  layout.colour_first[0] = 0;
  for (int c = 0; c < 8; ++c) layout.colour_first[c + 1] = layout.colour_first[c] + per_colour[c];
  std::vector<std::uint32_t> fill(layout.colour_first.begin(), layout.colour_first.end() - 1);
  layout.tile_coord.resize(tile_count);
  for (int tz = 0; tz < tiles[2]; ++tz)
    for (int ty = 0; ty < tiles[1]; ++ty)
      for (int tx = 0; tx < tiles[0]; ++tx) {
        const std::uint32_t rank = fill[colour_of(tx, ty, tz)]++;
        rank_of_tile[(std::size_t(tz) * tiles[1] + ty) * tiles[0] + tx] = rank;
        layout.tile_coord[rank] = {{tx, ty, tz}};
      }
  return rank_of_tile;
}

// Final (sweep-order) number of each provisional sphere: stable by tile rank. Sets the tile
// arrays of `layout`.
std::vector<std::uint32_t> number_spheres(const TilePlan& plan, detail::OperatorLayout& layout) {
  const std::array<int, 3>& tiles = plan.tiles;
  const std::size_t spheres = plan.coord.size();
  const std::vector<std::uint32_t> rank_of_tile = rank_tiles(tiles, layout);
  layout.tiles_per_axis = tiles;
  std::vector<std::uint32_t> tile_of(spheres);
  layout.tile_first.assign(rank_of_tile.size() + 1, 0);
  for (std::size_t s = 0; s < spheres; ++s) {
    const std::array<int, 3>& c = plan.coord[s];
    tile_of[s] = rank_of_tile[(std::size_t(c[2]) * tiles[1] + c[1]) * tiles[0] + c[0]];
    ++layout.tile_first[tile_of[s] + 1];
  }
  for (std::size_t t = 0; t + 1 < layout.tile_first.size(); ++t)
    layout.tile_first[t + 1] += layout.tile_first[t];
  std::vector<std::uint32_t> final_of(spheres);
  std::vector<std::uint32_t> fill(layout.tile_first.begin(), layout.tile_first.end() - 1);
  for (std::size_t s = 0; s < spheres; ++s) final_of[s] = fill[tile_of[s]]++;
  return final_of;
}

// Sorts the half-bonds of sphere s by far end (insertion sort: short and stable) and sets
// upper[s], the first with a far end after s.
void sort_half_bonds(detail::OperatorLayout& layout, std::size_t s) {
  detail::HalfBond* begin = layout.half.data() + layout.first[s];
  detail::HalfBond* end = layout.half.data() + layout.first[s + 1];
  for (detail::HalfBond* a = begin + 1; a < end; ++a) {
    const detail::HalfBond key = *a;
    detail::HalfBond* b = a;
    for (; b > begin && (b - 1)->other > key.other; --b) *b = *(b - 1);
    *b = key;
  }
  std::uint32_t k = layout.first[s];
  while (k < layout.first[s + 1] && layout.half[k].other < s) ++k;
  layout.upper[s] = k;
}

// The packed diagonal block of sphere s from its half-bonds.
void assemble_block(detail::OperatorLayout& layout, std::size_t s) {
  double P[detail::kBlockStride] = {};
  for (std::uint32_t q = layout.first[s]; q < layout.first[s + 1]; ++q)
    add_own_block(layout.half[q], P);
  std::copy(P, P + detail::kBlockStride, &layout.block[detail::kBlockStride * s]);
}

}  // namespace

BondOperator::BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                           const std::vector<double>& radius, const std::vector<Bond>& bonds,
                           const NetworkTopology& topology, ContactPoint point)
    : BondOperator(cell, x, radius, bonds, topology, point, nullptr) {}

BondOperator::BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                           const std::vector<double>& radius, const std::vector<Bond>& bonds,
                           const NetworkTopology& topology, ContactPoint point,
                           const std::array<int, 3>& tiles)
    : BondOperator(cell, x, radius, bonds, topology, point, &tiles) {}

std::array<int, 3> BondOperator::tile_grid(const Eigen::Vector3d& extent, std::size_t spheres) {
  return tiles_per_axis(extent, spheres);
}

BondOperator::BondOperator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                           const std::vector<double>& radius, const std::vector<Bond>& bonds,
                           const NetworkTopology& topology, ContactPoint point,
                           const std::array<int, 3>* tiles)
    : input_bonds_(bonds.size()), volume_(cell.volume()) {
  check_inputs(x, radius, bonds, topology);
  component_count_ = static_cast<int>(topology.spanning_components);
  const LoadedSpheres loaded = list_loaded_spheres(topology);
  const std::vector<std::uint32_t> final_of =
      number_spheres(plan_tiles(cell, x, bonds, loaded, tiles), layout_);
  const std::size_t spheres = final_of.size();
  std::vector<std::uint32_t> dof_of(x.size(), UINT32_MAX);  // final number of sphere p
  sphere_of_dof_.resize(spheres);
  component_.resize(spheres);
  for (std::size_t s = 0; s < spheres; ++s) {
    dof_of[loaded.original[s]] = final_of[s];
    sphere_of_dof_[final_of[s]] = loaded.original[s];
    component_[final_of[s]] = topology.component[loaded.original[s]];
  }
  build_half_bonds(cell, x, radius, bonds, dof_of, point);
  add_self_bond_blocks();
}

void BondOperator::check_inputs(const std::vector<Eigen::Vector3d>& x,
                                const std::vector<double>& radius, const std::vector<Bond>& bonds,
                                const NetworkTopology& topology) {
  if (topology.component.size() != x.size() || radius.size() != x.size()) {
    throw std::invalid_argument("BondOperator: positions, radii and topology differ in size");
  }
  if (topology.spanning_components == 0) {
    throw NumericalError(
        "bond network does not span the periodic cell: no bonded cluster connects to its own "
        "images in three independent directions (raise the gap ratio or densify the packing)");
  }
  if (bonds.size() >= std::size_t{UINT32_MAX}) {
    throw std::invalid_argument("BondOperator: 2^32 - 1 bonds or more");
  }
  for (const Bond& b : bonds) {
    if (b.i >= x.size() || b.j >= x.size()) {
      throw std::invalid_argument("BondOperator: a bond names a sphere beyond the packing");
    }
  }
}

BondOperator::BondData BondOperator::bond_geometry(
    const Cell& cell, const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius,
    const std::vector<Bond>& bonds, std::uint32_t input, const std::vector<std::uint32_t>& dof_of,
    ContactPoint point) {
  const Bond& b = bonds[input];
  BondData d;
  d.input = input;
  d.i = dof_of[b.i];
  d.j = dof_of[b.j];
  d.l = cell.branch(x[b.i], x[b.j], b.image);
  const double length = d.l.norm();
  if (!(length > 0.0)) throw NumericalError("bond between coincident sphere centres");
  d.n = d.l / length;
  const ContactLevers levers = contact_levers(length, radius[b.i], radius[b.j], point);
  d.lever_i = levers.i;
  d.lever_j = levers.j;
  d.normal = b.normal;
  d.shear = b.shear;
  d.bending = b.bending;
  d.twisting = b.twisting;
  return d;
}

void BondOperator::build_half_bonds(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                                    const std::vector<double>& radius,
                                    const std::vector<Bond>& bonds,
                                    const std::vector<std::uint32_t>& dof_of,
                                    ContactPoint point) {
  // Half-bonds, grouped per own sphere and sorted by far end; bonds to a sphere's own image apart.
  // A serial pass assigns every half-bond its slot (in input order within a sphere, so the
  // stable sort below sees the same order for any thread count); the geometry is then computed
  // in parallel, each bond writing only its own two slots.
  const std::size_t spheres = sphere_of_dof_.size();
  auto is_loaded = [&](const Bond& b) { return dof_of[b.i] != UINT32_MAX; };
  layout_.spheres = spheres;
  layout_.first.assign(spheres + 1, 0);
  std::size_t pair_bonds = 0;
  for (std::uint32_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    if (!is_loaded(b)) continue;  // a bond of an excluded cluster
    if (is_self(b)) {
      self_bonds_.push_back(bond_geometry(cell, x, radius, bonds, k, dof_of, point));
      continue;
    }
    ++layout_.first[dof_of[b.i] + 1];
    ++layout_.first[dof_of[b.j] + 1];
    ++pair_bonds;
  }
  if (2 * pair_bonds >= std::size_t{UINT32_MAX}) {
    throw std::invalid_argument("BondOperator: more than 2^31 bonds");
  }
  for (std::size_t s = 0; s < spheres; ++s) layout_.first[s + 1] += layout_.first[s];
  layout_.half.resize(layout_.first[spheres]);
  constexpr std::uint32_t kNoSlot = UINT32_MAX;
  Buffer<std::uint32_t> slot(2 * bonds.size());  // slots of the half-bonds at ends i and j
  {
    Buffer<std::uint32_t> fill(layout_.first.begin(), layout_.first.end() - 1);
    for (std::uint32_t k = 0; k < bonds.size(); ++k) {
      const Bond& b = bonds[k];
      const bool is_pair = is_loaded(b) && !is_self(b);
      slot[2 * k] = is_pair ? fill[dof_of[b.i]]++ : kNoSlot;
      slot[2 * k + 1] = is_pair ? fill[dof_of[b.j]]++ : kNoSlot;
    }
  }
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(bonds.size());
  bool is_degenerate = false;
#pragma omp parallel for schedule(static) reduction(|| : is_degenerate)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    if (slot[2 * k] == kNoSlot) continue;
    BondData d;
    try {
      d = bond_geometry(cell, x, radius, bonds, static_cast<std::uint32_t>(k), dof_of, point);
    } catch (const NumericalError&) {
      is_degenerate = true;  // rethrown outside the parallel region
      continue;
    }
    for (int end = 0; end < 2; ++end) layout_.half[slot[2 * k + end]] = half_bond(d, end);
  }
  if (is_degenerate) throw NumericalError("bond between coincident sphere centres");
  layout_.upper.resize(spheres);
  layout_.block.resize(detail::kBlockStride * spheres);
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < spheres; ++s) {
    sort_half_bonds(layout_, s);
    assemble_block(layout_, s);
  }
  // Bond b of the operator order: the half-bond of its lower-numbered end. The bonds of sphere s
  // start at the count of upper half-bonds of the spheres before it.
  Buffer<std::uint32_t> bond_first(spheres + 1);
  bond_first[0] = 0;
  for (std::size_t s = 0; s < spheres; ++s)
    bond_first[s + 1] = bond_first[s] + (layout_.first[s + 1] - layout_.upper[s]);
  bond_half_.resize(pair_bonds);
  reversed_.resize(pair_bonds);
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < spheres; ++s)
    for (std::uint32_t k = layout_.upper[s], b = bond_first[s]; k < layout_.first[s + 1];
         ++k, ++b) {
      bond_half_[b] = k;
      reversed_[b] = bonds[layout_.half[k].bond].i != sphere_of_dof_[s];
    }
}

void BondOperator::restiffen(const std::vector<Bond>& bonds) {
  if (bonds.size() != input_bonds_) {
    throw std::invalid_argument("BondOperator::restiffen: " + std::to_string(bonds.size()) +
                                " bonds given, the operator was built from " +
                                std::to_string(input_bonds_));
  }
  // Checked before anything changes, so a refused list leaves the operator as it was.
  const std::size_t spheres = sphere_count();
  int mismatched = 0;
#pragma omp parallel for schedule(static) reduction(+ : mismatched)
  for (std::size_t s = 0; s < spheres; ++s)
    for (std::uint32_t k = layout_.upper[s]; k < layout_.first[s + 1]; ++k) {
      const Bond& b = bonds[layout_.half[k].bond];
      const std::uint32_t own = sphere_of_dof_[s], other = sphere_of_dof_[layout_.half[k].other];
      if (!((b.i == own && b.j == other) || (b.i == other && b.j == own))) ++mismatched;
    }
  for (const BondData& d : self_bonds_) {
    const Bond& b = bonds[d.input];
    if (b.i != sphere_of_dof_[d.i] || b.j != b.i) ++mismatched;
  }
  if (mismatched > 0) {
    throw std::invalid_argument("BondOperator::restiffen: " + std::to_string(mismatched) +
                                " bonds join other spheres than the bonds the operator was "
                                "built from");
  }
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < spheres; ++s) {
    for (std::uint32_t k = layout_.first[s]; k < layout_.first[s + 1]; ++k) {
      // The expressions of half_bond(), so the values are bitwise those of a fresh build.
      detail::HalfBond& h = layout_.half[k];
      const Bond& b = bonds[h.bond];
      h.shear = b.shear;
      h.normal_excess = b.normal - b.shear;
      h.bending = b.bending;
      h.twisting_excess = b.twisting - b.bending;
    }
    assemble_block(layout_, s);
  }
  for (BondData& d : self_bonds_) {
    const Bond& b = bonds[d.input];
    d.normal = b.normal;
    d.shear = b.shear;
    d.bending = b.bending;
    d.twisting = b.twisting;
  }
  add_self_bond_blocks();
}

detail::HalfBond BondOperator::half_bond(const BondData& d, int end) {
  detail::HalfBond hb;
  const double sign = end == 0 ? 1.0 : -1.0;
  hb.other = end == 0 ? d.j : d.i;
  hb.bond = d.input;
  for (int a = 0; a < 3; ++a) hb.n[a] = sign * d.n[a];
  hb.lever_own = end == 0 ? d.lever_i : d.lever_j;
  hb.lever_other = end == 0 ? d.lever_j : d.lever_i;
  hb.shear = d.shear;
  hb.normal_excess = d.normal - d.shear;
  hb.bending = d.bending;
  hb.twisting_excess = d.twisting - d.bending;
  return hb;
}

// A bond to the sphere's own image: du = (a_i + a_j) n x theta, so its block is
// (a_i + a_j)^2 k_s (I - n n^T) on the rotations.
void BondOperator::add_self_bond_blocks() {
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
      d.input = h.bond;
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

BondOperator::InputBond BondOperator::input_bond(std::size_t b) const {
  if (b >= bond_half_.size()) return {self_bonds_.at(b - bond_half_.size()).input, false};
  return {layout_.half[bond_half_[b]].bond, reversed_[b] != 0};
}

namespace {

// The affine term of one bond, added to the upper triangle (21 entries, row by row) of `acc`:
// A_kl = sum_b (e_k l) . Du (e_l l) over the Voigt unit strains e_k (engineering shear:
// e_23 = e_32 = 1/2). With l = L n, b_k = e_k n and g_k = n . b_k:
//   A_kl = sum_b L^2 (k_s b_k . b_l + (k_n - k_s) g_k g_l),
// g = (n0^2, n1^2, n2^2, n1 n2, n0 n2, n0 n1), and b_k . b_l from the products of n.
void add_affine_term(const double* n, double length, double shear, double excess, double* acc) {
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
}

Matrix6d unpack_affine(const std::vector<double>& sum, double volume) {
  Matrix6d A;
  int m = 0;
  for (int k = 0; k < 6; ++k)
    for (int l = k; l < 6; ++l) A(k, l) = A(l, k) = sum[m++];
  return A / volume;
}

}  // namespace

// Summed in fixed chunks of spheres so the result does not depend on the thread count.
Matrix6d BondOperator::affine_stiffness() const {
  std::vector<double> sum = deterministic_sum(sphere_count(), 21, [&](std::size_t s, double* acc) {
    for (std::uint32_t k = layout_.upper[s]; k < layout_.first[s + 1]; ++k) {
      const detail::HalfBond& h = layout_.half[k];
      add_affine_term(h.n, h.lever_own + h.lever_other, h.shear, h.normal_excess, acc);
    }
  });
  for (const BondData& d : self_bonds_) {
    const double n[3] = {d.n.x(), d.n.y(), d.n.z()};
    add_affine_term(n, d.l.norm(), d.shear, d.normal - d.shear, sum.data());
  }
  return unpack_affine(sum, volume_);
}

Matrix6d BondOperator::affine_stiffness_of(const std::vector<std::uint32_t>& spheres) const {
  // Every half-bond of a listed sphere at half weight: the term is even in n, so both halves of
  // a bond give it alike.
  std::vector<double> sum = deterministic_sum(spheres.size(), 21, [&](std::size_t i, double* acc) {
    const std::uint32_t s = spheres[i];
    for (std::uint32_t k = layout_.first[s]; k < layout_.first[s + 1]; ++k) {
      const detail::HalfBond& h = layout_.half[k];
      add_affine_term(h.n, h.lever_own + h.lever_other, 0.5 * h.shear, 0.5 * h.normal_excess,
                      acc);
    }
  });
  std::vector<char> listed(sphere_count(), 0);
  for (std::uint32_t s : spheres) listed[s] = 1;
  for (const BondData& d : self_bonds_) {
    if (!listed[d.i]) continue;
    const double n[3] = {d.n.x(), d.n.y(), d.n.z()};
    add_affine_term(n, d.l.norm(), d.shear, d.normal - d.shear, sum.data());
  }
  return unpack_affine(sum, volume_);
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
