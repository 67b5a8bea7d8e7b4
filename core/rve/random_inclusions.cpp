// Random sequential addition with a cell list over the kept centres and a bitmap of voxels that
// lie wholly inside one exclusion ball (any draw there is refused without a distance).
// SPDX-License-Identifier: MIT
#include "core/rve/random_inclusions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "core/rve/periodic_images.hpp"

namespace dem {
namespace {

// Bin index of a fractional coordinate u in [0, 1) among n bins.
int bin_of(double u, int n) { return std::min(n - 1, std::max(0, static_cast<int>(u * n))); }

// Cell list over the kept centres in fractional coordinates. A bin is at least `reach` wide
// (with a margin for rounding), so every centre with an image nearer than `reach` to a point lies
// in the point's bin or one of its 26 neighbours.
class CellList {
 public:
  CellList(const Cell& cell, double reach, std::size_t count) {
    // At most about 2 bins per centre: more bins only cost memory.
    const int cap = std::max(1, static_cast<int>(std::cbrt(2.0 * static_cast<double>(count))) + 1);
    for (int d = 0; d < 3; ++d) {
      const double width = cell.width(d);
      const double bins = std::floor(width / (reach * (1.0 + 1e-6) + 1e-12 * width));
      n_[d] = static_cast<int>(std::clamp(bins, 1.0, static_cast<double>(cap)));
    }
    bins_.resize(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]);
  }

  void insert(const Eigen::Vector3d& u, std::uint32_t id) {
    bins_[index(bin_of(u[0], n_[0]), bin_of(u[1], n_[1]), bin_of(u[2], n_[2]))].push_back(id);
  }

  // Calls f(id) for the centres near u until it returns true; returns whether one did.
  template <typename F>
  bool any_near(const Eigen::Vector3d& u, F f) const {
    int lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      const int b = bin_of(u[d], n_[d]);
      // With fewer than 3 bins the neighbours wrap onto each other: visit each bin once.
      lo[d] = n_[d] < 3 ? 0 : b - 1;
      hi[d] = n_[d] < 3 ? n_[d] - 1 : b + 1;
    }
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k)
          for (std::uint32_t id : bins_[index(wrap(i, 0), wrap(j, 1), wrap(k, 2))]) {
            if (f(id)) return true;
          }
    return false;
  }

 private:
  int wrap(int b, int d) const { return (b + n_[d]) % n_[d]; }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(i) * n_[1] + j) * n_[2] + k;
  }
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<std::uint32_t>> bins_;
};

// Voxels of an orthorhombic cell that lie wholly inside the exclusion ball of a kept centre. A
// voxel counts only if all 8 corners are nearer than (1 - 1e-6) min_distance to one image: then
// every point in it is refused by the exact test too (the ball is convex, and in a diagonal cell
// the 27 images around the nearest contain the nearest), so skipping the exact test there changes
// no decision.
class ExcludedVoxels {
 public:
  ExcludedVoxels(const Cell& cell, double min_distance) : min_distance_(min_distance) {
    const Eigen::Matrix3d& h = cell.h();
    is_used_ = (h - Eigen::Matrix3d(h.diagonal().asDiagonal())).isZero(0.0);
    if (!is_used_) return;
    constexpr double kMaxVoxels = 1 << 24;  // 16 MB of flags
    const double per_edge = std::cbrt(kMaxVoxels);
    for (int d = 0; d < 3; ++d) {
      edge_[d] = h(d, d);
      m_[d] = static_cast<int>(std::clamp(std::ceil(12.0 * edge_[d] / min_distance), 1.0, per_edge));
    }
    flags_.assign(static_cast<std::size_t>(m_[0]) * m_[1] * m_[2], 0);
  }

  bool is_excluded(const Eigen::Vector3d& u) const {
    return is_used_ && flags_[index(bin_of(u[0], m_[0]), bin_of(u[1], m_[1]), bin_of(u[2], m_[2]))];
  }

  // Marks the voxels wholly inside the ball of radius min_distance around the centre h u.
  void exclude_around(const Eigen::Vector3d& u) {
    if (!is_used_) return;
    // Relative and absolute margins above the rounding of x = h u and of the exact test.
    const double r =
        min_distance_ * (1.0 - 1e-6) - 1e-12 * std::max({edge_[0], edge_[1], edge_[2]});
    if (!(r > 0.0)) return;
    int lo[3], hi[3];
    double c[3], step[3];
    for (int d = 0; d < 3; ++d) {
      c[d] = u[d] * edge_[d];
      step[d] = edge_[d] / m_[d];
      lo[d] = static_cast<int>(std::floor((c[d] - r) / step[d]));
      hi[d] = static_cast<int>(std::floor((c[d] + r) / step[d]));
    }
    // Farthest-corner distance along one axis of the voxel [k step, (k+1) step] from c.
    const auto far = [&](int k, int d) {
      return std::max(std::abs(k * step[d] - c[d]), std::abs((k + 1) * step[d] - c[d]));
    };
    for (int i = lo[0]; i <= hi[0]; ++i) {
      const double fi = far(i, 0);
      if (fi >= r) continue;
      for (int j = lo[1]; j <= hi[1]; ++j) {
        const double fj = far(j, 1);
        if (fi * fi + fj * fj >= r * r) continue;
        for (int k = lo[2]; k <= hi[2]; ++k) {
          const double fk = far(k, 2);
          if (fi * fi + fj * fj + fk * fk >= r * r) continue;
          flags_[index(wrap(i, 0), wrap(j, 1), wrap(k, 2))] = 1;
        }
      }
    }
  }

 private:
  int wrap(int b, int d) const { return ((b % m_[d]) + m_[d]) % m_[d]; }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(i) * m_[1] + j) * m_[2] + k;
  }
  double min_distance_;
  bool is_used_ = false;
  double edge_[3] = {0, 0, 0};
  int m_[3] = {1, 1, 1};
  std::vector<unsigned char> flags_;
};

}  // namespace

double effective_fraction(double fraction, double min_gap) {
  const double grow = 1.0 + 0.5 * min_gap;
  return fraction * grow * grow * grow;
}

RsaResult random_sequential_addition(const Cell& cell, std::size_t count, double min_distance,
                                     std::uint64_t seed, std::size_t max_attempts,
                                     std::size_t max_misses_in_a_row,
                                     const std::function<void(const std::string&)>& progress) {
  RsaResult result;
  CellList near(cell, min_distance, count);
  ExcludedVoxels excluded(cell, min_distance);
  const Eigen::Matrix3d& h = cell.h();
  const bool is_diagonal = (h - Eigen::Matrix3d(h.diagonal().asDiagonal())).isZero(0.0);
  const double margin = 1e-9 * h.cwiseAbs().maxCoeff();  // far above the rounding of x and c
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  using clock = std::chrono::steady_clock;
  const clock::time_point start = clock::now();
  clock::time_point last_report = start;
  std::size_t last_placed = 0;  // attempts when the last centre was kept
  while (result.centre.size() < count && result.attempts < max_attempts &&
         result.attempts - last_placed < max_misses_in_a_row) {
    ++result.attempts;
    const Eigen::Vector3d u(unit(rng), unit(rng), unit(rng));
    const Eigen::Vector3d x = cell.h() * u;
    if (progress && (result.attempts & 0xFFFFF) == 0) {
      const clock::time_point now = clock::now();
      if (now - start > std::chrono::seconds(2) && now - last_report > std::chrono::seconds(2)) {
        last_report = now;
        std::ostringstream line;
        line << "random inclusions: " << result.centre.size() << " of " << count
             << " placed after " << result.attempts << " of at most " << max_attempts
             << " attempts";
        progress(line.str());
      }
    }
    if (excluded.is_excluded(u)) continue;
    const bool is_taken = near.any_near(u, [&](std::uint32_t id) {
      const Eigen::Vector3d& c = result.centre[id];
      if (is_diagonal) {
        // The image at `base` is then the nearest: clearly farther than min_distance, so are
        // the other 26, and the full test would find none (same arithmetic as its first check).
        const Eigen::Vector3d s = cell.fractional(x - c);
        const Eigen::Vector3d base = c + cell.h() * s.array().round().matrix();
        const double nearest = (base - x).norm();
        if (nearest < min_distance) return true;
        if (nearest >= min_distance + margin) return false;
      }
      return detail::any_image_nearer(cell, c, x, min_distance);
    });
    if (is_taken) continue;
    result.longest_miss_run = std::max(result.longest_miss_run, result.attempts - 1 - last_placed);
    last_placed = result.attempts;
    near.insert(u, static_cast<std::uint32_t>(result.centre.size()));
    excluded.exclude_around(u);
    result.centre.push_back(x);
  }
  if (result.centre.size() < count) {
    result.longest_miss_run = std::max(result.longest_miss_run, result.attempts - last_placed);
  }
  return result;
}

}  // namespace dem
