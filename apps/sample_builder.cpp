// Scene to sample.
// SPDX-License-Identifier: MIT
#include "apps/sample_builder.hpp"

#include <iostream>

#include "apps/preflight.hpp"
#include "calibrate/scene_calibration.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/packing/generator.hpp"

namespace dem::app {

Packing scene_packing(const Scene& scene) {
  if (!scene.generate) {
    PackingReadReport read = read_packing_file(scene.packing_file, scene.packing_read);
    if (!read.warning.empty()) std::cerr << "warning: " << read.warning << "\n";
    return std::move(read.packing);
  }
  require_memory_for_spheres(scene.generate->particles, scene.source + ": packing.particles");
  return generate_packing(
      *scene.generate, [](const std::string& line) { std::cerr << "packing: " << line << "\n"; });
}

void resolve_calibrated_materials(Scene& scene) {
  calibrate::resolve_calibrated_materials(
      scene, [](const std::string& line) { std::cerr << line << "\n"; });
}

Sample scene_sample(const Scene& scene, Packing packing) {
  Sample sample;
  sample.phase.assign(packing.x.size(), 0);
  sample.packing = std::move(packing);
  sample.materials = {scene.materials.at(scene.matrix)};
  sample.phase_names = {scene.matrix};
  sample.bonding = scene.bonding;
  return sample;
}

}  // namespace dem::app
