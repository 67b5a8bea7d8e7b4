// Sobol' points by the Antonov-Saleev Gray-code recursion.
// SPDX-License-Identifier: MIT
#include "surrogate/space_filling.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem::surrogate {
namespace {

constexpr int kBits = 31;

// One row of the Joe-Kuo table: degree s of the primitive polynomial, its coefficients a, and
// the initial direction numbers m_1..m_s.
struct Primitive {
  int degree;
  std::uint32_t coefficients;
  std::array<std::uint32_t, 3> m;
};

// Dimensions 2..5 of new-joe-kuo-6.21201.
constexpr std::array<Primitive, kSobolMaxDimension - 1> kTable{{
    {1, 0, {1, 0, 0}},
    {2, 1, {1, 3, 0}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
}};

// Direction numbers v_1..v_kBits of one dimension, scaled by 2^kBits.
std::vector<std::uint32_t> directions(std::size_t dimension) {
  std::vector<std::uint32_t> v(kBits + 1, 0);
  if (dimension == 0) {
    for (int k = 1; k <= kBits; ++k) v[k] = 1u << (kBits - k);
    return v;
  }
  const Primitive& p = kTable[dimension - 1];
  const int s = p.degree;
  for (int k = 1; k <= s && k <= kBits; ++k) v[k] = p.m[k - 1] << (kBits - k);
  for (int k = s + 1; k <= kBits; ++k) {
    v[k] = v[k - s] ^ (v[k - s] >> s);
    for (int j = 1; j < s; ++j) {
      if ((p.coefficients >> (s - 1 - j)) & 1u) v[k] ^= v[k - j];
    }
  }
  return v;
}

// 1-based index of the lowest zero bit of i.
int lowest_zero_bit(std::uint64_t i) {
  int c = 1;
  while (i & 1u) {
    i >>= 1;
    ++c;
  }
  return c;
}

}  // namespace

Eigen::MatrixXd sobol_points(std::size_t count, std::size_t dimension, std::size_t skip) {
  if (dimension == 0 || dimension > kSobolMaxDimension) {
    throw std::invalid_argument("sobol_points: dimension must be in [1, " +
                                std::to_string(kSobolMaxDimension) + "], got " +
                                std::to_string(dimension));
  }
  if (skip + count > (std::size_t{1} << kBits)) {
    throw std::invalid_argument("sobol_points: more than 2^31 points requested");
  }
  std::vector<std::vector<std::uint32_t>> v(dimension);
  for (std::size_t d = 0; d < dimension; ++d) v[d] = directions(d);
  std::vector<std::uint32_t> x(dimension, 0);
  Eigen::MatrixXd points(count, dimension);
  const double scale = 1.0 / static_cast<double>(std::uint64_t{1} << kBits);
  for (std::size_t i = 0; i < skip + count; ++i) {
    if (i >= skip) {
      for (std::size_t d = 0; d < dimension; ++d) points(i - skip, d) = x[d] * scale;
    }
    const int c = lowest_zero_bit(i);
    for (std::size_t d = 0; d < dimension; ++d) x[d] ^= v[d][c];
  }
  return points;
}

}  // namespace dem::surrogate
