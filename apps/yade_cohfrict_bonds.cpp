// Yade's CohFrictPhys stiffnesses per bond, on dempc's neighbour pairs.
// SPDX-License-Identifier: MIT
#include "apps/yade_cohfrict_bonds.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/packing/neighbour_search.hpp"

namespace dem::app {

std::vector<Bond> yade_cohfrict_bonds(const Packing& packing, const YadeCohFrictLaw& law) {
  if (law.avoid_granular_ratcheting)
    throw InputError(
        "yade_cohfrict with avoidGranularRatcheting=True: dempc's per-bond network models "
        "avoidGranularRatcheting=False only (the law with Yade's default kinematics comes with "
        "calibrate --law)");
  const double r_max = *std::max_element(packing.radius.begin(), packing.radius.end());
  // Every pair with d < f (Ra + Rb) has a surface gap below (f - 1) * 2 r_max.
  const std::vector<NeighbourPair> pairs = find_neighbour_pairs(
      packing.cell, packing.x, packing.radius, (law.detection_factor - 1.0) * 2.0 * r_max);
  std::vector<Bond> bonds;
  for (const NeighbourPair& p : pairs) {
    const double ra = packing.radius[p.i], rb = packing.radius[p.j];
    const double d = p.surface_gap + ra + rb;
    if (!(d < law.detection_factor * (ra + rb))) continue;
    Bond b;
    b.i = p.i;
    b.j = p.j;
    b.image = p.image;
    // One material: 2 E Ra E Rb / (E Ra + E Rb) = 2 E Ra Rb / (Ra + Rb).
    b.normal = 2.0 * law.young * ra * rb / (ra + rb);
    b.shear = law.poisson * b.normal;
    b.bending = law.alpha_kr * b.shear * ra * rb;
    b.twisting = law.alpha_ktw * b.shear * ra * rb;
    bonds.push_back(b);
  }
  if (bonds.empty())
    throw InputError("yade_cohfrict: interactionDetectionFactor " +
                     std::to_string(law.detection_factor) + " bonds no pair of the packing");
  return bonds;
}

}  // namespace dem::app
