// A bond network kept for repeated static solves: new stiffnesses re-solve without a rebuild.
// SPDX-License-Identifier: MIT
#pragma once
#include <memory>
#include <vector>

#include "core/network/bond_material.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/sample.hpp"
#include "core/network/topology.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/homogenization.hpp"
#include "core/statics/static_solver.hpp"

namespace dem {

/// The bonds of a sample, their topology and the bond operator (tiling, colouring, half-bond
/// layout), built once. The bond list depends only on the packing and the gap and the operator
/// layout only on the bond geometry, so new materials (E*, K*, lambda per phase) need only new
/// stiffnesses: restiffen() replaces them and homogenize() then costs a solve. Results are
/// bitwise those of dem::homogenize() on a sample with the new materials, whatever materials
/// the network saw before: the stiffnesses come from the expressions a fresh build uses and
/// nothing of an earlier solve is kept (no warm start: it would make a result depend on the
/// order of the evaluations).
class StaticNetwork {
 public:
  /// Installs the bonds of `sample` (build_bonds with its materials and bonding options).
  /// @throws InputError for bad materials or a gap that bonds nothing; NumericalError for a
  /// network that does not span the cell.
  explicit StaticNetwork(const Sample& sample);
  /// The same on neighbour pairs found once for a wider gap (build_bonds with wider_pairs):
  /// bitwise the network of StaticNetwork(sample).
  StaticNetwork(const Sample& sample, const std::vector<NeighbourPair>& wider_pairs);
  /// The same for a bond network the caller installed (an RVE whose interface rule needs the
  /// inclusion geometry); sample.bonding is then used only by restiffen(materials).
  StaticNetwork(const Sample& sample, std::vector<Bond> bonds);
  ~StaticNetwork();

  /// New bond materials, one per phase, applied to the bonds by the sample's interface rule
  /// (restiffen_bonds). The packing, phases and gap stay those of the construction.
  /// @throws InputError for an invalid material (validate), too few materials, or an interface
  /// rule that needs the inclusion geometry on several phases (use restiffen(bonds)).
  void restiffen(const std::vector<BondMaterial>& materials);
  /// New per-bond stiffnesses: `bonds` is the bond list of the construction with only the
  /// stiffnesses changed (e.g. an RVE rebuilt with other materials).
  /// @throws std::invalid_argument if the bonds differ in number or in the spheres they join.
  void restiffen(std::vector<Bond> bonds);

  /// The static solve and the derived properties, as dem::homogenize(). seconds_bonding and
  /// seconds_setup are those of the last (re)build: bonds and topology, or the new stiffnesses;
  /// the operator, or its refill.
  Homogenization homogenize(const StaticSolverOptions& solver) const;

  const std::vector<Bond>& bonds() const { return bonds_; }
  const NetworkTopology& topology() const { return topology_; }
  const BondOperator& bond_operator() const { return *operator_; }
  const std::vector<BondMaterial>& materials() const { return materials_; }

 private:
  // Bonds of the sample (from wider_pairs if given), then the operator.
  void install_bonds(const Packing& packing, const std::vector<NeighbourPair>* wider_pairs);
  void build_operator(const Packing& packing);  // topology and operator of bonds_
  void validate_materials(const std::vector<BondMaterial>& materials) const;

  std::vector<double> radius_;  // sphere radii the stiffnesses are recomputed from [m]
  std::vector<double> length_;  // bond centre distances, for laws other than flat_joint [m]
  std::vector<int> phase_;
  std::vector<std::string> phase_names_;
  BondingOptions bonding_;
  std::vector<BondMaterial> materials_;
  std::vector<Bond> bonds_;
  NetworkTopology topology_;
  std::unique_ptr<BondOperator> operator_;
  double seconds_bonding_ = 0.0, seconds_setup_ = 0.0;
};

}  // namespace dem
