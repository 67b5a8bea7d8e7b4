// dempc sweep SWEEP.json: RVEs over a list of fractions (the paper's G/A and G/P sweeps), with
// JSON + CSV results, a Table 5-6 style deviation summary and E/nu plots.
// SPDX-License-Identifier: MIT
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/continuum_comparison.hpp"
#include "apps/plot_sweep.hpp"
#include "apps/preflight.hpp"
#include "apps/reference_io.hpp"
#include "apps/report.hpp"
#include "apps/rule_options.hpp"
#include "apps/rve_report.hpp"
#include "apps/rve_setup.hpp"
#include "apps/sample_builder.hpp"
#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/sweep_file.hpp"
#include "core/timing.hpp"
#include "farm/rank_farm.hpp"

namespace dem::app {
namespace {

struct SweepOptions {
  std::string sweep;
  std::string out_dir = "sweep_out";
  bool free_boundary = false;
  bool no_plots = false;
  std::size_t realisations = 1;
  RuleOptions rules;
};

// Series that share a packing description and gap share one packing and base network.
std::string packing_key(const Scene& scene) {
  const nlohmann::json key = {
      {"file", scene.packing_file},
      {"generate", scene.generate ? nlohmann::json{{"particles", scene.generate->particles},
                                                   {"mean_radius", scene.generate->mean_radius},
                                                   {"radius_ratio", scene.generate->radius_ratio},
                                                   {"fraction", scene.generate->packing_fraction},
                                                   {"seed", scene.generate->seed}}
                                  : nlohmann::json()},
      {"gap", scene.bonding.gap_ratio}};
  return key.dump();
}

// The set-up of a series' scene: a new packing, or the phases of the scene on a known one.
RveSetup& setup_for(const Scene& scene, std::map<std::string, RveSetup>& setups) {
  const std::string key = packing_key(scene);
  if (!setups.count(key)) {
    setups.emplace(key, rve_setup(scene));
  } else {
    rve_phases_from_scene(scene, setups.at(key));
  }
  return setups.at(key);
}

// One console line per RVE of a series.
std::string progress_line(const SweepSeries& s, const RveResult& r) {
  char line[256];
  std::snprintf(
      line, sizeof line,
      "%-4s f %.3f (vol %.3f, bonds %.3f): E %7.2f GPa  nu %.4f  dev(HS%s) E %5.2f%% "
      "nu %5.2f%%%s  [%.2f s]\n",
      s.name.c_str(), r.fractions.geometric, r.fractions.sphere_volume, r.fractions.bond_count,
      r.periodic.isotropic.E / 1e9, r.periodic.isotropic.nu, r.reference_is_upper ? "+" : "-",
      100 * r.comparisons[0].E_deviation, 100 * r.comparisons[0].nu_deviation,
      r.free_boundary
          ? ("  FBC E " + std::to_string(r.free_boundary->isotropic.E / 1e9).substr(0, 6) + " nu " +
             std::to_string(r.free_boundary->isotropic.nu).substr(0, 6))
                .c_str()
          : "",
      r.seconds);
  return line;
}

// One summary row: min / max / mean of the E and nu deviations [%].
std::string summary_row(const std::string& name, const Eigen::Vector3d& E,
                        const Eigen::Vector3d& nu) {
  char line[256];
  std::snprintf(line, sizeof line, "  %-40s %6.2f%% %6.2f%% %6.2f%%   %6.2f%% %6.2f%% %6.2f%%\n",
                name.c_str(), 100 * E[0], 100 * E[1], 100 * E[2], 100 * nu[0], 100 * nu[1],
                100 * nu[2]);
  return line;
}

// A summary row of the deviations `dE`, `dnu` and its JSON entry in `table`.
std::string summarised_row(const std::string& name, const std::vector<double>& dE,
                           const std::vector<double>& dnu, nlohmann::json& table) {
  const DeviationSummary e = summarise(dE), n = summarise(dnu);
  table[name] = {{"E", {{"min", e.min}, {"max", e.max}, {"mean", e.mean}}},
                 {"nu", {{"min", n.min}, {"max", n.max}, {"mean", n.mean}}}};
  return summary_row(name, Eigen::Vector3d(e.min, e.max, e.mean),
                     Eigen::Vector3d(n.min, n.max, n.mean));
}

std::string summary_header(const SweepSeries& s, const std::vector<RveResult>& results,
                           const RveSetup& setup) {
  const bool upper = !results.empty() && results.front().reference_is_upper;
  std::ostringstream out;
  out << "\n"
      << s.title << ": relative deviation from HS" << (upper ? "+" : "-")
      << " (Eq. 5-6), min / max / mean over " << results.size() << " RVEs, rule "
      << (setup.spec.kind == InclusionKind::pore ? to_string(setup.options.rules.pore)
                                                 : to_string(setup.options.rules.interface))
      << "\n"
      << "  (PBC, FBC: lab-test E and uniaxial nu as in the paper; PBC Hill: the isotropic "
         "Hill projection of C;\n   FBC calibrated: FBC values scaled to match the matrix "
         "at f = 0, i.e. phases calibrated under FBC)\n";
  out << "  method                                     E min    E max   E mean    nu min   nu max"
         "  nu mean\n";
  return out.str();
}

// Table 5-6: deviations from the reference bound over the sweep, per fraction definition and
// method (PBC, PBC Hill, and FBC when it ran).
std::string deviation_rows(const std::vector<RveResult>& results, bool fbc, nlohmann::json& table) {
  std::string rows;
  for (int k = 0; k < 3; ++k) {
    for (int b = 0; b < (fbc ? 3 : 2); ++b) {
      std::vector<double> dE, dnu;
      for (const RveResult& r : results) {
        const FractionComparison& c = r.comparisons[k];
        dE.push_back(b == 0 ? c.E_deviation : b == 1 ? c.E_deviation_hill : c.E_deviation_fbc);
        dnu.push_back(b == 0 ? c.nu_deviation : b == 1 ? c.nu_deviation_hill : c.nu_deviation_fbc);
      }
      const char* method[3] = {"PBC", "PBC Hill", "FBC"};
      rows += summarised_row(
          std::string("DEM ") + method[b] + ", f " + to_string(kAllFractionDefinitions[k]), dE, dnu,
          table);
    }
  }
  return rows;
}

// FBC with the phases calibrated under FBC, as the paper's 0.00 % minimum suggests: every FBC
// value scaled by (bound / FBC value) at f = 0, where the bound is the matrix itself.
std::string calibrated_fbc_rows(const std::vector<RveResult>& results, const RvePhases& phases,
                                nlohmann::json& table) {
  const RveResult* zero = nullptr;
  for (const RveResult& r : results)
    if (r.spec.fraction == 0.0 && r.free_boundary) zero = &r;
  if (!zero) return "";
  const double scale_E = phases.matrix_moduli.E / zero->free_boundary->isotropic.E;
  const double scale_nu = phases.matrix_moduli.nu / zero->free_boundary->isotropic.nu;
  std::string rows;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> dE, dnu;
    for (const RveResult& r : results) {
      const HashinShtrikmanBounds& b = r.comparisons[k].bounds;
      const IsotropicModuli& ref = r.reference_is_upper ? b.upper : b.lower;
      dE.push_back(relative_deviation(scale_E * r.free_boundary->isotropic.E, ref.E));
      dnu.push_back(relative_deviation(scale_nu * r.free_boundary->isotropic.nu, ref.nu));
    }
    const std::string name =
        std::string("DEM FBC calibrated, f ") + to_string(kAllFractionDefinitions[k]);
    rows += summarised_row(name, dE, dnu, table);
    table[name]["scale_E"] = scale_E;
    table[name]["scale_nu"] = scale_nu;
  }
  return rows;
}

// The paper's rows of the series' table, if the reference file has it.
std::string paper_rows(const SweepSeries& s, const ReferenceFile& paper) {
  if (s.paper_table.empty() || !paper.tables.count(s.paper_table)) return "";
  std::string rows;
  for (const DeviationRow& row : paper.tables.at(s.paper_table).rows) {
    rows += summary_row("paper " + row.name, row.E, row.nu);
  }
  return rows;
}

// What every series reads once: the reference tables and the continuum results.
struct SweepReferences {
  ReferenceFile paper;
  ContinuumTable continuum;
};

SweepReferences load_references(const SweepFile& file) {
  SweepReferences refs;
  if (!file.reference.empty()) refs.paper = load_reference_file(file.reference);
  if (!file.continuum.empty()) refs.continuum = load_continuum_table(file.continuum);
  return refs;
}

// Everything one series adds to the outputs.
struct SeriesOutput {
  nlohmann::json entry;
  std::string progress;  // the console lines of its RVEs
  std::string csv;
  std::string summary;
  double seconds_rves = 0.0;
  std::size_t rves = 0;
};

// The RVEs of one series over its fractions, with their console lines, CSV rows and JSON.
std::vector<RveResult> run_fractions(const SweepSeries& s, const RveSetup& setup,
                                     std::size_t realisations, KeptRveNetwork& kept,
                                     SeriesOutput& out, nlohmann::json& items) {
  std::vector<RveResult> results;
  for (double f : s.fractions) {
    InclusionSpec spec = setup.spec;
    spec.fraction = f;
    const RveResult r =
        analyse_rve_realisations(setup.packing, setup.base_bonds, spec, setup.phases,
                                 setup.options, realisations, nullptr, &kept);
    out.seconds_rves += r.seconds;
    ++out.rves;
    const std::string line = progress_line(s, r);
    out.progress += line;
    if (farm::is_writer()) std::cout << line << std::flush;
    out.csv += rve_csv_row(s.name, r) + "\n";
    items.push_back(rve_result_json(r, setup.phases));
    results.push_back(r);
  }
  return results;
}

// The series' plots and the summary lines that name them.
nlohmann::json plots(const SweepOptions& o, const SweepSeries& s,
                     const std::vector<RveResult>& results, const RvePhases& phases,
                     std::string& summary) {
  const std::vector<std::string> svgs =
      write_sweep_plots(o.out_dir, s.name, s.title, results, phases);
  if (svgs.empty()) {
    summary +=
        "  (gnuplot not found or failed: run gnuplot on " + o.out_dir + "/" + s.name + ".gp)\n";
  } else {
    summary += "  plots: " + svgs[0] + ", " + svgs[1] + "\n";
  }
  return svgs;
}

// A series' scene with its calibrated materials, refused if it has no inclusions.
Scene series_scene(const SweepSeries& s) {
  Scene scene = load_scene(s.scene);
  resolve_calibrated_materials(scene);
  if (!scene.rve) throw InputError(s.scene + ": a sweep scene needs \"inclusions\"");
  return scene;
}

// Before the out-dir or any RVE: every scene, its packing file and every fraction of every series
// is checked, so a bad series late in the file cannot leave earlier results half-written.
void check_series(const SweepFile& file, const SweepOptions& o) {
  for (const SweepSeries& s : file.series) {
    const Scene scene = series_scene(s);
    (void)with_rule_options(o.rules, scene.rve->rules);
    if (!scene.packing_file.empty())
      (void)read_packing_file(scene.packing_file, scene.packing_read);
    if (scene.generate) require_memory_for_spheres(scene.generate->particles, s.scene);
    for (double f : s.fractions) {
      InclusionSpec spec = scene.rve->spec;
      spec.fraction = f;
      check_inclusion_spec(spec, s.scene + ": series " + s.name);
    }
  }
  require_writable_folder(o.out_dir, "--out-dir");
}

SeriesOutput run_series(const SweepOptions& o, const SweepSeries& s, bool fbc,
                        const SweepReferences& refs, std::map<std::string, RveSetup>& setups,
                        KeptRveNetwork& kept) {
  const Scene scene = series_scene(s);
  RveSetup& setup = setup_for(scene, setups);
  setup.options.rules = with_rule_options(o.rules, setup.options.rules);
  setup.options.free_boundary = fbc;
  SeriesOutput out;
  nlohmann::json items = nlohmann::json::array();
  const std::vector<RveResult> results = run_fractions(s, setup, o.realisations, kept, out, items);
  nlohmann::json table;
  out.summary = summary_header(s, results, setup) + deviation_rows(results, fbc, table);
  if (fbc) out.summary += calibrated_fbc_rows(results, setup.phases, table);
  out.summary += paper_rows(s, refs.paper);
  nlohmann::json against_continuum;
  if (refs.continuum.count(s.name)) {
    out.summary +=
        compare_with_continuum(refs.continuum.at(s.name), results, setup.phases, against_continuum);
  }
  out.entry = {{"name", s.name},
               {"title", s.title},
               {"scene", s.scene},
               {"summary", table},
               {"continuum", against_continuum},
               {"results", items}};
  if (!o.no_plots) out.entry["plots"] = plots(o, s, results, setup.phases, out.summary);
  return out;
}

void write_outputs(const std::string& out_dir, const nlohmann::json& out, const std::string& csv,
                   const std::string& summary) {
  const std::filesystem::path dir(out_dir);
  write_file_atomically((dir / "sweep.json").string(), out.dump(1) + "\n");
  write_file_atomically((dir / "sweep.csv").string(), csv);
  write_file_atomically((dir / "summary.txt").string(), summary);
}

// The exact text form of a series' output, for the MPI farm (JSON doubles round-trip).
std::string series_text(const SeriesOutput& s) {
  const nlohmann::json j = {{"entry", s.entry},
                            {"progress", s.progress},
                            {"csv", s.csv},
                            {"summary", s.summary},
                            {"seconds_rves", s.seconds_rves},
                            {"rves", s.rves}};
  return j.dump();
}

SeriesOutput series_from_text(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  SeriesOutput s;
  s.entry = j.at("entry");
  s.progress = j.at("progress").get<std::string>();
  s.csv = j.at("csv").get<std::string>();
  s.summary = j.at("summary").get<std::string>();
  s.seconds_rves = j.at("seconds_rves").get<double>();
  s.rves = j.at("rves").get<std::size_t>();
  return s;
}

// Every series' output, in file order. Under mpirun the ranks share the series (round-robin:
// its RVEs reuse one packing and base network, which a rank then builds once); rank 0 prints the
// other ranks' RVE lines once their series are in. Each series' plots are written by its rank.
std::vector<SeriesOutput> farmed_series(const SweepOptions& o, const SweepFile& file, bool fbc,
                                        const SweepReferences& refs) {
  // One packing and one base network per distinct packing description: reused by every RVE.
  std::map<std::string, RveSetup> setups;
  // The network of the last RVE: solid-inclusion RVEs on one packing only restiffen it.
  KeptRveNetwork kept;
  std::vector<SeriesOutput> outputs;
  if (farm::size() == 1) {
    for (const SweepSeries& s : file.series)
      outputs.push_back(run_series(o, s, fbc, refs, setups, kept));
    return outputs;
  }
  const std::vector<std::string> texts =
      farm::map(file.series.size(), [&](const std::vector<std::size_t>& share) {
        std::vector<std::string> mine;
        for (std::size_t i : share)
          mine.push_back(series_text(run_series(o, file.series[i], fbc, refs, setups, kept)));
        return mine;
      });
  for (std::size_t i = 0; i < texts.size(); ++i) {
    outputs.push_back(series_from_text(texts[i]));
    if (i % static_cast<std::size_t>(farm::size()) != 0) std::cout << outputs.back().progress;
  }
  return outputs;
}

void sweep(const SweepOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const SweepFile file = load_sweep_file(o.sweep);
  const bool fbc = file.is_free_boundary || o.free_boundary;
  const SweepReferences refs = load_references(file);
  check_series(file, o);
  std::filesystem::create_directories(o.out_dir);

  nlohmann::json out;
  out["format"] = "dempc-sweep-result";
  out["version"] = 1;
  out["units"] = "SI";
  out["sweep"] = o.sweep;
  std::string csv = rve_csv_header() + "\n";
  std::string summary;
  double seconds_rves = 0.0;
  std::size_t rves = 0;
  for (const SeriesOutput& series : farmed_series(o, file, fbc, refs)) {
    csv += series.csv;
    summary += series.summary;
    seconds_rves += series.seconds_rves;
    rves += series.rves;
    out["series"].push_back(series.entry);
  }
  const double total = seconds_since(start);
  out["timings"] = {{"total", total}, {"rves", seconds_rves}, {"rve_count", rves}};
  if (farm::is_writer()) write_outputs(o.out_dir, out, csv, summary);
  std::cout << summary;
  const char* of_ranks = farm::size() > 1 ? ", summed over the ranks" : "";
  std::printf(
      "\n%zu RVEs in %.2f s wall (%.2f s in the RVEs%s, the rest packing and set-up); "
      "results in %s/\n",
      rves, total, seconds_rves, of_ranks, o.out_dir.c_str());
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
  add_rule_options(cmd, o->rules);
  cmd->callback([o]() { sweep(*o); });
}

}  // namespace dem::app
