// What `dempc run` computes for a scene, shared by the command and the Python module so both
// give the same report bit for bit.
// SPDX-License-Identifier: MIT
#pragma once
#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/explicit/lab_test.hpp"
#include "core/io/scene.hpp"
#include "core/statics/homogenization.hpp"

namespace dem::app {

/// One run of a scene by the solver its path chooses: the "dempc-result" report and the result
/// it was made from (exactly one of the two is set; the static one without fields).
struct SceneRun {
  nlohmann::json report;
  std::optional<Homogenization> statics;
  std::optional<ExplicitHomogenization> dynamics;
};

/// Runs `scene` on `packing` (static or explicit solver, as choose_solver_path() decides) and
/// completes the report with the keys every run carries: "scene" = `scene_name`,
/// timings.packing = `seconds_packing` [s], timings.total since `start` [s] and the peak memory.
SceneRun run_scene(const Scene& scene, Packing packing, const std::string& scene_name,
                   double seconds_packing, std::chrono::steady_clock::time_point start);

}  // namespace dem::app
