// dempc run SCENE.json: the elastic stiffness of one scene by the static or the explicit solver.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <cstdio>
#include <iostream>

#include "apps/commands.hpp"
#include "apps/explicit_report.hpp"
#include "apps/preflight.hpp"
#include "apps/report.hpp"
#include "apps/sample_builder.hpp"
#include "apps/scene_run.hpp"
#include "apps/solver_choice.hpp"
#include "core/io/scene.hpp"
#include "core/timing.hpp"

namespace dem::app {
namespace {

struct RunOptions {
  std::string scene;
  std::string out;
  std::string solver;
};

void print_summary(const Homogenization& h, std::ostream& os) {
  char line[256];
  const StaticSolution& s = h.solution;
  os << "C [GPa], Voigt order 11 22 33 23 13 12, engineering shear:\n";
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      std::snprintf(line, sizeof line, "%9.3f", s.C(i, j) / 1e9);
      os << line;
    }
    os << "\n";
  }
  std::snprintf(line, sizeof line,
                "isotropic (lab-test means): E = %.4f GPa, nu = %.5f (uniaxial -eps_lat/eps_ax), "
                "G = %.4f GPa\n",
                h.isotropic.E / 1e9, h.isotropic.nu, h.isotropic.G / 1e9);
  os << line;
  std::snprintf(line, sizeof line,
                "network: %zu bonds, coordination %.3f, %zu rattlers, %zu floating spheres; "
                "solver: %d iterations, error %.1e\n",
                h.bonds, h.coordination, h.topology.rattlers, h.topology.floating_spheres,
                s.iterations, s.estimated_error);
  os << line;
}

void run(const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Scene scene = load_scene(options.scene);
  resolve_calibrated_materials(scene);
  apply_solver_choice(options.solver, scene.solver);
  require_writable_file(options.out, "--out");
  Packing packing = scene_packing(scene);
  const double seconds_packing = seconds_since(start);
  std::ostream& summary = options.out.empty() || options.out == "-" ? std::cerr : std::cout;
  const SceneRun run =
      run_scene(scene, std::move(packing), options.scene, seconds_packing, start);
  if (!writes_output()) return;  // ranks > 0 of a distributed solve
  emit_json(run.report, options.out);
  if (run.statics) {
    print_summary(*run.statics, summary);
  } else {
    print_explicit_summary(*run.dynamics, summary);
  }
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Stiffness tensor and lab tests of one scene");
  cmd->add_option("scene", options->scene, "Scene file (dempc-scene JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", options->out, "Result JSON file (default: stdout)");
  add_solver_option(cmd, options->solver);
  cmd->callback([options]() { run(*options); });
}

}  // namespace dem::app
