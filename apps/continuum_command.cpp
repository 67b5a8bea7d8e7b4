// dempc continuum SCENE.json | --sweep SWEEP.json: the continuum (FFT) answer of an RVE's
// geometry, the reference its DEM result is measured against.
// SPDX-License-Identifier: MIT

#include <cstdio>

#include "apps/commands.hpp"
#include "apps/continuum_io.hpp"
#include "apps/preflight.hpp"
#include "apps/report.hpp"
#include "apps/sample_builder.hpp"
#include "core/elasticity/hashin_shtrikman.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/sweep_file.hpp"

namespace dem::app {
namespace {

struct ContinuumCommandOptions {
  std::string scene, sweep, out;
  std::vector<int> resolutions = {64, 128};
  std::string scheme = "automatic";
  double tolerance = 1e-4;
  double fraction = -1.0;
  bool full = false;
};

// The continuum problem of a scene: its inclusion geometry in a unit cube (the stiffness does
// not depend on the cell size) and the phases' target moduli.
struct ContinuumProblem {
  InclusionSpec spec;
  IsotropicModuli matrix, inclusion;
};

ContinuumProblem problem_of(const std::string& path) {
  Scene scene = load_scene(path);
  resolve_calibrated_materials(scene);
  if (!scene.rve) throw InputError(path + ": the continuum reference needs \"inclusions\"");
  ContinuumProblem p;
  p.spec = scene.rve->spec;
  auto moduli = [&](const std::string& name) {
    const auto it = scene.moduli.find(name);
    if (it == scene.moduli.end()) {
      throw InputError(path + ": materials." + name +
                       " has no continuum moduli: give \"E\" and \"nu\" or a calibration table");
    }
    return it->second;
  };
  p.matrix = moduli(scene.matrix);
  if (p.spec.kind == InclusionKind::solid) p.inclusion = moduli(scene.rve->material);
  return p;
}

// Refuse a grid this machine cannot hold before allocating it.
void check_memory(const std::vector<int>& resolutions) {
  for (int n : resolutions) {
    require_memory(kBytesPerVoxel * n * n * static_cast<double>(n),
                   "--resolution " + std::to_string(n));
  }
}

ContinuumEstimate solve(const ContinuumProblem& p, const ContinuumCommandOptions& o,
                        const std::string& label) {
  check_memory(o.resolutions);
  const Cell cell = Cell::cube(1.0);
  const Inclusions inclusions = place_inclusions(cell, p.spec);
  ContinuumOptions options;
  options.resolutions = o.resolutions;
  options.fft.scheme = fft_scheme_from_string(o.scheme, "--scheme");
  options.fft.tolerance = o.tolerance;
  // A lattice at zero offset with its sites on voxel corners has the cube's symmetry: two
  // columns give all of C.
  options.cubic = !o.full && p.spec.layout != InclusionLayout::random && p.spec.offset.isZero(0.0);
  for (int n : o.resolutions) options.cubic = options.cubic && n % (2 * p.spec.cells) == 0;
  const Matrix6d inclusion = p.spec.kind == InclusionKind::pore
                                 ? Matrix6d::Zero().eval()
                                 : isotropic_tensor(p.inclusion.E, p.inclusion.nu);
  return continuum_stiffness(
      cell, inclusions, isotropic_tensor(p.matrix.E, p.matrix.nu), inclusion, options,
      [&](const ContinuumSolution& s) {
        const Eigen::Vector3d c = cubic_means(s.C) / 1e9;
        std::fprintf(stderr, "%s %d^3: C11 %.3f C12 %.3f C44 %.3f GPa (%d CG iterations, %.1f s)\n",
                     label.c_str(), s.resolution, c[0], c[1], c[2], s.iterations, s.seconds);
      });
}

void print_estimate(const ContinuumProblem& p, const ContinuumEstimate& e) {
  std::printf(
      "Continuum (FFT-Galerkin, %s scheme, composite voxels) of the %s cell, %s at f %.4f\n",
      to_string(e.scheme).c_str(), to_string(p.spec.layout).c_str(),
      p.spec.kind == InclusionKind::pore ? "pores" : "inclusions", p.spec.fraction);
  std::printf("  resolution  voxel f     C11 [GPa]  C12 [GPa]  C44 [GPa]  CG its  time [s]\n");
  for (const ContinuumSolution& s : e.solutions) {
    const Eigen::Vector3d c = cubic_means(s.C) / 1e9;
    std::printf("  %6d^3    %.6f  %9.3f  %9.3f  %9.3f  %6d  %8.1f\n", s.resolution,
                s.voxel_fraction, c[0], c[1], c[2], s.iterations, s.seconds);
  }
  const Eigen::Vector3d c = cubic_means(e.C) / 1e9;
  std::printf(
      "  extrapolated           %9.3f  %9.3f  %9.3f   (step %.3f %%: first-order "
      "Richardson of the two finest)\n",
      c[0], c[1], c[2], 100 * e.extrapolation_step);
  const IsotropicModuli lab = lab_average(lab_tests(e.C)), hill = hill_average(e.C);
  const HashinShtrikmanBounds hs = hashin_shtrikman_bounds(p.matrix, p.inclusion, p.spec.fraction);
  std::printf(
      "  E %.3f GPa, nu %.4f (lab tests: means of E_i and of the uniaxial -eps_lat/eps_ax); "
      "Hill E %.3f GPa, nu %.4f; Zener ratio %.4f\n",
      lab.E / 1e9, lab.nu, hill.E / 1e9, hill.nu, zener_ratio(e.C));
  std::printf("  HS- E %.3f GPa, nu %.4f; HS+ E %.3f GPa, nu %.4f\n", hs.lower.E / 1e9, hs.lower.nu,
              hs.upper.E / 1e9, hs.upper.nu);
}

void continuum_scene(const ContinuumCommandOptions& o) {
  ContinuumProblem p = problem_of(o.scene);
  if (o.fraction >= 0.0) p.spec.fraction = o.fraction;
  const ContinuumEstimate e = solve(p, o, o.scene);
  print_estimate(p, e);
  if (!o.out.empty()) {
    nlohmann::json doc = continuum_estimate_json(e);
    doc["format"] = "dempc-continuum-result";
    doc["version"] = 1;
    doc["scene"] = o.scene;
    doc["fraction"] = p.spec.fraction;
    emit_json(doc, o.out);
  }
}

void continuum_sweep(const ContinuumCommandOptions& o) {
  if (o.out.empty()) throw InputError("--sweep needs --out FILE for the continuum table");
  const SweepFile file = load_sweep_file(o.sweep);
  ContinuumTable table;
  for (const SweepSeries& s : file.series) {
    ContinuumProblem p = problem_of(s.scene);
    ContinuumSeries& series = table[s.name];
    series.layout = to_string(p.spec.layout);
    series.kind = to_string(p.spec.kind);
    series.matrix = p.matrix;
    series.inclusion = p.inclusion;
    series.resolutions = o.resolutions;
    for (double f : s.fractions) {
      p.spec.fraction = f;
      const ContinuumEstimate e = solve(p, o, s.name + " f " + std::to_string(f).substr(0, 5));
      series.scheme = to_string(e.scheme);
      series.points.push_back({f, e.C, e.solutions.back().C, e.extrapolation_step});
      const Eigen::Vector3d c = cubic_means(e.C) / 1e9;
      std::printf("%-4s f %.3f: C11 %8.3f  C12 %7.3f  C44 %7.3f GPa (step %.3f %%)\n",
                  s.name.c_str(), f, c[0], c[1], c[2], 100 * e.extrapolation_step);
      std::fflush(stdout);
    }
  }
  write_file_atomically(o.out, continuum_table_json(table, o.sweep).dump(1) + "\n");
  std::printf("continuum table: %s\n", o.out.c_str());
}

}  // namespace

void add_continuum_command(CLI::App& app) {
  auto o = std::make_shared<ContinuumCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "continuum",
      "Continuum (FFT) stiffness of an RVE's geometry: the reference for its DEM result");
  cmd->add_option("scene", o->scene, "RVE scene file (dempc-scene JSON with \"inclusions\")")
      ->check(CLI::ExistingFile);
  cmd->add_option("--sweep", o->sweep,
                  "Every cell of a sweep file instead; writes a dempc-continuum table (--out)")
      ->check(CLI::ExistingFile)
      ->excludes(cmd->get_option("scene"));
  cmd->add_option("--out,-o", o->out, "Result JSON (scene) or continuum table (--sweep)");
  cmd->add_option("--resolution", o->resolutions,
                  "Voxels per edge, ascending even numbers (default 64 128); the two finest are "
                  "extrapolated")
      ->check(CLI::Range(2, 1024));
  cmd->add_option("--scheme", o->scheme,
                  "spectral | rotated | automatic (rotated for pores, spectral otherwise)");
  cmd->add_option("--tolerance", o->tolerance, "CG stop: |residual| / |rhs| (default 1e-4)")
      ->check(CLI::Range(1e-12, 0.1));
  cmd->add_option("--fraction", o->fraction, "Override the scene's inclusion fraction [-]")
      ->check(CLI::Range(0.0, 0.75));
  cmd->add_flag("--full", o->full,
                "Solve all six strain columns (default: two, by cubic symmetry, for lattices)");
  cmd->callback([o]() {
    if (o->scene.empty() == o->sweep.empty()) {
      throw CLI::ValidationError("continuum", "give a scene file or --sweep SWEEP.json");
    }
    if (o->sweep.empty()) {
      continuum_scene(*o);
    } else {
      continuum_sweep(*o);
    }
  });
}

}  // namespace dem::app
