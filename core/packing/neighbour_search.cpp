// Periodic neighbour search on a sorted grid of bins in fractional coordinates: each pair of
// neighbouring bins is visited once (half shell), in parallel over blocks of bins.
// SPDX-License-Identifier: MIT
#include "core/packing/neighbour_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <tuple>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace dem {
namespace {

// Bins along one cell direction. With at least 3 bins a neighbour lies in the adjacent bins; in a
// cell narrower than that the direction has a single bin and the search walks over images.
struct Axis {
  int bins = 1;
  int reach = 1;  // offsets -reach..reach in bins
};

Axis make_axis(double width, double range) {
  Axis a;
  const int bins = static_cast<int>(std::floor(width / range));
  if (bins >= 3) {
    a.bins = std::min(bins, 1 << 10);
    a.reach = 1;
  } else {
    a.bins = 1;
    a.reach = static_cast<int>(std::ceil(range / width));
  }
  return a;
}

bool image_is_positive(const Eigen::Vector3i& n) {
  for (int d = 0; d < 3; ++d) {
    if (n[d] != 0) return n[d] > 0;
  }
  return false;
}

// A sphere in bin order: wrapped centre and radius [m], its index in the input, and the image
// shift it was wrapped by (wrapped = x - h*shift) when that fits in a byte per axis.
struct Binned {
  double x, y, z, r;
  std::uint32_t index;
  std::array<std::int8_t, 3> shift;
};

// Fresh memory is expensive (a page fault per 4 KiB on first touch), so the grid keeps only the
// binned spheres, the bin starts and, for centres far outside the cell, the image shifts.
bool fits_in_byte(const Eigen::Vector3i& n) { return n.cwiseAbs().maxCoeff() <= 127; }

// Bins per block of the parallel loop. Blocks are independent, and the pairs are put in their
// final order by key afterwards, so the result does not depend on the thread count.
constexpr int kBinsPerBlock = 256;
// Pairs per sphere reserved up front: a random packing of fraction 0.62 has ~5 within a gap of
// 0.4 mean radii and ~7 within 0.8 (half its coordination).
constexpr std::size_t kPairsPerSphere = 8;

// The grid, the wrapped spheres in bin order, and the image shifts h*n of every image in reach.
class Grid {
 public:
  Grid(const Cell& cell, const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius,
       double max_gap)
      : max_gap_(max_gap) {
    const std::size_t count = x.size();
    r_max_ = *std::max_element(radius.begin(), radius.end());
    const double range = std::max(2.0 * r_max_ + max_gap, 1e-300);
    for (int d = 0; d < 3; ++d) axis_[d] = make_axis(cell.width(d), range);
    total_bins_ = axis_[0].bins * axis_[1].bins * axis_[2].bins;

    // The bin of each sphere, then (in place) its place in bin order: a stable counting sort, so
    // the members of a bin are in input order.
    std::vector<int> place(count);
    bool is_far = false;  // some shift does not fit in a byte
    const std::ptrdiff_t spheres = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for schedule(static) reduction(|| : is_far) if (count > 8192)
    for (std::ptrdiff_t p = 0; p < spheres; ++p) {
      const Eigen::Vector3i shift = cell.image_of(x[p]);
      is_far = is_far || !fits_in_byte(shift);
      const Eigen::Vector3d s = cell.fractional(wrapped(cell, x[p], shift));
      std::array<int, 3> at;
      for (int d = 0; d < 3; ++d) {
        at[d] = std::clamp(static_cast<int>(s[d] * axis_[d].bins), 0, axis_[d].bins - 1);
      }
      place[p] = flat(at[0], at[1], at[2]);
    }
    bin_start_.assign(total_bins_ + 1, 0);
    for (std::size_t p = 0; p < count; ++p) ++bin_start_[place[p] + 1];
    for (int b = 0; b < total_bins_; ++b) bin_start_[b + 1] += bin_start_[b];
    {
      std::vector<int> fill(bin_start_.begin(), bin_start_.end() - 1);
      for (std::size_t p = 0; p < count; ++p) place[p] = fill[place[p]]++;
    }
    if (is_far) far_shift_.resize(count);
    binned_.resize(count);
    double extent = 0.0;  // largest wrapped coordinate [m]
#pragma omp parallel for schedule(static) reduction(max : extent) if (count > 8192)
    for (std::ptrdiff_t p = 0; p < spheres; ++p) {
      const Eigen::Vector3i shift = cell.image_of(x[p]);
      const Eigen::Vector3d w = wrapped(cell, x[p], shift);
      Binned& b = binned_[place[p]];
      b = {w[0], w[1], w[2], radius[p], static_cast<std::uint32_t>(p), {0, 0, 0}};
      if (is_far) {
        far_shift_[p] = shift;
      } else {
        for (int d = 0; d < 3; ++d) b.shift[d] = static_cast<std::int8_t>(shift[d]);
      }
      extent = std::max(extent, w.cwiseAbs().maxCoeff());
    }

    // h*n with the expression Cell::branch uses, so that gaps are bitwise cell.branch()'s.
    for (int d = 0; d < 3; ++d) side_[d] = 2 * axis_[d].reach + 1;
    image_shift_.resize(static_cast<std::size_t>(side_[0]) * side_[1] * side_[2]);
    for (int a = -axis_[0].reach; a <= axis_[0].reach; ++a)
      for (int b = -axis_[1].reach; b <= axis_[1].reach; ++b)
        for (int c = -axis_[2].reach; c <= axis_[2].reach; ++c) {
          const Eigen::Vector3i n(a, b, c);
          const Eigen::Vector3d o = cell.h() * n.cast<double>();
          image_shift_[image_code(n)] = o;
          extent = std::max(extent, o.cwiseAbs().maxCoeff());
        }
    // The pre-test works on l computed from the other end of the pair when that end has the
    // lower bin; the two differ by a few units in the last place of the extent. This margin is
    // far larger, so the pre-test never drops a pair the exact test keeps.
    margin_ = 1e-10 * (extent + range);
  }

  int total_bins() const { return total_bins_; }
  // Spheres in bins [from, to).
  std::size_t members(int from, int to) const {
    return static_cast<std::size_t>(bin_start_[to] - bin_start_[from]);
  }

  // Appends the pairs of bin `bin` with its own members and with the bins of the half shell.
  // Along axis 2 the bins of a row that lie side by side in memory at one image are one run.
  void pairs_of_bin(int bin, std::vector<NeighbourPair>& out) const {
    const int from = bin_start_[bin], to = bin_start_[bin + 1];
    if (from == to) return;
    const std::array<int, 3> at{bin / (axis_[2].bins * axis_[1].bins),
                                (bin / axis_[2].bins) % axis_[1].bins, bin % axis_[2].bins};
    Eigen::Vector3i image;
    std::array<int, 3> b;
    for (int ox = 0; ox <= axis_[0].reach; ++ox) {
      step(0, at[0], ox, b[0], image[0]);
      for (int oy = ox > 0 ? -axis_[1].reach : 0; oy <= axis_[1].reach; ++oy) {
        step(1, at[1], oy, b[1], image[1]);
        const int row = flat(b[0], b[1], 0);
        // The run starting at the own bin pairs each member only with those after it.
        bool is_own_run = ox == 0 && oy == 0;
        int oz = is_own_run ? 0 : -axis_[2].reach;
        while (oz <= axis_[2].reach) {
          int first_bin;
          step(2, at[2], oz, first_bin, image[2]);
          int last_bin = first_bin;
          for (++oz; oz <= axis_[2].reach; ++oz) {
            int next, next_image;
            step(2, at[2], oz, next, next_image);
            if (next != last_bin + 1 || next_image != image[2]) break;
            last_bin = next;
          }
          scan_run(from, to, bin_start_[row + first_bin], bin_start_[row + last_bin + 1],
                   is_own_run, image, out);
          is_own_run = false;
        }
      }
    }
  }

  // Image of sphere j relative to its position as given, as NeighbourPair::image wants it.
  Eigen::Vector3i output_image(const Binned& i, const Binned& j, const Eigen::Vector3i& n) const {
    return n - shift(j) + shift(i);
  }

 private:
  static Eigen::Vector3d wrapped(const Cell& cell, const Eigen::Vector3d& x,
                                 const Eigen::Vector3i& shift) {
    return x - cell.h() * shift.cast<double>();
  }
  Eigen::Vector3i shift(const Binned& b) const {
    return far_shift_.empty() ? Eigen::Vector3i(b.shift[0], b.shift[1], b.shift[2])
                              : far_shift_[b.index];
  }
  int flat(int a, int b, int c) const { return (a * axis_[1].bins + b) * axis_[2].bins + c; }
  int image_code(const Eigen::Vector3i& n) const {
    return ((n[0] + axis_[0].reach) * side_[1] + (n[1] + axis_[1].reach)) * side_[2] +
           (n[2] + axis_[2].reach);
  }

  // Bin coordinate and image of offset o from bin coordinate `at` along axis d: one bin walks
  // over images, and >= 3 bins reach one bin beyond either end.
  void step(int d, int at, int offset, int& bin, int& image) const {
    const int raw = at + offset, bins = axis_[d].bins;
    image = bins == 1 ? raw : (raw < 0 ? -1 : (raw >= bins ? 1 : 0));
    bin = raw - image * bins;
  }

  // The members [from, to) of a bin against the spheres [run_from, run_to) at image n; in the
  // run starting at the bin itself, each member against those after it.
  void scan_run(int from, int to, int run_from, int run_to, bool is_own_run,
                const Eigen::Vector3i& n, std::vector<NeighbourPair>& out) const {
    const Eigen::Vector3d& o = image_shift_[image_code(n)];
    for (int m = from; m < to; ++m) {
      const Binned& a = binned_[m];
      int k = is_own_run ? m + 1 : run_from;
#ifdef __SSE2__
      // Two spheres at a time; the lanes do the scalar loop's operations, so they decide alike.
      const __m128d ax = _mm_set1_pd(a.x), ay = _mm_set1_pd(a.y), az = _mm_set1_pd(a.z);
      const __m128d ox = _mm_set1_pd(o[0]), oy = _mm_set1_pd(o[1]), oz = _mm_set1_pd(o[2]);
      const __m128d ar = _mm_set1_pd(a.r), gap = _mm_set1_pd(max_gap_);
      const __m128d margin = _mm_set1_pd(margin_), zero = _mm_setzero_pd();
      for (; k + 2 <= run_to; k += 2) {
        const Binned &c0 = binned_[k], &c1 = binned_[k + 1];
        const __m128d lx = _mm_sub_pd(_mm_add_pd(_mm_set_pd(c1.x, c0.x), ox), ax);
        const __m128d ly = _mm_sub_pd(_mm_add_pd(_mm_set_pd(c1.y, c0.y), oy), ay);
        const __m128d lz = _mm_sub_pd(_mm_add_pd(_mm_set_pd(c1.z, c0.z), oz), az);
        // cut = a.r + c.r + max_gap + margin, summed left to right as below
        const __m128d cut =
            _mm_add_pd(_mm_add_pd(_mm_add_pd(ar, _mm_set_pd(c1.r, c0.r)), gap), margin);
        const __m128d l2 =
            _mm_add_pd(_mm_add_pd(_mm_mul_pd(lx, lx), _mm_mul_pd(ly, ly)), _mm_mul_pd(lz, lz));
        const int near = _mm_movemask_pd(
            _mm_and_pd(_mm_cmple_pd(l2, _mm_mul_pd(cut, cut)), _mm_cmpge_pd(cut, zero)));
        if (near & 1) add_pair(a, c0, n, out);
        if (near & 2) add_pair(a, c1, n, out);
      }
#endif
      for (; k < run_to; ++k) {
        const Binned& c = binned_[k];
        const double lx = (c.x + o[0]) - a.x, ly = (c.y + o[1]) - a.y, lz = (c.z + o[2]) - a.z;
        const double cut = a.r + c.r + max_gap_ + margin_;
        if (!(lx * lx + ly * ly + lz * lz <= cut * cut) || cut < 0.0) continue;
        add_pair(a, c, n, out);
      }
    }
  }

  // Sphere c at image n of sphere a passed the pre-test: the pair, oriented from the lower index
  // as find_neighbour_pairs promises, with its exact gap |l| - r_i - r_j, l = (x_j + h n) - x_i.
  void add_pair(const Binned& a, const Binned& c, const Eigen::Vector3i& n,
                std::vector<NeighbourPair>& out) const {
    const bool is_forward = a.index < c.index || (a.index == c.index && image_is_positive(n));
    const Binned& bi = is_forward ? a : c;
    const Binned& bj = is_forward ? c : a;
    const Eigen::Vector3i image = is_forward ? n : Eigen::Vector3i(-n);
    const Eigen::Vector3d& o = image_shift_[image_code(image)];
    const Eigen::Vector3d l((bj.x + o[0]) - bi.x, (bj.y + o[1]) - bi.y, (bj.z + o[2]) - bi.z);
    const double gap = l.norm() - bi.r - bj.r;
    if (gap <= max_gap_) {
      out.push_back({bi.index, bj.index, output_image(bi, bj, image), gap});
    }
  }

  double max_gap_, r_max_ = 0.0, margin_ = 0.0;
  std::array<Axis, 3> axis_;
  std::array<int, 3> side_{};
  int total_bins_ = 1;
  std::vector<Eigen::Vector3i> far_shift_;  // wrapped = x - h*shift, if a shift exceeds a byte
  std::vector<int> bin_start_;
  std::vector<Binned> binned_;
  std::vector<Eigen::Vector3d> image_shift_;
};

}  // namespace

std::vector<NeighbourPair> find_neighbour_pairs(const Cell& cell,
                                                const std::vector<Eigen::Vector3d>& x,
                                                const std::vector<double>& radius, double max_gap) {
  if (x.size() != radius.size()) {
    throw std::invalid_argument("find_neighbour_pairs: positions and radii differ in count");
  }
  if (!std::isfinite(max_gap)) {
    throw std::invalid_argument("find_neighbour_pairs: max_gap must be finite");
  }
  const std::size_t count = x.size();
  if (count == 0) return {};
  const Grid grid(cell, x, radius, max_gap);

  const int blocks = (grid.total_bins() + kBinsPerBlock - 1) / kBinsPerBlock;
  std::vector<std::vector<NeighbourPair>> found(blocks);
#pragma omp parallel for schedule(dynamic, 1) if (blocks > 1)
  for (int blk = 0; blk < blocks; ++blk) {
    const int end = std::min(grid.total_bins(), (blk + 1) * kBinsPerBlock);
    // Room for the pairs of a dense packing at a wide gap, so the list grows without copies.
    found[blk].reserve(kPairsPerSphere * grid.members(blk * kBinsPerBlock, end));
    for (int bin = blk * kBinsPerBlock; bin < end; ++bin) grid.pairs_of_bin(bin, found[blk]);
  }

  // Order by (i, j, image): a counting sort by i, then a small sort within each i. The sort
  // advances start[i] to the end of i's pairs, so i's pairs then begin at start[i - 1].
  std::vector<std::size_t> start(count + 1, 0);
  for (const auto& f : found)
    for (const NeighbourPair& p : f) ++start[p.i + 1];
  for (std::size_t i = 0; i < count; ++i) start[i + 1] += start[i];
  std::vector<NeighbourPair> pairs(start[count]);
  for (auto& f : found) {
    for (const NeighbourPair& p : f) pairs[start[p.i]++] = p;
    std::vector<NeighbourPair>().swap(f);
  }
  const auto order = [](const NeighbourPair& a, const NeighbourPair& b) {
    return std::tie(a.j, a.image[0], a.image[1], a.image[2]) <
           std::tie(b.j, b.image[0], b.image[1], b.image[2]);
  };
  const std::ptrdiff_t spheres = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for schedule(static) if (count > 8192)
  for (std::ptrdiff_t i = 0; i < spheres; ++i) {
    std::sort(pairs.begin() + (i > 0 ? start[i - 1] : 0), pairs.begin() + start[i], order);
  }
  return pairs;
}

}  // namespace dem
