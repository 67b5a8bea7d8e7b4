// Periodic neighbour search on a grid of bins in fractional coordinates.
// SPDX-License-Identifier: MIT
#include "core/packing/neighbour_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace dem {
namespace {

int floor_div(int a, int b) { return (a >= 0) ? a / b : -((-a + b - 1) / b); }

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
  const double r_max = *std::max_element(radius.begin(), radius.end());
  const double range = std::max(2.0 * r_max + max_gap, 1e-300);

  std::array<Axis, 3> axis;
  for (int d = 0; d < 3; ++d) axis[d] = make_axis(cell.width(d), range);

  // Wrapped positions, their image shifts, and a counting sort into bins.
  std::vector<Eigen::Vector3d> wrapped(count);
  std::vector<Eigen::Vector3i> shift(count);
  std::vector<std::array<int, 3>> bin_of(count);
  const int total_bins = axis[0].bins * axis[1].bins * axis[2].bins;
  std::vector<int> bin_start(total_bins + 1, 0);
  auto flat = [&](const std::array<int, 3>& b) {
    return (b[0] * axis[1].bins + b[1]) * axis[2].bins + b[2];
  };
  for (std::size_t p = 0; p < count; ++p) {
    shift[p] = cell.image_of(x[p]);
    wrapped[p] = x[p] - cell.h() * shift[p].cast<double>();
    const Eigen::Vector3d s = cell.fractional(wrapped[p]);
    for (int d = 0; d < 3; ++d) {
      bin_of[p][d] = std::clamp(static_cast<int>(s[d] * axis[d].bins), 0, axis[d].bins - 1);
    }
    ++bin_start[flat(bin_of[p]) + 1];
  }
  for (int b = 0; b < total_bins; ++b) bin_start[b + 1] += bin_start[b];
  std::vector<std::uint32_t> members(count);
  {
    std::vector<int> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t p = 0; p < count; ++p) members[fill[flat(bin_of[p])]++] = p;
  }

  std::vector<std::vector<NeighbourPair>> found(count);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < count; ++i) {
    std::vector<NeighbourPair>& mine = found[i];
    for (int ox = -axis[0].reach; ox <= axis[0].reach; ++ox)
      for (int oy = -axis[1].reach; oy <= axis[1].reach; ++oy)
        for (int oz = -axis[2].reach; oz <= axis[2].reach; ++oz) {
          const std::array<int, 3> offset{ox, oy, oz};
          std::array<int, 3> b;
          Eigen::Vector3i image;
          for (int d = 0; d < 3; ++d) {
            const int raw = bin_of[i][d] + offset[d];
            image[d] = floor_div(raw, axis[d].bins);
            b[d] = raw - image[d] * axis[d].bins;
          }
          const int fb = flat(b);
          for (int m = bin_start[fb]; m < bin_start[fb + 1]; ++m) {
            const std::uint32_t j = members[m];
            if (j < i || (j == i && !image_is_positive(image))) continue;
            const Eigen::Vector3d l = cell.branch(wrapped[i], wrapped[j], image);
            const double gap = l.norm() - radius[i] - radius[j];
            if (gap <= max_gap) {
              mine.push_back({static_cast<std::uint32_t>(i), j, image - shift[j] + shift[i], gap});
            }
          }
        }
    std::sort(mine.begin(), mine.end(), [](const NeighbourPair& a, const NeighbourPair& b) {
      return std::tie(a.j, a.image[0], a.image[1], a.image[2]) <
             std::tie(b.j, b.image[0], b.image[1], b.image[2]);
    });
  }
  std::vector<NeighbourPair> pairs;
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  pairs.reserve(total);
  for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
  return pairs;
}

}  // namespace dem
