// How the bond operator arranges spheres, half-bonds and diagonal blocks for the solver kernels.
// SPDX-License-Identifier: MIT
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "core/statics/solver_buffer.hpp"

namespace dem {

namespace detail {

/// A bond seen from one of its ends (the "own" sphere), for per-sphere sweeps: the gradient at the
/// own sphere s of the bond energy due to the far end o alone is K_so q_o (see BondOperator).
/// Trivial (no member initialisers), so the operator's array of them is not zero-filled serially
/// before the parallel set-up writes every field.
struct HalfBond {
  std::uint32_t other;  ///< loaded-sphere index of the far end
  std::uint32_t bond;   ///< index in the input bond list (for output; kernels do not read it)
  double n[3];          ///< unit normal from the own sphere to the far end [-]
  double lever_own, lever_other;  ///< contact-point lever arms [m]
  double shear;                   ///< k_s A [N/m]
  double normal_excess;           ///< k_n A - k_s A [N/m]
  double bending;                 ///< k_n I [N m]
  double twisting_excess;         ///< k_s J - k_n I [N m]
};
static_assert(std::is_trivially_default_constructible<HalfBond>::value,
              "HalfBond arrays are filled in parallel, not zero-filled");

/// Symmetric 6x6 blocks are stored packed: the upper triangle row by row (21 entries) padded to
/// kBlockStride doubles, three cache lines (2/3 of the memory of a full block; the sweeps measured
/// as fast either way).
constexpr int kBlockStride = 24;
constexpr int packed_index(int i, int j) {
  return i <= j ? i * 6 - i * (i - 1) / 2 + (j - i) : packed_index(j, i);
}

/// The operator's internal arrangement, for the solver kernels. Loaded spheres are numbered in
/// sweep order: by tile colour, then tile, then original index. Tiles are the cells of a grid in
/// fractional coordinates, 1 or an even number per axis and at least one bond wide, so a bond
/// joins spheres of the same or of adjacent tiles, and two tiles of one colour (the parities of
/// the tile coordinates) are never adjacent: a Gauss-Seidel sweep may update the tiles of one
/// colour in parallel, and each sphere still sees the same neighbour values for any thread count.
struct OperatorLayout {
  std::size_t spheres = 0;
  /// Half-bonds of sphere s: [first[s], first[s+1]), sorted by far end; those with a far end
  /// before s come first, [first[s], upper[s]), then those after it, [upper[s], first[s+1]).
  /// Bonds from a sphere to its own image are not half-bonds: they act only in the block.
  Buffer<std::uint32_t> first, upper;
  Buffer<HalfBond> half;
  Buffer<double> block;  ///< diagonal block K_ss of sphere s, packed at [kBlockStride s]
  /// Spheres of tile t: [tile_first[t], tile_first[t+1]); tiles of colour c:
  /// [colour_first[c], colour_first[c+1]), c < 8.
  std::vector<std::uint32_t> tile_first;
  std::array<std::uint32_t, 9> colour_first{};
  std::array<int, 3> tiles_per_axis{{1, 1, 1}};
  std::vector<std::array<int, 3>> tile_coord;  ///< grid coordinates (x, y, z) of tile t
  std::size_t tile_count() const { return tile_first.size() - 1; }
};

}  // namespace detail

}  // namespace dem
