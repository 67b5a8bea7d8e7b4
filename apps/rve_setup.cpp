// RVE set-up from scenes.
// SPDX-License-Identifier: MIT
#include "apps/rve_setup.hpp"

#include "apps/sample_builder.hpp"
#include "core/error.hpp"

namespace dem::app {
namespace {

void require_inclusions(const Scene& scene) {
  if (!scene.rve) {
    throw InputError(scene.source + ": an RVE scene needs an \"inclusions\" key");
  }
}

}  // namespace

void rve_phases_from_scene(const Scene& scene, RveSetup& setup) {
  require_inclusions(scene);
  setup.spec = scene.rve->spec;
  setup.options.rules = scene.rve->rules;
  setup.options.solver = scene.solver;
  RvePhases& ph = setup.phases;
  ph.matrix_name = scene.matrix;
  ph.matrix = scene.materials.at(scene.matrix);
  const bool pores = setup.spec.kind == InclusionKind::pore;
  ph.inclusion_name = pores ? "pore" : scene.rve->material;
  if (!pores) ph.inclusion = scene.materials.at(scene.rve->material);
  setup.phase_source = "scene";
  auto moduli = [&](const std::string& name, const BondMaterial& m) {
    auto it = scene.moduli.find(name);
    if (it != scene.moduli.end()) return it->second;
    setup.phase_source = "measured on packing";
    return measured_phase_moduli(setup.packing, setup.base_bonds, m, scene.solver);
  };
  ph.matrix_moduli = moduli(ph.matrix_name, ph.matrix);
  ph.inclusion_moduli = pores ? IsotropicModuli{} : moduli(ph.inclusion_name, ph.inclusion);
}

RveSetup rve_setup(const Scene& scene) {
  require_inclusions(scene);
  RveSetup setup;
  setup.packing = scene_packing(scene);
  // One phase: every bond is a matrix bond, so the interface rule plays no part here.
  setup.base_bonds = build_bonds(setup.packing, std::vector<int>(setup.packing.x.size(), 0),
                                 {scene.materials.at(scene.matrix)}, scene.bonding);
  rve_phases_from_scene(scene, setup);
  return setup;
}

}  // namespace dem::app
