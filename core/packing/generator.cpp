// Packing generation: random centres at full density, FIRE overlap relaxation on a Verlet list.
// SPDX-License-Identifier: MIT
#include "core/packing/generator.hpp"

#include <Eigen/LU>  // Cell::volume() uses determinant()
#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <vector>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "core/error.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

// Uniform double in [0, 1) from the top 53 bits of one draw. std::uniform_real_distribution is
// implementation-defined; this mapping gives the same packing with every standard library.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// Shortest text that reads back as `value`, for messages ("0.661", not "0.66100000000000003").
std::string format_number(double value) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

void validate(const PackingSpec& spec) {
  if (spec.particles < 1 || spec.particles > std::numeric_limits<std::uint32_t>::max()) {
    throw InputError("packing spec: particles must be in [1, 4294967295], got " +
                     std::to_string(spec.particles));
  }
  if (!(spec.mean_radius > 0.0) || !std::isfinite(spec.mean_radius)) {
    throw InputError("packing spec: mean_radius must be a finite length > 0 m, got " +
                     format_number(spec.mean_radius));
  }
  if (!(spec.radius_ratio >= 1.0 && spec.radius_ratio <= 10.0)) {
    throw InputError("packing spec: radius_ratio must be in [1, 10], got " +
                     format_number(spec.radius_ratio));
  }
  if (!(spec.packing_fraction > 0.0 && spec.packing_fraction <= kMaxPackingFraction)) {
    throw InputError("packing spec: packing_fraction must be in (0, 0.66], got " +
                     format_number(spec.packing_fraction));
  }
}

// x - a floor(x / a), forced into [0, a): rounding can otherwise give exactly a.
double wrap_coordinate(double x, double edge) {
  double w = x - edge * std::floor(x / edge);
  if (w >= edge) w -= edge;
  if (w < 0.0) w = 0.0;
  return w;
}

// Spreads the low 21 bits of v so that bit k lands at bit 3k.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x1f00000000ffffULL;
  v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

// Reorders spheres by the Morton code of the bin (about one mean diameter wide) holding them, ties
// by previous index, so that spheres near in space are near in memory.
void sort_spatially(double edge, double bin_width, std::vector<Eigen::Vector3d>& x,
                    std::vector<double>& radius) {
  const std::size_t n = x.size();
  const int bins =
      static_cast<int>(std::clamp(std::floor(edge / bin_width), 1.0, static_cast<double>(1 << 21)));
  std::vector<std::uint64_t> code(n);
  for (std::size_t p = 0; p < n; ++p) {
    std::uint64_t c = 0;
    for (int d = 0; d < 3; ++d) {
      const int b = std::clamp(static_cast<int>(x[p][d] / edge * bins), 0, bins - 1);
      c |= spread_bits(static_cast<std::uint64_t>(b)) << (2 - d);
    }
    code[p] = c;
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return code[a] != code[b] ? code[a] < code[b] : a < b;
  });
  std::vector<Eigen::Vector3d> x_sorted(n);
  std::vector<double> r_sorted(n);
  for (std::size_t p = 0; p < n; ++p) {
    x_sorted[p] = x[order[p]];
    r_sorted[p] = radius[order[p]];
  }
  x.swap(x_sorted);
  radius.swap(r_sorted);
}

// Partial sums of one block of spheres; blocks have a fixed size and are combined in block order,
// so the totals do not depend on the thread count.
struct BlockStats {
  double v_dot_f = 0.0, v_dot_v = 0.0, f_dot_f = 0.0;
  double v_max2 = 0.0, f_max2 = 0.0;  // largest |v_i|^2, |f_i|^2
  double max_overlap = 0.0;           // largest overlap of the relaxed radii [m]
  double energy = 0.0;                // 1/2 sum over the block's pairs of overlap^2, halved [m^2]
  double max_displacement2 = 0.0;     // largest |x_i - x_ref_i|^2 [m^2] (update pass)
};

constexpr std::size_t kBlock = 512;
constexpr long kJamWindow = 1000;  // iterations between two jamming tests

// Centre and radius of one sphere, packed so that a neighbour costs one cache line [m].
struct alignas(32) Ball {
  double x, y, z, r;
};

// One Verlet list entry: neighbour j at the image whose shift is offsets_[code].
struct Entry {
  std::uint32_t j;
  std::uint32_t code;
};

// A touching list entry of the sphere in hand, between the steps of the force pass [m, m^2, -].
struct Touch {
  double lx, ly, lz, l2, contact, overlap, w;
  std::uint32_t j;
};

// FIRE minimiser (Bitzek et al. 2006, with the FIRE 2.0 half step back of Guenole et al. 2020) of
// the harmonic overlap energy E = 1/2 sum_pairs max(0, r_i + r_j - |l|)^2, unit stiffness and
// unit masses. Lengths are metres; "time" and "force" belong to this fictitious dynamics (force =
// overlap [m]), so the time step needs no scaling with the sphere size.
class OverlapRelaxer {
 public:
  OverlapRelaxer(double edge, const std::vector<Eigen::Vector3d>& x,
                 const std::vector<double>& radius, double mean_radius)
      : edge_(edge), cell_(Cell::cube(edge)), mean_radius_(mean_radius) {
    const std::size_t n = x.size();
    ball_.resize(n);
    for (std::size_t p = 0; p < n; ++p) ball_[p] = {x[p][0], x[p][1], x[p][2], radius[p]};
    v_.assign(n, Eigen::Vector3d::Zero());
    f_.assign(n, Eigen::Vector3d::Zero());
    blocks_ = (n + kBlock - 1) / kBlock;
    stats_.resize(blocks_);
    block_entries_.resize(blocks_);
    block_count_.resize(blocks_);
    // Few rebuilds with little list overhead; a rebuild costs about three force passes.
    skin_ = 0.3 * mean_radius;
  }

  // Runs FIRE until the largest overlap is below `tolerance` [m] and returns true, or returns false
  // with a description in failure() if the relaxation jams or does not converge.
  bool run(double tolerance, const ProgressFn& progress) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    auto last_report = start;
    const std::size_t n = ball_.size();

    // FIRE parameters tuned on 5k and 20k packings (fewest iterations, about 380 at the defaults).
    // dt_max sits below the stability limit 2 / sqrt(lambda_max) of k = m = 1 with a dozen
    // contacts: 0.6 and more falls into cycles of overshoot and restart that cost 4x the
    // iterations; a larger alpha_start damps the early, violent phase.
    const double dt_start = 0.1, dt_max = 0.5, dt_min = 0.002;
    const double dt_grow = 1.1, dt_shrink = 0.5, alpha_start = 0.2, alpha_shrink = 0.99;
    const long delay = 5;
    // Largest step of any sphere [m]: tames the first steps, when centres may nearly coincide.
    const double max_move = 0.2 * mean_radius_;
    const long max_iterations = 200000;

    rebuild();
    double dt = dt_start, dt_used = 0.0, alpha = alpha_start;
    long last_negative = 0;
    double window_energy = 0.0;  // energy at the start of the current jamming-test window [m^2]
    for (long iteration = 0;; ++iteration) {
      const BlockStats s = force_pass();
      if (!std::isfinite(s.f_dot_f) || !std::isfinite(s.v_dot_v)) {
        throw NumericalError("generate_packing: overlap relaxation produced a non-finite force");
      }
      iterations_ = iteration;
      max_overlap_ = s.max_overlap;
      if (s.max_overlap < tolerance) return true;
      const double f_rms = std::sqrt(s.f_dot_f / static_cast<double>(n));
      // Jammed: forces balance while overlaps remain, or the energy has almost stopped falling
      // (< 5 % per 1000 iterations; converging runs, even near jamming, lose > 15 %).
      bool is_jammed = f_rms < 1e-6 * tolerance;
      if (iteration % kJamWindow == 0) {
        is_jammed = is_jammed || (iteration >= 2 * kJamWindow && s.energy > 0.95 * window_energy);
        window_energy = s.energy;
      }
      if (is_jammed || iteration >= max_iterations) {
        std::ostringstream msg;
        msg << (is_jammed ? "jammed" : "did not converge") << " after " << iteration
            << " iterations with max overlap " << s.max_overlap / mean_radius_ << " mean radii";
        failure_ = msg.str();
        return false;
      }

      // FIRE: while going downhill, turn v towards f and speed up; otherwise stop and restart.
      double mix_v = 1.0, mix_f = 0.0, back = 0.0;
      if (s.v_dot_f > 0.0) {
        mix_v = 1.0 - alpha;
        mix_f = s.f_dot_f > 0.0 ? alpha * std::sqrt(s.v_dot_v / s.f_dot_f) : 0.0;
        if (iteration - last_negative > delay) {
          dt = std::min(dt * dt_grow, dt_max);
          alpha *= alpha_shrink;
        }
      } else {
        last_negative = iteration;
        dt = std::max(dt * dt_shrink, dt_min);
        alpha = alpha_start;
        back = 0.5 * dt_used;  // undo half of the step that went uphill
        mix_v = 0.0;
      }
      // The new speed of any sphere is at most mix_v v_max + (mix_f + dt) f_max.
      const double speed_bound = mix_v * std::sqrt(s.v_max2) + (mix_f + dt) * std::sqrt(s.f_max2);
      dt_used = dt;
      if (dt * speed_bound > max_move) dt_used = max_move / speed_bound;
      const double moved2 = update_pass(mix_v, mix_f, back, dt_used);
      if (moved2 > 0.25 * skin_ * skin_) rebuild();

      const auto now = Clock::now();
      if (progress && now - last_report > std::chrono::seconds(1)) {
        last_report = now;
        std::ostringstream line;
        line << n << " spheres, iteration " << iteration << ", max overlap "
             << s.max_overlap / mean_radius_ << " mean radii, " << rebuilds_ << " list rebuilds, "
             << std::chrono::duration<double>(now - start).count() << " s";
        progress(line.str());
      }
    }
  }

  // Centres after run(), wrapped as of the last list build [m].
  std::vector<Eigen::Vector3d> positions() const {
    std::vector<Eigen::Vector3d> x(ball_.size());
    for (std::size_t p = 0; p < ball_.size(); ++p) x[p] = {ball_[p].x, ball_[p].y, ball_[p].z};
    return x;
  }
  long iterations() const { return iterations_; }
  const std::string& failure() const { return failure_; }
  long rebuilds() const { return rebuilds_; }
  double max_overlap() const { return max_overlap_; }

 private:
  // Verlet list of all pairs within skin_, both directions, in CSR form, from wrapped positions.
  // Cells at least three bins wide use a dedicated binned search, about six times faster than
  // find_neighbour_pairs, whose rebuilds would otherwise cost more than all force passes together.
  void rebuild() {
    double r_max = 0.0;
    for (Ball& b : ball_) {
      b.x = wrap_coordinate(b.x, edge_);
      b.y = wrap_coordinate(b.y, edge_);
      b.z = wrap_coordinate(b.z, edge_);
      r_max = std::max(r_max, b.r);
    }
    x_ref_ = ball_;
    const double bins = std::floor(edge_ / (2.0 * r_max + skin_));
    if (bins >= 3.0) {
      // At most about 2 N bins: a dilute packing must not allocate a huge, empty grid.
      const double most = std::max(3.0, std::floor(std::cbrt(2.0 * ball_.size())));
      rebuild_binned(static_cast<int>(std::min({bins, most, 1024.0})), r_max);
    } else {
      rebuild_from_pairs();
    }
    longest_list_ = 0;
    for (std::size_t i = 0; i < ball_.size(); ++i) {
      longest_list_ = std::max(longest_list_, start_[i + 1] - start_[i]);
    }
    ++rebuilds_;
  }

  // offsets_[code] = edge * (a, b, c) for the images a, b, c in [-reach, reach] [m].
  void set_offsets(int reach) {
    const int side = 2 * reach + 1;
    offsets_.resize(static_cast<std::size_t>(side) * side * side);
    for (int a = 0; a < side; ++a)
      for (int b = 0; b < side; ++b)
        for (int c = 0; c < side; ++c) {
          offsets_[(a * side + b) * side + c] = {edge_ * (a - reach), edge_ * (b - reach),
                                                 edge_ * (c - reach), 0.0};
        }
  }

  // Small cells, where a sphere may meet several images of another: via find_neighbour_pairs.
  void rebuild_from_pairs() {
    const std::size_t n = ball_.size();
    std::vector<Eigen::Vector3d> x(n);
    std::vector<double> radius(n);
    for (std::size_t p = 0; p < n; ++p) {
      x[p] = {ball_[p].x, ball_[p].y, ball_[p].z};
      radius[p] = ball_[p].r;
    }
    const std::vector<NeighbourPair> pairs = find_neighbour_pairs(cell_, x, radius, skin_);
    int reach = 0;
    for (const auto& p : pairs) reach = std::max(reach, p.image.cwiseAbs().maxCoeff());
    set_offsets(reach);
    const int side = 2 * reach + 1;
    auto code = [&](const Eigen::Vector3i& m) {
      return static_cast<std::uint32_t>(((m[0] + reach) * side + (m[1] + reach)) * side +
                                        (m[2] + reach));
    };
    start_.assign(n + 1, 0);
    for (const auto& p : pairs) {
      ++start_[p.i + 1];
      ++start_[p.j + 1];
    }
    for (std::size_t i = 0; i < n; ++i) start_[i + 1] += start_[i];
    entries_.resize(start_[n]);
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (const auto& p : pairs) {
      entries_[fill[p.i]++] = {p.j, code(p.image)};
      entries_[fill[p.j]++] = {p.i, code(-p.image)};
    }
  }

  // Cells of >= 3 bins per axis, each bin at least the search range wide: only the nearest image
  // of a sphere can be in range, and it lies in one of the 27 bins around. Each sphere's list is
  // filled in a fixed bin and member order and blocks are joined in block order, so the list does
  // not depend on the thread count. Bins that lie wholly beyond the reach of sphere i (every
  // point farther than r_i + skin + r_max, with a margin of 1e-9 of it for rounding) hold no
  // entry of its list and are not scanned; the list and its order stay the same.
  void rebuild_binned(int bins, double r_max) {
    const std::size_t n = ball_.size();
    set_offsets(1);
    const double per_length = bins / edge_;
    const double width = edge_ / bins;  // of a bin [m]
    const std::size_t total_bins = static_cast<std::size_t>(bins) * bins * bins;
    auto bin_index = [&](int a, int b, int c) {
      return (static_cast<std::size_t>(a) * bins + b) * bins + c;
    };
    bin_of_.resize(n);
    bin_start_.assign(total_bins + 1, 0);
    for (std::size_t p = 0; p < n; ++p) {
      const Ball& b = ball_[p];
      const std::array<int, 3> at{std::min(static_cast<int>(b.x * per_length), bins - 1),
                                  std::min(static_cast<int>(b.y * per_length), bins - 1),
                                  std::min(static_cast<int>(b.z * per_length), bins - 1)};
      bin_of_[p] = at;
      ++bin_start_[bin_index(at[0], at[1], at[2]) + 1];
    }
    std::uint32_t fullest = 0;
    for (std::size_t b = 0; b < total_bins; ++b) {
      fullest = std::max(fullest, bin_start_[b + 1]);
      bin_start_[b + 1] += bin_start_[b];
    }
    members_.resize(n);
    for (auto& column : binned_) column.resize(n);
    {
      std::vector<std::uint32_t> fill(bin_start_.begin(), bin_start_.end() - 1);
      for (std::size_t p = 0; p < n; ++p) {
        const auto& at = bin_of_[p];
        const std::uint32_t m = fill[bin_index(at[0], at[1], at[2])]++;
        members_[m] = static_cast<std::uint32_t>(p);
        binned_[0][m] = ball_[p].x;
        binned_[1][m] = ball_[p].y;
        binned_[2][m] = ball_[p].z;
        binned_[3][m] = ball_[p].r;
      }
    }

    start_.assign(n + 1, 0);
    const std::size_t most_per_sphere = 27 * static_cast<std::size_t>(fullest);
    const double skin = skin_;
#pragma omp parallel for schedule(dynamic, 1) if (blocks_ > 1)
    for (std::size_t blk = 0; blk < blocks_; ++blk) {
      std::vector<Entry>& out = block_entries_[blk];
      std::size_t count = 0;
      const std::size_t end = std::min(n, (blk + 1) * kBlock);
      for (std::size_t i = blk * kBlock; i < end; ++i) {
        if (out.size() < count + most_per_sphere) out.resize(2 * (count + most_per_sphere));
        const std::size_t before = count;
        const Ball bi = ball_[i];
        const double reach_i = bi.r + skin;
        const std::uint32_t self = static_cast<std::uint32_t>(i);
        const double* bx = binned_[0].data();
        const double* by = binned_[1].data();
        const double* bz = binned_[2].data();
        const double* br = binned_[3].data();
        // Members m in [from, to) against sphere i shifted by -offset; branch-free append. The
        // SSE2 lanes do the scalar tail's operations in its order, so they decide alike.
        auto scan = [&](std::uint32_t from, std::uint32_t to, const Ball& shift,
                        std::uint32_t code) {
          const double sx = shift.x - bi.x, sy = shift.y - bi.y, sz = shift.z - bi.z;
          const bool is_home = code == 13;  // the unshifted image, where j == i is excluded
          std::uint32_t m = from;
#ifdef __SSE2__
          const __m128d vsx = _mm_set1_pd(sx), vsy = _mm_set1_pd(sy), vsz = _mm_set1_pd(sz);
          const __m128d vreach = _mm_set1_pd(reach_i);
          for (; m + 2 <= to; m += 2) {
            const __m128d dx = _mm_add_pd(_mm_loadu_pd(bx + m), vsx);
            const __m128d dy = _mm_add_pd(_mm_loadu_pd(by + m), vsy);
            const __m128d dz = _mm_add_pd(_mm_loadu_pd(bz + m), vsz);
            const __m128d cut = _mm_add_pd(vreach, _mm_loadu_pd(br + m));
            const __m128d d2 =
                _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
            const int in = _mm_movemask_pd(_mm_cmple_pd(d2, _mm_mul_pd(cut, cut)));
            const std::uint32_t j0 = members_[m], j1 = members_[m + 1];
            out[count] = {j0, code};
            count += static_cast<std::size_t>((in & 1) & (j0 != self || !is_home));
            out[count] = {j1, code};
            count += static_cast<std::size_t>(((in >> 1) & 1) & (j1 != self || !is_home));
          }
#endif
          for (; m < to; ++m) {
            const double dx = bx[m] + sx, dy = by[m] + sy, dz = bz[m] + sz, cut = reach_i + br[m];
            const std::uint32_t j = members_[m];
            out[count] = {j, code};
            count += static_cast<std::size_t>((dx * dx + dy * dy + dz * dz <= cut * cut) &
                                              (j != self || !is_home));
          }
        };
        const auto& at = bin_of_[i];
        // gap2[d][o + 1]: squared distance along axis d from centre i to the bins at offset o.
        std::array<std::array<double, 3>, 3> gap2;
        const std::array<double, 3> centre{bi.x, bi.y, bi.z};
        for (int d = 0; d < 3; ++d) {
          const double u = centre[d] * per_length - at[d];  // position in its bin, ~[0, 1]
          const double below = std::max(0.0, u) * width, above = std::max(0.0, 1.0 - u) * width;
          gap2[d] = {below * below, 0.0, above * above};
        }
        const double bound = (reach_i + r_max) * (1.0 + 1e-9), bound2 = bound * bound;
        for (int ox = -1; ox <= 1; ++ox) {
          int bx = at[0] + ox, ix = 0;
          if (bx < 0) bx += bins, ix = -1;
          if (bx >= bins) bx -= bins, ix = 1;
          for (int oy = -1; oy <= 1; ++oy) {
            const double xy2 = gap2[0][ox + 1] + gap2[1][oy + 1];
            if (xy2 > bound2) continue;
            int by = at[1] + oy, iy = 0;
            if (by < 0) by += bins, iy = -1;
            if (by >= bins) by -= bins, iy = 1;
            const std::uint32_t row = static_cast<std::uint32_t>((ix + 1) * 9 + (iy + 1) * 3 + 1);
            const int z_from = xy2 + gap2[2][0] > bound2 ? 0 : -1;
            const int z_to = xy2 + gap2[2][2] > bound2 ? 0 : 1;
            if (at[2] >= 1 && at[2] <= bins - 2) {  // adjacent bins, one run in memory
              scan(bin_start_[bin_index(bx, by, at[2] + z_from)],
                   bin_start_[bin_index(bx, by, at[2] + z_to + 1)], offsets_[row], row);
            } else {
              for (int oz = z_from; oz <= z_to; ++oz) {
                int bz = at[2] + oz, iz = 0;
                if (bz < 0) bz += bins, iz = -1;
                if (bz >= bins) bz -= bins, iz = 1;
                const std::size_t bin = bin_index(bx, by, bz);
                scan(bin_start_[bin], bin_start_[bin + 1], offsets_[row + iz], row + iz);
              }
            }
          }
        }
        start_[i + 1] = count - before;
      }
      block_count_[blk] = count;
    }
    for (std::size_t i = 0; i < n; ++i) start_[i + 1] += start_[i];
    entries_.resize(start_[n]);
#pragma omp parallel for schedule(dynamic, 1) if (blocks_ > 1)
    for (std::size_t blk = 0; blk < blocks_; ++blk) {
      std::copy(block_entries_[blk].begin(), block_entries_[blk].begin() + block_count_[blk],
                entries_.begin() + start_[blk * kBlock]);
    }
  }

  // f_i = sum_j max(0, r_i + r_j - |l_ij|) (-l_ij / |l_ij|), l_ij = x_j + h n - x_i, gathered per
  // sphere in list order; plus the block sums FIRE needs. Three steps per sphere, each doing the
  // same IEEE operations on the same operands as a plain loop over the list: (1) branch-free
  // compaction of the touching entries, whose branch would be mispredicted about half the time;
  // (2) sqrt and division two at a time (SSE2 lanes round exactly as scalar ones); (3) the sums in
  // list order. The result is bitwise that of the plain loop.
  BlockStats force_pass() {
    const std::size_t n = ball_.size();
#pragma omp parallel if (blocks_ > 1)
    {
      std::vector<Touch> touch(longest_list_ + 1);  // one spare slot for the unconditional store
#pragma omp for schedule(dynamic, 1)
      for (std::size_t b = 0; b < blocks_; ++b) {
        BlockStats s;
        const std::size_t end = std::min(n, (b + 1) * kBlock);
        for (std::size_t i = b * kBlock; i < end; ++i) {
          const Ball bi = ball_[i];
          std::size_t m = 0;
          for (std::size_t k = start_[i]; k < start_[i + 1]; ++k) {
            const Entry e = entries_[k];
            const Ball& bj = ball_[e.j];
            const Ball& o = offsets_[e.code];
            Touch& t = touch[m];
            t.lx = bj.x + o.x - bi.x;
            t.ly = bj.y + o.y - bi.y;
            t.lz = bj.z + o.z - bi.z;
            t.contact = bi.r + bj.r;
            t.l2 = t.lx * t.lx + t.ly * t.ly + t.lz * t.lz;
            t.j = e.j;
            m += static_cast<std::size_t>(t.l2 < t.contact * t.contact);
          }
          std::size_t q = 0;
#ifdef __SSE2__
          for (; q + 2 <= m; q += 2) {
            const __m128d l2 = _mm_set_pd(touch[q + 1].l2, touch[q].l2);
            const __m128d contact = _mm_set_pd(touch[q + 1].contact, touch[q].contact);
            const __m128d length = _mm_sqrt_pd(l2);
            const __m128d overlap = _mm_sub_pd(contact, length);
            const __m128d w = _mm_div_pd(overlap, length);  // inf/NaN at l2 = 0: unused below
            _mm_storel_pd(&touch[q].overlap, overlap);
            _mm_storeh_pd(&touch[q + 1].overlap, overlap);
            _mm_storel_pd(&touch[q].w, w);
            _mm_storeh_pd(&touch[q + 1].w, w);
          }
#endif
          for (; q < m; ++q) {
            const double length = std::sqrt(touch[q].l2);
            touch[q].overlap = touch[q].contact - length;
            touch[q].w = touch[q].overlap / length;
          }
          double fx = 0.0, fy = 0.0, fz = 0.0, worst = 0.0, energy = 0.0;
          for (q = 0; q < m; ++q) {
            const Touch& t = touch[q];
            if (t.l2 == 0.0) {  // coincident centres (never in practice): push apart along x
              fx += (i < t.j) ? -t.contact : t.contact;
              worst = std::max(worst, t.contact);
              continue;
            }
            fx -= t.w * t.lx;
            fy -= t.w * t.ly;
            fz -= t.w * t.lz;
            worst = std::max(worst, t.overlap);
            energy += t.overlap * t.overlap;
          }
          f_[i] = {fx, fy, fz};
          const Eigen::Vector3d& vi = v_[i];
          const double f2 = fx * fx + fy * fy + fz * fz, v2 = vi.squaredNorm();
          s.v_dot_f += vi[0] * fx + vi[1] * fy + vi[2] * fz;
          s.v_dot_v += v2;
          s.f_dot_f += f2;
          s.v_max2 = std::max(s.v_max2, v2);
          s.f_max2 = std::max(s.f_max2, f2);
          s.max_overlap = std::max(s.max_overlap, worst);
          s.energy += 0.25 * energy;  // each pair appears twice in the full list
        }
        stats_[b] = s;
      }
    }
    BlockStats total;
    for (const BlockStats& s : stats_) {
      total.v_dot_f += s.v_dot_f;
      total.v_dot_v += s.v_dot_v;
      total.f_dot_f += s.f_dot_f;
      total.v_max2 = std::max(total.v_max2, s.v_max2);
      total.f_max2 = std::max(total.f_max2, s.f_max2);
      total.max_overlap = std::max(total.max_overlap, s.max_overlap);
      total.energy += s.energy;
    }
    return total;
  }

  // x -= back v; v <- mix_v v + mix_f f; v += dt f; x += dt v (semi-implicit Euler). Returns the
  // largest squared displacement since the last list build [m^2].
  double update_pass(double mix_v, double mix_f, double back, double dt) {
    const std::size_t n = ball_.size();
#pragma omp parallel for schedule(dynamic, 1) if (blocks_ > 1)
    for (std::size_t b = 0; b < blocks_; ++b) {
      double moved2 = 0.0;
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        Eigen::Vector3d& vi = v_[i];
        const Eigen::Vector3d& fi = f_[i];
        Ball& xi = ball_[i];
        const Eigen::Vector3d v_new = mix_v * vi + mix_f * fi + dt * fi;
        xi.x += dt * v_new[0] - back * vi[0];
        xi.y += dt * v_new[1] - back * vi[1];
        xi.z += dt * v_new[2] - back * vi[2];
        vi = v_new;
        const Ball& r = x_ref_[i];
        const double dx = xi.x - r.x, dy = xi.y - r.y, dz = xi.z - r.z;
        moved2 = std::max(moved2, dx * dx + dy * dy + dz * dz);
      }
      stats_[b].max_displacement2 = moved2;
    }
    double moved2 = 0.0;
    for (const BlockStats& s : stats_) moved2 = std::max(moved2, s.max_displacement2);
    return moved2;
  }

  double edge_;
  Cell cell_;
  double mean_radius_;
  double skin_ = 0.0;        // Verlet skin [m]
  std::vector<Ball> ball_;   // centres and relaxed radii [m]
  std::vector<Ball> x_ref_;  // centres at the last list build [m]
  std::vector<Eigen::Vector3d> v_, f_;
  std::size_t blocks_ = 0;
  std::vector<BlockStats> stats_;
  // Verlet list: entries_[start_[i] .. start_[i+1]) are the neighbours of sphere i.
  std::vector<std::size_t> start_;
  std::vector<Entry> entries_;
  std::size_t longest_list_ = 0;  // most entries of one sphere, sizes the force pass's scratch
  std::vector<Ball> offsets_;     // image shifts h n [m], indexed by Entry::code
  // Binned search scratch, kept between rebuilds to avoid reallocation.
  std::vector<std::array<int, 3>> bin_of_;
  std::vector<std::uint32_t> bin_start_, members_;
  std::array<std::vector<double>, 4> binned_;  // x, y, z, r of ball_ in bin order [m]
  std::vector<std::vector<Entry>> block_entries_;
  std::vector<std::size_t> block_count_;
  long iterations_ = 0, rebuilds_ = 0;
  double max_overlap_ = 0.0;
  std::string failure_;
};

}  // namespace

Packing generate_packing(const PackingSpec& spec, const ProgressFn& progress) {
  validate(spec);
  const std::size_t n = spec.particles;
  const double r_min = 2.0 * spec.mean_radius / (1.0 + spec.radius_ratio);
  const double r_max = spec.radius_ratio * r_min;

  std::vector<double> radius(n);
  double solid = 0.0;  // [m^3]
  for (std::size_t k = 0; k < n; ++k) {
    const double q = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    radius[k] = r_min + q * (r_max - r_min);
    solid += 4.0 / 3.0 * kPi * radius[k] * radius[k] * radius[k];
  }
  const double edge = std::cbrt(solid / spec.packing_fraction);  // [m]

  // Relax radii inflated by the tolerance t until they overlap by less than 2 t: the true spheres
  // then do not overlap at all (up to rounding), well inside the stated bound t. Stopping at 2 t
  // rather than at t saves about a tenth of the iterations.
  const double tolerance = kPackingOverlapTolerance * spec.mean_radius;  // [m]
  const double bin_width = 2.0 * spec.mean_radius;
  // A small system may jam below the fraction at which a large one stays loose (its jamming point
  // scatters like N^-1/2; 20 spheres at 0.62 do): then it starts again from fresh random centres,
  // drawn further along the same random stream. From 1000 spheres on the scatter is a few 1e-3 and
  // a jam means the fraction is above the jamming point, where retrying is futile.
  const int attempts = n < 1000 ? 10 : 1;
  std::mt19937_64 rng(spec.seed);
  std::vector<Eigen::Vector3d> x(n);
  for (int attempt = 1;; ++attempt) {
    for (auto& p : x) {
      for (int d = 0; d < 3; ++d) p[d] = wrap_coordinate(edge * uniform01(rng), edge);
    }
    sort_spatially(edge, bin_width, x, radius);
    std::vector<double> inflated(radius);
    for (double& r : inflated) r += tolerance;
    OverlapRelaxer relaxer(edge, x, inflated, spec.mean_radius);
    if (relaxer.run(2 * tolerance, progress)) {
      x = relaxer.positions();
      if (progress) {
        std::ostringstream line;
        line << n << " spheres relaxed in " << relaxer.iterations() << " iterations and "
             << relaxer.rebuilds() << " list rebuilds, largest overlap "
             << (relaxer.max_overlap() - 2 * tolerance) / spec.mean_radius << " mean radii";
        progress(line.str());
      }
      break;
    }
    if (attempt >= attempts) {
      std::ostringstream msg;
      if (attempts > 1) {  // few spheres: their count, not the fraction, is the cause
        msg << "generate_packing: particles = " << n << " is too few for packing_fraction "
            << spec.packing_fraction << ": the overlap relaxation " << relaxer.failure()
            << " in each of " << attempts
            << " attempts (the jamming point of a cell of fewer than 1000 spheres scatters far "
               "below the large-N 0.64); use more particles or a lower packing_fraction";
      } else {
        msg << "generate_packing: the overlap relaxation " << relaxer.failure()
            << "; packing_fraction " << spec.packing_fraction
            << " is above the jamming point of a random quench for these " << n
            << " spheres (about 0.64 for radius_ratio 1.66 and large N): lower it";
      }
      throw NumericalError(msg.str());
    }
    if (progress) progress(relaxer.failure() + "; retrying from new random centres");
  }

  Packing packing;
  packing.cell = Cell::cube(edge);
  packing.spec = spec;
  packing.x = std::move(x);
  for (auto& p : packing.x) {
    for (int d = 0; d < 3; ++d) p[d] = wrap_coordinate(p[d], edge);
  }
  packing.radius = std::move(radius);
  sort_spatially(edge, bin_width, packing.x, packing.radius);
  return packing;
}

double packing_memory_estimate(std::size_t particles) {
  return kPackingBytesPerSphere * static_cast<double>(particles) + 64.0e6;
}

PackingStats packing_stats(const Packing& packing) {
  PackingStats stats;
  if (packing.radius.empty()) return stats;
  double solid = 0.0;
  for (double r : packing.radius) solid += 4.0 / 3.0 * kPi * r * r * r;
  stats.packing_fraction = solid / packing.cell.volume();
  stats.r_min = *std::min_element(packing.radius.begin(), packing.radius.end());
  stats.r_max = *std::max_element(packing.radius.begin(), packing.radius.end());
  const std::vector<NeighbourPair> pairs =
      find_neighbour_pairs(packing.cell, packing.x, packing.radius, 0.0);
  double sum = 0.0;
  std::size_t count = 0;
  for (const auto& p : pairs) {
    const double overlap = -p.surface_gap;
    if (overlap > 0.0) {
      stats.max_overlap = std::max(stats.max_overlap, overlap);
      sum += overlap;
      ++count;
    }
  }
  stats.mean_overlap = count > 0 ? sum / static_cast<double>(count) : 0.0;
  return stats;
}

}  // namespace dem
