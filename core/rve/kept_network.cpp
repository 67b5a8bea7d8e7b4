// The static network of the last RVE solved, kept for the next.
// SPDX-License-Identifier: MIT
#include "core/rve/kept_network.hpp"

#include "core/statics/static_network.hpp"

namespace dem {

KeptRveNetwork::KeptRveNetwork() = default;
KeptRveNetwork::~KeptRveNetwork() = default;

bool KeptRveNetwork::fits(const Packing& packing, const std::vector<Bond>& bonds) const {
  if (!network_ || bonds.size() != network_->bonds().size()) return false;
  if (packing.cell.h() != packing_.cell.h() || packing.x != packing_.x ||
      packing.radius != packing_.radius) {
    return false;
  }
  const std::vector<Bond>& kept = network_->bonds();
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (bonds[k].i != kept[k].i || bonds[k].j != kept[k].j || bonds[k].image != kept[k].image) {
      return false;
    }
  }
  return true;
}

Homogenization KeptRveNetwork::homogenize(const Sample& sample, const std::vector<Bond>& bonds,
                                          const StaticSolverOptions& solver) {
  if (fits(sample.packing, bonds)) {
    network_->restiffen(bonds);
  } else {
    network_.reset();  // a failed build leaves none behind
    network_ = std::make_unique<StaticNetwork>(sample, bonds);
    packing_ = sample.packing;
    ++builds_;
  }
  return network_->homogenize(solver);
}

}  // namespace dem
