// dempc sweep SWEEP.json: RVEs over a list of fractions (the paper's G/A and G/P sweeps), with
// JSON + CSV results, a Table 5-6 style deviation summary and E/nu plots.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>

#include "apps/commands.hpp"
#include "apps/continuum_comparison.hpp"
#include "apps/plot_sweep.hpp"
#include "apps/reference_io.hpp"
#include "apps/report.hpp"
#include "apps/rve_report.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/sweep_file.hpp"
#include "core/timing.hpp"

namespace dem::app {
namespace {

struct SweepOptions {
  std::string sweep;
  std::string out_dir = "sweep_out";
  bool free_boundary = false;
  bool no_plots = false;
  std::size_t realisations = 1;
  std::string interface_rule, pore_rule;
};

const char* kDefinitions[3] = {"geometric", "sphere_volume", "bond_count"};

void sweep(const SweepOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const SweepFile file = load_sweep_file(o.sweep);
  const bool fbc = file.is_free_boundary || o.free_boundary;
  const std::string& reference_file = file.reference;
  const std::vector<SweepSeries>& series = file.series;
  std::filesystem::create_directories(o.out_dir);

  // One packing and one base network per distinct packing description: reused by every RVE.
  std::map<std::string, RveSetup> setups;
  nlohmann::json out;
  out["format"] = "dempc-sweep-result";
  out["version"] = 1;
  out["units"] = "SI";
  out["sweep"] = o.sweep;
  std::string csv = rve_csv_header() + "\n";
  std::ostringstream summary;
  ReferenceFile paper;
  if (!reference_file.empty()) paper = load_reference_file(reference_file);
  ContinuumTable continuum;
  if (!file.continuum.empty()) continuum = load_continuum_table(file.continuum);
  double seconds_rves = 0.0;
  std::size_t rves = 0;
  for (const SweepSeries& s : series) {
    Scene scene = load_scene(s.scene);
    resolve_calibrated_materials(scene);
    if (!scene.rve) throw InputError(s.scene + ": a sweep scene needs \"inclusions\"");
    const nlohmann::json packing_key = {
        {"file", scene.packing_file},
        {"generate", scene.generate ? nlohmann::json{{"particles", scene.generate->particles},
                                                     {"mean_radius", scene.generate->mean_radius},
                                                     {"radius_ratio", scene.generate->radius_ratio},
                                                     {"fraction", scene.generate->packing_fraction},
                                                     {"seed", scene.generate->seed}}
                                    : nlohmann::json()},
        {"gap", scene.bonding.gap_ratio}};
    const std::string key = packing_key.dump();
    if (!setups.count(key)) {
      setups.emplace(key, rve_setup(scene));
    } else {
      rve_phases_from_scene(scene, setups.at(key));
    }
    RveSetup& setup = setups.at(key);
    if (!o.interface_rule.empty()) {
      setup.options.rules.interface =
          interface_rule_from_string(o.interface_rule, "--interface-rule");
    }
    if (!o.pore_rule.empty())
      setup.options.rules.pore = pore_rule_from_string(o.pore_rule, "--pore-rule");
    setup.options.free_boundary = fbc;
    std::vector<RveResult> results;
    nlohmann::json items = nlohmann::json::array();
    for (double f : s.fractions) {
      InclusionSpec spec = setup.spec;
      spec.fraction = f;
      const RveResult r = analyse_rve_realisations(setup.packing, setup.base_bonds, spec,
                                                   setup.phases, setup.options, o.realisations);
      seconds_rves += r.seconds;
      ++rves;
      char line[256];
      std::snprintf(
          line, sizeof line,
          "%-4s f %.3f (vol %.3f, bonds %.3f): E %7.2f GPa  nu %.4f  dev(HS%s) E %5.2f%% "
          "nu %5.2f%%%s  [%.2f s]\n",
          s.name.c_str(), r.fractions.geometric, r.fractions.sphere_volume, r.fractions.bond_count,
          r.periodic.isotropic.E / 1e9, r.periodic.isotropic.nu, r.reference_is_upper ? "+" : "-",
          100 * r.comparisons[0].E_deviation, 100 * r.comparisons[0].nu_deviation,
          r.free_boundary
              ? ("  FBC E " + std::to_string(r.free_boundary->isotropic.E / 1e9).substr(0, 6) +
                 " nu " + std::to_string(r.free_boundary->isotropic.nu).substr(0, 6))
                    .c_str()
              : "",
          r.seconds);
      std::cout << line << std::flush;
      csv += rve_csv_row(s.name, r) + "\n";
      items.push_back(rve_result_json(r, setup.phases));
      results.push_back(r);
    }
    // Table 5-6: deviations from the reference bound over the sweep, per fraction definition.
    nlohmann::json table;
    const bool upper = !results.empty() && results.front().reference_is_upper;
    summary << "\n"
            << s.title << ": relative deviation from HS" << (upper ? "+" : "-")
            << " (Eq. 5-6), min / max / mean over " << results.size() << " RVEs, rule "
            << (setup.spec.kind == InclusionKind::pore ? to_string(setup.options.rules.pore)
                                                       : to_string(setup.options.rules.interface))
            << "\n"
            << "  (PBC, FBC: lab-test E and uniaxial nu as in the paper; PBC Hill: the isotropic "
               "Hill projection of C;\n   FBC calibrated: FBC values scaled to match the matrix "
               "at f = 0, i.e. phases calibrated under FBC)\n";
    summary
        << "  method                                     E min    E max   E mean    nu min   nu max"
           "  nu mean\n";
    char line[256];
    for (int k = 0; k < 3; ++k) {
      for (int b = 0; b < (fbc ? 3 : 2); ++b) {
        std::vector<double> dE, dnu;
        for (const RveResult& r : results) {
          const FractionComparison& c = r.comparisons[k];
          dE.push_back(b == 0 ? c.E_deviation : b == 1 ? c.E_deviation_hill : c.E_deviation_fbc);
          dnu.push_back(b == 0   ? c.nu_deviation
                        : b == 1 ? c.nu_deviation_hill
                                 : c.nu_deviation_fbc);
        }
        const DeviationSummary e = summarise(dE), n = summarise(dnu);
        const char* method[3] = {"PBC", "PBC Hill", "FBC"};
        const std::string name = std::string("DEM ") + method[b] + ", f " + kDefinitions[k];
        std::snprintf(line, sizeof line,
                      "  %-40s %6.2f%% %6.2f%% %6.2f%%   %6.2f%% %6.2f%% %6.2f%%\n", name.c_str(),
                      100 * e.min, 100 * e.max, 100 * e.mean, 100 * n.min, 100 * n.max,
                      100 * n.mean);
        summary << line;
        table[name] = {{"E", {{"min", e.min}, {"max", e.max}, {"mean", e.mean}}},
                       {"nu", {{"min", n.min}, {"max", n.max}, {"mean", n.mean}}}};
      }
    }
    // FBC with the phases calibrated under FBC, as the paper's 0.00 % minimum suggests: every FBC
    // value scaled by (bound / FBC value) at f = 0, where the bound is the matrix itself.
    const RveResult* zero = nullptr;
    for (const RveResult& r : results)
      if (r.spec.fraction == 0.0 && r.free_boundary) zero = &r;
    if (fbc && zero) {
      const double scale_E = setup.phases.matrix_moduli.E / zero->free_boundary->isotropic.E;
      const double scale_nu = setup.phases.matrix_moduli.nu / zero->free_boundary->isotropic.nu;
      for (int k = 0; k < 3; ++k) {
        std::vector<double> dE, dnu;
        for (const RveResult& r : results) {
          const HashinShtrikmanBounds& b = r.comparisons[k].bounds;
          const IsotropicModuli& ref = r.reference_is_upper ? b.upper : b.lower;
          dE.push_back(relative_deviation(scale_E * r.free_boundary->isotropic.E, ref.E));
          dnu.push_back(relative_deviation(scale_nu * r.free_boundary->isotropic.nu, ref.nu));
        }
        const DeviationSummary e = summarise(dE), n = summarise(dnu);
        const std::string name = std::string("DEM FBC calibrated, f ") + kDefinitions[k];
        std::snprintf(line, sizeof line,
                      "  %-40s %6.2f%% %6.2f%% %6.2f%%   %6.2f%% %6.2f%% %6.2f%%\n", name.c_str(),
                      100 * e.min, 100 * e.max, 100 * e.mean, 100 * n.min, 100 * n.max,
                      100 * n.mean);
        summary << line;
        table[name] = {{"E", {{"min", e.min}, {"max", e.max}, {"mean", e.mean}}},
                       {"nu", {{"min", n.min}, {"max", n.max}, {"mean", n.mean}}},
                       {"scale_E", scale_E},
                       {"scale_nu", scale_nu}};
      }
    }
    if (!s.paper_table.empty() && paper.tables.count(s.paper_table)) {
      for (const DeviationRow& row : paper.tables.at(s.paper_table).rows) {
        std::snprintf(line, sizeof line,
                      "  %-40s %6.2f%% %6.2f%% %6.2f%%   %6.2f%% %6.2f%% %6.2f%%\n",
                      ("paper " + row.name).c_str(), 100 * row.E[0], 100 * row.E[1],
                      100 * row.E[2], 100 * row.nu[0], 100 * row.nu[1], 100 * row.nu[2]);
        summary << line;
      }
    }
    nlohmann::json against_continuum;
    if (continuum.count(s.name)) {
      summary << compare_with_continuum(continuum.at(s.name), results, setup.phases,
                                        against_continuum);
    }
    nlohmann::json entry = {{"name", s.name},
                            {"title", s.title},
                            {"scene", s.scene},
                            {"summary", table},
                            {"continuum", against_continuum},
                            {"results", items}};
    if (!o.no_plots) {
      const std::vector<std::string> svgs =
          write_sweep_plots(o.out_dir, s.name, s.title, results, setup.phases);
      entry["plots"] = svgs;
      if (svgs.empty()) {
        summary << "  (gnuplot not found or failed: run gnuplot on " << o.out_dir << "/" << s.name
                << ".gp)\n";
      } else {
        summary << "  plots: " << svgs[0] << ", " << svgs[1] << "\n";
      }
    }
    out["series"].push_back(entry);
  }
  const double total = seconds_since(start);
  out["timings"] = {{"total", total}, {"rves", seconds_rves}, {"rve_count", rves}};
  write_file_atomically((std::filesystem::path(o.out_dir) / "sweep.json").string(),
                        out.dump(1) + "\n");
  write_file_atomically((std::filesystem::path(o.out_dir) / "sweep.csv").string(), csv);
  write_file_atomically((std::filesystem::path(o.out_dir) / "summary.txt").string(), summary.str());
  std::cout << summary.str();
  std::printf(
      "\n%zu RVEs in %.2f s wall (%.2f s in the RVEs, the rest packing and set-up); "
      "results in %s/\n",
      rves, total, seconds_rves, o.out_dir.c_str());
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand("sweep",
                                     "RVEs over inclusion fractions: JSON, CSV, "
                                     "deviation tables and E/nu plots");
  cmd->add_option("sweep", o->sweep, "Sweep file (dempc-sweep JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out-dir,-o", o->out_dir, "Output folder (default sweep_out)");
  cmd->add_flag("--fbc", o->free_boundary, "Also run the free-boundary tension tests (slower)");
  cmd->add_flag("--no-plots", o->no_plots, "Skip the gnuplot scripts and plots");
  cmd->add_option("--realisations", o->realisations,
                  "Average every RVE over K placements of its inclusions (default 1)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--interface-rule", o->interface_rule, "matrix | series | split | majority");
  cmd->add_option("--pore-rule", o->pore_rule, "centre | contact | segment | fibre");
  cmd->callback([o]() { sweep(*o); });
}

}  // namespace dem::app
