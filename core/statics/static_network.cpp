// A bond network kept for repeated static solves.
// SPDX-License-Identifier: MIT
#include "core/statics/static_network.hpp"

#include <chrono>

#include "core/error.hpp"
#include "core/network/bond_stiffness.hpp"
#include "core/statics/ratcheting_solver.hpp"
#include "core/timing.hpp"

namespace dem {
namespace {

// Yade's default kinematics (ratcheting_solver.hpp). Its stopping rule is on the residual,
// whose error enters C linearly: 1e-3 of the symmetric solver's tolerance on C (1e-8 at the
// default 1e-5). No fields are kept (w, theta stay empty).
StaticSolution solve_yade_kinematics(const BondOperator& op, const std::vector<Bond>& bonds,
                                     const std::vector<double>& radius,
                                     const StaticSolverOptions& solver) {
  RatchetingSolverOptions o;
  o.tolerance = 1e-3 * solver.tolerance;
  o.max_iterations = solver.max_iterations;
  o.cases = solver.cases == LoadCases::all ? 6 : 3;
  const RatchetingSolution r = solve_ratcheting(op, bonds, radius, o);
  StaticSolution s;
  s.C = r.C;
  s.cases = o.cases;
  s.converged = r.converged;
  s.iterations = r.iterations;
  s.estimated_error = r.relative_residual;
  s.relative_residual = r.relative_residual;
  s.asymmetry = r.asymmetry;
  return s;
}

}  // namespace


StaticNetwork::StaticNetwork(const Sample& sample)
    : radius_(sample.packing.radius),
      phase_(sample.phase),
      phase_names_(sample.phase_names),
      bonding_(sample.bonding),
      materials_(sample.materials) {
  install_bonds(sample.packing, nullptr);
}

StaticNetwork::StaticNetwork(const Sample& sample, const std::vector<NeighbourPair>& wider_pairs)
    : radius_(sample.packing.radius),
      phase_(sample.phase),
      phase_names_(sample.phase_names),
      bonding_(sample.bonding),
      materials_(sample.materials) {
  install_bonds(sample.packing, &wider_pairs);
}

void StaticNetwork::install_bonds(const Packing& packing,
                                  const std::vector<NeighbourPair>* wider_pairs) {
  validate_materials(materials_);
  const auto start = std::chrono::steady_clock::now();
  bonds_ = wider_pairs ? build_bonds(packing, phase_, materials_, bonding_, *wider_pairs)
                       : build_bonds(packing, phase_, materials_, bonding_);
  if (bonding_.law.name != ContactLawName::flat_joint) length_ = bond_lengths(packing, bonds_);
  const double seconds_bonds = seconds_since(start);
  build_operator(packing);
  seconds_bonding_ += seconds_bonds;
}

StaticNetwork::StaticNetwork(const Sample& sample, std::vector<Bond> bonds)
    : radius_(sample.packing.radius),
      phase_(sample.phase),
      phase_names_(sample.phase_names),
      bonding_(sample.bonding),
      materials_(sample.materials),
      bonds_(std::move(bonds)) {
  if (bonding_.law.name != ContactLawName::flat_joint) {
    length_ = bond_lengths(sample.packing, bonds_);
  }
  build_operator(sample.packing);
}

StaticNetwork::~StaticNetwork() = default;

void StaticNetwork::build_operator(const Packing& packing) {
  auto start = std::chrono::steady_clock::now();
  topology_ = analyse_topology(packing.x.size(), bonds_);
  seconds_bonding_ = seconds_since(start);
  start = std::chrono::steady_clock::now();
  operator_ =
      std::make_unique<BondOperator>(packing.cell, packing.x, packing.radius, bonds_, topology_,
                                     contact_point(bonding_.law));
  seconds_setup_ = seconds_since(start);
}

void StaticNetwork::validate_materials(const std::vector<BondMaterial>& materials) const {
  for (std::size_t k = 0; k < materials.size(); ++k) {
    const std::string name =
        k < phase_names_.size() ? phase_names_[k] : "phase " + std::to_string(k);
    validate(materials[k], "materials." + name);
  }
}

void StaticNetwork::restiffen(const std::vector<BondMaterial>& materials) {
  validate_materials(materials);
  auto start = std::chrono::steady_clock::now();
  // In place: restiffen_bonds checks everything before it changes a bond, and the operator
  // accepts any stiffnesses on the geometry it was built from.
  restiffen_bonds(radius_, phase_, materials, bonding_.interface_rule, bonding_.law, length_,
                  bonds_);
  seconds_bonding_ = seconds_since(start);
  start = std::chrono::steady_clock::now();
  operator_->restiffen(bonds_);
  seconds_setup_ = seconds_since(start);
  materials_ = materials;
}

void StaticNetwork::restiffen(std::vector<Bond> bonds) {
  const auto start = std::chrono::steady_clock::now();
  operator_->restiffen(bonds);
  bonds_ = std::move(bonds);
  seconds_bonding_ = 0.0;
  seconds_setup_ = seconds_since(start);
}

Homogenization StaticNetwork::homogenize(const StaticSolverOptions& solver) const {
  Homogenization h;
  h.topology = topology_;
  h.bonds = bonds_.size();
  h.seconds_bonding = seconds_bonding_;
  h.seconds_setup = seconds_setup_;
  h.loaded_bonds = operator_->bond_count();
  h.coordination = 2.0 * static_cast<double>(operator_->bond_count()) / operator_->sphere_count();
  const auto start = std::chrono::steady_clock::now();
  const ContactLaw& law = bonding_.law;
  if (law.name == ContactLawName::yade_cohfrict && law.avoid_granular_ratcheting) {
    h.solution = solve_yade_kinematics(*operator_, bonds_, radius_, solver);
  } else {
    h.solution = solve_static(*operator_, solver);
  }
  h.seconds_solve = seconds_since(start);
  derive_properties(h);
  return h;
}

}  // namespace dem
