// Deterministic sample sets and noise for the surrogate tests (no std distributions: portable).
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>

#include "surrogate/input_space.hpp"

namespace dem::surrogate::test {

/// splitmix64 stream: uniform doubles in [0, 1) and standard normals (Box-Muller).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}

  double uniform() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

/// n points uniform in the scaled box (so log inputs are log-uniform), one per row.
inline Eigen::MatrixXd uniform_samples(const InputSpace& space, int n, std::uint64_t seed) {
  Random random(seed);
  const auto d = static_cast<Eigen::Index>(space.size());
  Eigen::MatrixXd x(n, d);
  for (int s = 0; s < n; ++s) {
    Eigen::VectorXd z(d);
    for (Eigen::Index i = 0; i < d; ++i) z[i] = 2.0 * random.uniform() - 1.0;
    x.row(s) = space.from_scaled(z).transpose();
  }
  return x;
}

/// Row-wise image of `samples` under f (each row of the result has f's output size).
inline Eigen::MatrixXd evaluate_rows(
    const Eigen::MatrixXd& samples,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f) {
  Eigen::MatrixXd y;
  for (Eigen::Index s = 0; s < samples.rows(); ++s) {
    const Eigen::VectorXd v = f(samples.row(s).transpose());
    if (s == 0) y.resize(samples.rows(), v.size());
    y.row(s) = v.transpose();
  }
  return y;
}

}  // namespace dem::surrogate::test
