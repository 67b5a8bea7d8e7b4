// RVE set-up from scenes: the packing and its one-phase bonds, installed once, then the phases and
// options of each scene on them. Used by `dempc homogenize` and `dempc sweep`.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "core/io/scene.hpp"
#include "core/rve/analysis.hpp"

namespace dem::app {

/// A scene's packing with its one-phase bonds, and the phases of its RVE.
struct RveSetup {
  Packing packing;
  std::vector<Bond> base_bonds;
  RvePhases phases;
  RveOptions options;
  InclusionSpec spec;
  std::string phase_source;  ///< "scene" when the moduli were given, else "measured on packing"
};

/// Loads or generates the packing, installs its bonds once and sets up the phases (continuum
/// moduli from the scene, or measured on the packing).
/// @throws InputError if the scene has no "inclusions" key.
RveSetup rve_setup(const Scene& scene);

/// The phases and options of `scene` on an existing set-up's packing (a sweep's next series).
void rve_phases_from_scene(const Scene& scene, RveSetup& setup);

}  // namespace dem::app
