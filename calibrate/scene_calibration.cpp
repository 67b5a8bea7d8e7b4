// Calibration-table resolution of scene materials.
// SPDX-License-Identifier: MIT
#include "calibrate/scene_calibration.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include "calibrate/calibration_table.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"

namespace dem::calibrate {
namespace {

bool same_gap(double a, double b) { return std::abs(a - b) <= 1e-12; }

// The scene bonds at the gap the phase was calibrated with, unless it sets its own gap.
void adopt_gap(Scene& scene, const std::string& name, const CalibrationReference& ref,
               const PhaseCalibration& phase, std::optional<std::string>& gap_owner,
               const NoteFn& note) {
  if (scene.is_gap_ratio_given) {
    if (!same_gap(phase.gap_ratio, scene.bonding.gap_ratio)) {
      std::ostringstream msg;
      msg << "materials." << name << " was calibrated with gap ratio " << phase.gap_ratio << " ("
          << ref.file << "); the scene's bonding.gap_ratio " << scene.bonding.gap_ratio
          << " overrides it, so its targets E, nu no longer hold";
      note(msg.str());
    }
    return;
  }
  if (gap_owner && !same_gap(phase.gap_ratio, scene.bonding.gap_ratio)) {
    throw InputError(scene.source + ": materials." + name + " was calibrated with gap ratio " +
                     std::to_string(phase.gap_ratio) + " (" + ref.file + "), materials." +
                     *gap_owner + " with " + std::to_string(scene.bonding.gap_ratio) +
                     ": set bonding.gap_ratio to choose the gap");
  }
  scene.bonding.gap_ratio = phase.gap_ratio;
  scene.bonding.gap_ratio_name = "the gap ratio of " + ref.file;
  gap_owner = name;
}

IsotropicModuli target_moduli(const PhaseCalibration& phase) {
  return from_bulk_shear(phase.E_target / (3.0 * (1.0 - 2.0 * phase.nu_target)),
                         phase.E_target / (2.0 * (1.0 + phase.nu_target)));
}

}  // namespace

void resolve_calibrated_materials(Scene& scene, const NoteFn& note) {
  std::optional<std::string> gap_owner;  // the material whose table set the gap
  for (const auto& [name, ref] : scene.calibrations) {
    const CalibrationTable table = load_calibration_table(ref.file);
    const PhaseCalibration& phase = find_phase(table, ref.phase);
    // E* and K* mean the law's modulus and ratio: only under the law they were fitted with.
    if (key_text(phase.law) != key_text(scene.bonding.law)) {
      throw InputError(scene.source + ": materials." + name + " was calibrated under " +
                       key_text(phase.law) + " (" + ref.file + "), the scene bonds under " +
                       key_text(scene.bonding.law) + ": give the scene that \"law\"");
    }
    adopt_gap(scene, name, ref, phase, gap_owner, note);
    scene.materials[name] = phase.material;
    scene.moduli[name] = target_moduli(phase);
    std::ostringstream line;
    line << "material " << name << ": phase \"" << ref.phase << "\" of " << ref.file << " (E* "
         << phase.material.E_star / 1e9 << " GPa, K* " << phase.material.K_star << ", targets E "
         << phase.E_target / 1e9 << " GPa, nu " << phase.nu_target << ")";
    note(line.str());
  }
  scene.calibrations.clear();
}

}  // namespace dem::calibrate
