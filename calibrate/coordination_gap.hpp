// The bonding gap that gives a packing's load-carrying network a target coordination number.
// SPDX-License-Identifier: MIT
#pragma once
#include "calibrate/evaluator.hpp"
#include "core/packing/packing.hpp"

namespace dem::calibrate {

/// A gap ratio and the coordination number of its network.
struct CoordinationGap {
  double gap_ratio = 0.0;     ///< bonding gap / mean radius [-]
  double coordination = 0.0;  ///< Z = 2 loaded bonds / loaded spheres at that gap [-]
};

/// Coordination number Z = 2 (bonds of the spanning components) / (spheres of the spanning
/// components) of the network build_bonds() installs at `gap_ratio`, the value
/// Homogenization::coordination reports, without a solve.
double coordination_at(const Packing& packing, double gap_ratio);

/// The gap ratio in [gap_min, gap_max] whose Z is nearest `coordination`. Z(gap) is a step
/// function (one step per pair that joins); the gap returned lies midway between the surface
/// gaps of the two pairs that bound the chosen step, so it is not sensitive to rounding.
/// Method: the pairs within gap_max, sorted by surface gap; bisection over how many of them
/// are bonds, with analyse_topology() for Z (about 20 topology passes, no solve).
/// @throws InputError if `coordination` lies outside [Z(gap_min), Z(gap_max)] (with the range).
CoordinationGap gap_for_coordination(const Packing& packing, double coordination, double gap_min,
                                     double gap_max);

/// gap_for_coordination() on the evaluator's packing, stored in its run cache (the search needs
/// the packing, which a fully cached calibration otherwise never loads).
/// @throws InputError as gap_for_coordination().
CoordinationGap cached_gap_for_coordination(Evaluator& evaluator, double coordination,
                                            double gap_min, double gap_max);

}  // namespace dem::calibrate
