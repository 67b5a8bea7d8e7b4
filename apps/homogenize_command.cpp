// dempc homogenize SCENE.json: one two-phase or porous RVE, its full C against Hashin-Shtrikman,
// the continuum and the paper's tensors, with all three fraction definitions.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <cmath>
#include <iostream>

#include "apps/commands.hpp"
#include "apps/error_study.hpp"
#include "apps/preflight.hpp"
#include "apps/report.hpp"
#include "apps/rule_options.hpp"
#include "apps/rve_report.hpp"
#include "apps/rve_setup.hpp"
#include "apps/sample_builder.hpp"
#include "apps/solver_choice.hpp"
#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/io/vtk_export.hpp"

namespace dem::app {
namespace {

struct HomogenizeOptions {
  std::string scene;
  std::string out;
  std::string vtk;
  RuleOptions rules;
  double fraction = -1.0;
  std::size_t realisations = 1;
  bool free_boundary = false;
  bool all_rules = false;
  std::string target_error, error_bench;  ///< --target-error: N and tolerance from a saved bench
  std::string solver;
};

// --target-error: the cheapest N and solver tolerance of the saved error bench (the 50 % G/A FCC
// cell, static path, the rule in effect) whose worst error over seeds on E, nu, C11, C12 and C44
// is within the target; the scene's packing is replaced by a generated one of that N if needed.
void apply_target_error(const HomogenizeOptions& o, Scene& scene) {
  if (!scene.rve || scene.rve->spec.kind != InclusionKind::solid) {
    throw InputError(
        "--target-error: the error bench measures the two-phase 50 % glass/alumina "
        "RVE; " +
        o.scene + " has no solid inclusions");
  }
  const InterfaceRule rule = with_rule_options(o.rules, scene.rve->rules).interface;
  const TargetSetting t = pick_for_target(o.target_error, "--target-error", o.error_bench,
                                          {"ga_50", "static", to_string(rule)}, ErrorMeasure::all);
  scene.solver.tolerance = t.tolerance;
  const std::size_t n =
      scene.generate ? scene.generate->particles
                     : read_packing_file(scene.packing_file, scene.packing_read).packing.x.size();
  std::cout << t.line << "\n";
  if (n != t.particles) {
    PackingSpec spec = scene.generate.value_or(PackingSpec{});
    spec.particles = t.particles;
    scene.generate = spec;
    std::cout << "  the scene's packing has " << n << " spheres: a packing of " << t.particles
              << " (seed " << spec.seed << ") is generated instead\n";
  }
  const double f = o.fraction >= 0.0 ? o.fraction : scene.rve->spec.fraction;
  if (scene.rve->spec.layout != InclusionLayout::fcc || std::abs(f - 0.5) > 1e-9) {
    std::cout << "  note: the bench measured the 50 % FCC cell; for this " +
                     to_string(scene.rve->spec.layout) + " cell at fraction "
              << f << " the setting is a guide, not a measured bound\n";
  }
}

// The set-up's rules with each pore rule (porous RVE) or each interface rule in turn.
std::vector<RveRules> every_rule(const RveSetup& setup) {
  std::vector<RveRules> all;
  if (setup.spec.kind == InclusionKind::pore) {
    for (PoreRule pore : kAllPoreRules) all.push_back({setup.options.rules.interface, pore});
  } else {
    for (InterfaceRule rule : kAllInterfaceRules) all.push_back({rule, setup.options.rules.pore});
  }
  return all;
}

// --all-rules: the RVE under every rule (PBC only), one console line and JSON entry each.
nlohmann::json compare_rules(const RveSetup& setup, KeptRveNetwork& kept) {
  const bool pores = setup.spec.kind == InclusionKind::pore;
  std::cout
      << "\nInterface rules (cubic means [GPa] at the geometric fraction; E, nu lab tests):\n";
  nlohmann::json rules = nlohmann::json::array();
  for (const RveRules& rule : every_rule(setup)) {
    RveOptions options = setup.options;
    options.free_boundary = false;
    options.rules = rule;
    const std::string name = pores ? to_string(rule.pore) : to_string(rule.interface);
    const RveResult rr =
        analyse_rve(setup.packing, setup.base_bonds, setup.spec, setup.phases, options, nullptr,
                    &kept);
    const Eigen::Vector3d c = cubic_means(rr.periodic.solution.C) / 1e9;
    char line[256];
    std::snprintf(line, sizeof line,
                  "  %-12s C11 %8.2f  C12 %7.2f  C44 %7.2f  E %7.2f  nu %.4f  f: geo %.4f, "
                  "vol %.4f, bonds %.4f\n",
                  name.c_str(), c[0], c[1], c[2], rr.periodic.isotropic.E / 1e9,
                  rr.periodic.isotropic.nu, rr.fractions.geometric, rr.fractions.sphere_volume,
                  rr.fractions.bond_count);
    std::cout << line;
    rules.push_back({{"rule", name},
                     {"C11", c[0] * 1e9},
                     {"C12", c[1] * 1e9},
                     {"C44", c[2] * 1e9},
                     {"E", rr.periodic.isotropic.E},
                     {"nu", rr.periodic.isotropic.nu}});
  }
  return rules;
}

void homogenize(const HomogenizeOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  Scene scene = load_scene(o.scene);
  resolve_calibrated_materials(scene);
  if (!o.target_error.empty()) apply_target_error(o, scene);
  apply_solver_choice(o.solver, scene.solver);
  require_writable_file(o.out, "--out");
  RveSetup setup = rve_setup(scene);
  if (o.fraction >= 0.0) setup.spec.fraction = o.fraction;
  setup.options.rules = with_rule_options(o.rules, setup.options.rules);
  setup.options.free_boundary = o.free_boundary;
  std::cout << "packing: " << setup.packing.x.size() << " spheres, " << setup.base_bonds.size()
            << " bonds; phase moduli: " << setup.phase_source << "\n";

  RveNetwork network;
  KeptRveNetwork kept;  // solid inclusions keep every bond: realisations and rules restiffen it
  const RveResult r = analyse_rve_realisations(setup.packing, setup.base_bonds, setup.spec,
                                               setup.phases, setup.options, o.realisations,
                                               o.vtk.empty() ? nullptr : &network, &kept);
  print_rve(r, setup.phases, std::cout);
  print_reference_comparison(r, scene.reference ? &*scene.reference : nullptr, std::cout);

  nlohmann::json doc = rve_result_json(r, setup.phases);
  doc["scene"] = o.scene;
  if (o.all_rules) doc["rules"] = compare_rules(setup, kept);
  if (!o.vtk.empty() && writes_output()) {
    std::vector<int> classes;
    for (BondClass c : network.bond_class) classes.push_back(static_cast<int>(c));
    const std::vector<std::string> files =
        write_vtk(o.vtk, setup.packing, network.phase, network.removed, network.bonds, classes,
                  r.periodic.topology, r.periodic.solution);
    std::cout << "VTK: " << files[0] << ", " << files[1] << " (load case 11, strain 1e-3)\n";
  }
  doc["timings"]["total"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.out.empty() && writes_output()) emit_json(doc, o.out);
  std::printf("wall time %.2f s\n", doc["timings"]["total"].get<double>());
}

}  // namespace

void add_homogenize_command(CLI::App& app) {
  auto o = std::make_shared<HomogenizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "homogenize", "Full C of a two-phase or porous RVE against Hashin-Shtrikman and references");
  cmd->add_option("scene", o->scene, "RVE scene file (dempc-scene JSON with \"inclusions\")")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", o->out, "Result JSON file");
  cmd->add_option("--vtk", o->vtk, "Write STEM_spheres.vtu and STEM_bonds.vtu for ParaView");
  cmd->add_option("--fraction", o->fraction, "Override the scene's inclusion fraction [-]")
      ->check(CLI::Range(0.0, 0.75));
  add_rule_options(cmd, o->rules);
  cmd->add_flag("--fbc", o->free_boundary, "Also run the free-boundary (FBC) tension tests");
  cmd->add_option("--realisations", o->realisations,
                  "Average over K placements of the inclusions in the packing (lattice shifts, "
                  "or seeds for random layouts) and report standard errors (default 1)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--all-rules", o->all_rules, "Also compare every interface (or pore) rule");
  cmd->add_option("--target-error", o->target_error,
                  "Pick N and solver tolerance from the saved error bench: the cheapest setting "
                  "whose error on E, nu, C11, C12, C44 is at most this, e.g. 0.5% or 0.005");
  add_error_bench_option(cmd, o->error_bench);
  add_solver_option(cmd, o->solver);
  cmd->callback([o]() { homogenize(*o); });
}

}  // namespace dem::app
