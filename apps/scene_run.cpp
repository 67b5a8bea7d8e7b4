// One run of a scene, as `dempc run` makes it.
// SPDX-License-Identifier: MIT
#include "apps/scene_run.hpp"

#include <utility>

#include "apps/explicit_report.hpp"
#include "apps/report.hpp"
#include "apps/sample_builder.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/timing.hpp"
#ifdef DEM_WITH_MPI
#include "distributed/distributed_homogenization.hpp"
#include "distributed/petsc_static_solver.hpp"
#endif

namespace dem::app {
namespace {

// With a PETSc solver (MPI builds) the set-up is distributed over the ranks too.
Homogenization homogenize_scene(Sample sample, const StaticSolverOptions& solver) {
#ifdef DEM_WITH_MPI
  if (solver.backend == &solve_static_petsc) return homogenize_distributed(std::move(sample), solver);
#endif
  return homogenize(sample, solver);
}

}  // namespace

SceneRun run_scene(const Scene& scene, Packing packing, const std::string& scene_name,
                   double seconds_packing, std::chrono::steady_clock::time_point start) {
  SceneRun run;
  const SolverPath path = choose_solver_path(scene.solver_type, scene.explicit_solver);
  if (path.is_explicit) {
    run.dynamics = explicit_homogenize(scene_sample(scene, std::move(packing)), scene.explicit_solver);
    run.report = explicit_report(*run.dynamics, scene.explicit_solver, path.why);
  } else {
    StaticSolverOptions solver = scene.solver;
    solver.keep_fields = false;  // the report needs C only
    run.statics = homogenize_scene(scene_sample(scene, std::move(packing)), solver);
    run.report = homogenization_report(*run.statics);
    if (scene.solver_type != SolverType::static_equilibrium) run.report["solver"]["why"] = path.why;
  }
  run.report["scene"] = scene_name;
  // Flat-joint reports stay as they were; another law is named with the matrix's parameters.
  if (scene.bonding.law.name != ContactLawName::flat_joint) {
    run.report["law"] = law_json(scene.bonding.law, scene.materials.at(scene.matrix));
  }
  run.report["timings"]["packing"] = seconds_packing;
  run.report["timings"]["total"] = seconds_since(start);
  run.report["peak_memory_bytes"] = peak_memory_bytes();
  return run;
}

}  // namespace dem::app
