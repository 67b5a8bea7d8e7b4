// Turns a scene into a sample: packing generated or loaded, materials per phase.
// SPDX-License-Identifier: MIT
#pragma once
#include "core/io/scene.hpp"
#include "core/statics/homogenization.hpp"

namespace dem::app {

/// The packing of a scene, generated (with progress on stderr) or loaded from its file.
Packing scene_packing(const Scene& scene);

/// Replaces the scene's table-calibrated materials ("calibration": FILE) by the phases of those
/// tables, one line per material on stderr (see calibrate::resolve_calibrated_materials).
void resolve_calibrated_materials(Scene& scene);

/// A one-phase sample of the scene's matrix material on `packing`.
Sample scene_sample(const Scene& scene, Packing packing);

}  // namespace dem::app
