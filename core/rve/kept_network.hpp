// The static network of the last RVE solved, kept so the next RVE on the same bonds only
// restiffens it.
// SPDX-License-Identifier: MIT
#pragma once
#include <memory>
#include <vector>

#include "core/network/bond_network.hpp"
#include "core/network/sample.hpp"
#include "core/statics/homogenization.hpp"
#include "core/statics/static_solver.hpp"

namespace dem {

class StaticNetwork;

/// Solid-inclusion RVEs keep every base bond: another fraction, interface rule or realisation
/// changes only the stiffnesses. So the network (topology, tiling, colouring, half-bond layout)
/// of the last RVE is kept, and an RVE on the same packing whose bonds join the same spheres at
/// the same images only restiffens it (StaticNetwork::restiffen): bitwise the result of a fresh
/// dem::homogenize(sample, bonds, solver). Any other RVE (pores remove bonds) rebuilds it.
class KeptRveNetwork {
 public:
  KeptRveNetwork();
  ~KeptRveNetwork();

  /// dem::homogenize(sample, bonds, solver) on the kept network when it fits, else on a new one
  /// (then kept). sample.bonding must be the default (flat-joint) bonding of an RVE.
  /// @throws the errors of dem::homogenize.
  Homogenization homogenize(const Sample& sample, const std::vector<Bond>& bonds,
                            const StaticSolverOptions& solver);

  /// Networks built so far (the other solves restiffened the kept one) [-].
  std::size_t builds() const { return builds_; }

 private:
  bool fits(const Packing& packing, const std::vector<Bond>& bonds) const;

  Packing packing_;  // the packing the kept network was built on
  std::unique_ptr<StaticNetwork> network_;
  std::size_t builds_ = 0;
};

}  // namespace dem
