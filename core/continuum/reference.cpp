// SPDX-License-Identifier: MIT
#include "core/continuum/reference.hpp"

#include <chrono>
#include <sstream>

#include "core/error.hpp"

namespace dem {

Matrix6d cubic_from_columns(const Matrix6d& columns) {
  const double c11 = columns(0, 0), c12 = 0.5 * (columns(1, 0) + columns(2, 0)),
               c44 = columns(3, 3);
  Matrix6d C = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) C(i, j) = i == j ? c11 : c12;
    C(i + 3, i + 3) = c44;
  }
  return C;
}

ContinuumEstimate continuum_stiffness(const Cell& cell, const Inclusions& inclusions,
                                      const Matrix6d& matrix, const Matrix6d& inclusion,
                                      const ContinuumOptions& options,
                                      const ContinuumProgress& progress) {
  const std::vector<int>& n = options.resolutions;
  if (n.empty()) throw InputError("resolutions: give at least one");
  for (std::size_t k = 0; k < n.size(); ++k) {
    if (n[k] < 2 || n[k] % 2 != 0 || (k > 0 && n[k] <= n[k - 1])) {
      std::ostringstream msg;
      msg << "resolutions must be ascending even numbers >= 2, got " << n[k];
      throw InputError(msg.str());
    }
  }
  FftOptions fft = options.fft;
  fft.columns = options.cubic ? std::vector<int>{0, 3} : std::vector<int>{0, 1, 2, 3, 4, 5};
  ContinuumEstimate out;
  for (int resolution : n) {
    const auto start = std::chrono::steady_clock::now();
    const VoxelMaterials voxels =
        voxelise_inclusions(cell, inclusions, matrix, inclusion, resolution);
    const FftHomogenization h = fft_homogenize(voxels, fft);
    ContinuumSolution s;
    s.resolution = resolution;
    s.C = options.cubic ? cubic_from_columns(h.C) : Matrix6d(0.5 * (h.C + h.C.transpose()));
    s.voxel_fraction = voxels.inclusion_fraction;
    s.composite_voxels = voxels.composite_voxels;
    for (int it : h.iterations) s.iterations += it;
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.scheme = h.scheme;
    out.solutions.push_back(s);
    if (progress) progress(s);
  }
  const ContinuumSolution& fine = out.solutions.back();
  out.C = fine.C;
  if (out.solutions.size() >= 2) {
    const ContinuumSolution& coarse = out.solutions[out.solutions.size() - 2];
    const double n1 = coarse.resolution, n2 = fine.resolution;
    out.C = (n2 * fine.C - n1 * coarse.C) / (n2 - n1);
    out.extrapolation_step = (cubic_means(out.C) - cubic_means(fine.C))
                                 .cwiseQuotient(cubic_means(fine.C))
                                 .cwiseAbs()
                                 .maxCoeff();
  }
  return out;
}

}  // namespace dem
