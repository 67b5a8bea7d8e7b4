// Turns a scene into a sample: packing generated or loaded, materials per phase.
// SPDX-License-Identifier: MIT
#pragma once
#include "core/statics/homogenization.hpp"
#include "core/io/scene.hpp"

namespace dem::app {

/// The packing of a scene, generated (with progress on stderr) or loaded from its file.
Packing scene_packing(const Scene& scene);

/// A one-phase sample of the scene's matrix material on `packing`.
Sample scene_sample(const Scene& scene, Packing packing);

}  // namespace dem::app
