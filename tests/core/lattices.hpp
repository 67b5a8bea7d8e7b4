// Regular and perturbed lattice packings for closed-form and invariance tests.
#pragma once
#include <random>
#include <vector>

#include "core/packing/packing.hpp"

namespace dem::testing {

/// `cells`^3 cubic unit cells of edge a, with the given basis (fractions of a) in each.
inline Packing lattice(double a, int cells, const std::vector<Eigen::Vector3d>& basis,
                       double radius) {
  Packing p;
  p.cell = Cell::cube(a * cells);
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const Eigen::Vector3d& b : basis) {
          p.x.push_back(a * (Eigen::Vector3d(i, j, k) + b));
          p.radius.push_back(radius);
        }
  return p;
}

inline Packing simple_cubic(double a, int cells) {
  return lattice(a, cells, {Eigen::Vector3d(0.5, 0.5, 0.5)}, 0.5 * a);
}

/// FCC with touching nearest neighbours: R = a / (2 sqrt 2).
inline Packing fcc(double a, int cells) {
  return lattice(a, cells,
                 {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0.5, 0),
                  Eigen::Vector3d(0.5, 0, 0.5), Eigen::Vector3d(0, 0.5, 0.5)},
                 a / (2.0 * std::sqrt(2.0)));
}

/// An FCC lattice with every centre moved by up to `jitter` * R and radii varied by up to
/// `spread`: a disordered but well-connected network for invariance tests.
inline Packing jittered_fcc(double a, int cells, double jitter, double spread, unsigned seed) {
  Packing p = fcc(a, cells);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t s = 0; s < p.x.size(); ++s) {
    const double r = p.radius[s];
    p.x[s] += jitter * r * Eigen::Vector3d(u(rng), u(rng), u(rng));
    p.radius[s] = r * (1.0 - spread * 0.5 * (1.0 + u(rng)));
  }
  return p;
}

}  // namespace dem::testing
