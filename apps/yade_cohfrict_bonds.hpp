// dempc's network for Yade's cohesive law, bond by bond: the stand-in for the `laws` branch's
// yade_cohfrict law (core/network) until it is merged; the lead switches the judge to it then.
// SPDX-License-Identifier: MIT
#pragma once
#include <vector>

#include "apps/export_phase.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"

namespace dem::app {

/// The bonds Yade 2023.02a installs on `packing` with `law` (one CohFrictMat), with Yade's
/// stiffnesses (Ip2_CohFrictMat_CohFrictMat_CohFrictPhys::go): for centre distance
/// d < f (Ra + Rb) (Ig2_Sphere_Sphere_ScGeom6D: penetrationDepthSq > 0), kn = 2 E Ra Rb/(Ra + Rb),
/// ks = poisson kn, kr = alphaKr ks Ra Rb, ktw = alphaKtw ks Ra Rb. dempc's solver then runs
/// avoidGranularRatcheting=False kinematics (lever r + g/2, the contact point mid-gap).
/// @throws InputError if law.avoid_granular_ratcheting is true (that kinematics is the laws
/// branch's) or if no pair is bonded.
std::vector<Bond> yade_cohfrict_bonds(const Packing& packing, const YadeCohFrictLaw& law);

}  // namespace dem::app
