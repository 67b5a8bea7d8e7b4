// Homogenization on the ranks' parts of the network.
// SPDX-License-Identifier: MIT
#include "distributed/distributed_homogenization.hpp"

#include <chrono>
#include <utility>

#include "core/timing.hpp"
#include "distributed/distributed_network.hpp"
#include "distributed/petsc_static_solver.hpp"

namespace dem {

Homogenization homogenize_distributed(Sample sample, const StaticSolverOptions& solver) {
  const ContactLaw& law = sample.bonding.law;
  if (law.name == ContactLawName::yade_cohfrict && law.avoid_granular_ratcheting) {
    return homogenize(sample, solver);
  }
  for (std::size_t k = 0; k < sample.materials.size(); ++k) {
    const std::string name =
        k < sample.phase_names.size() ? sample.phase_names[k] : "phase " + std::to_string(k);
    validate(sample.materials[k], "materials." + name);
  }
  const BondGaps gaps = bond_gaps(sample.packing, sample.bonding);
  const std::optional<std::array<int, 3>> tiles = distributed_tile_grid(sample.packing, gaps);
  if (!tiles) return homogenize(sample, solver);
  const DistributedNetwork net = set_up_distributed(sample, gaps, *tiles);
  Homogenization h;
  h.topology = net.topology;
  h.bonds = net.bonds;
  h.loaded_bonds = net.loaded_bonds;
  h.coordination = 2.0 * static_cast<double>(net.loaded_bonds) / net.topology.loaded_spheres;
  h.seconds_bonding = net.seconds_bonding;
  h.seconds_setup = net.seconds_setup;
  const auto start = std::chrono::steady_clock::now();
  const PetscOperatorPart part{*net.op, net.decomposition, net.affine, net.persistence, false, 0.0};
  h.solution = solve_static_petsc_part(part, solver);
  h.seconds_solve = seconds_since(start);
  derive_properties(h);
  return h;
}

}  // namespace dem
