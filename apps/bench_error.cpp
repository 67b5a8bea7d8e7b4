// Run time against error: the measurements, the rows, the fits, the CSV and the plot.
// SPDX-License-Identifier: MIT
#include "apps/bench_error.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "apps/bench_explicit.hpp"
#include "apps/error_study.hpp"
#include "apps/plot_sweep.hpp"
#include "apps/reference_io.hpp"
#include "apps/report.hpp"
#include "apps/rve_report.hpp"
#include "apps/rve_setup.hpp"
#include "apps/sample_builder.hpp"
#include "core/error.hpp"
#include "core/explicit/lab_test.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/scene.hpp"
#include "core/packing/generator.hpp"
#include "core/parallel.hpp"
#include "core/rve/analysis.hpp"
#include "core/statics/static_network.hpp"
#include "core/timing.hpp"
#include "farm/rank_farm.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace dem::app {
namespace {

using Clock = std::chrono::steady_clock;

// Peak resident memory of one setting: VmHWM of /proc/self/status, reset before the setting by
// writing 5 to /proc/self/clear_refs (Linux >= 4.0) after freed heap memory has been returned to
// the system (glibc malloc_trim), so the peak is the live data plus that setting's own. Where the
// reset is refused, the process peak so far (sizes run in increasing order).
class PeakMemory {
 public:
  void reset() {
#ifdef __GLIBC__
    malloc_trim(0);
#endif
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
    f.flush();
    is_reset_ = static_cast<bool>(f);
  }
  bool is_per_setting() const { return is_reset_; }
  double bytes() const {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line)) {
      if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::stod(line.substr(6));  // kB
    }
    return peak_memory_bytes();
  }

 private:
  bool is_reset_ = false;
};

// The quantities compared with the reference. E and nu are the lab-test means (isotropic.E, .nu:
// means of the three E_i and six nu_ij); C11, C12, C44 the cubic means of C (RVE only).
constexpr int kQuantities = 5;
const char* const kQuantityName[kQuantities] = {"E", "nu", "C11", "C12", "C44"};

struct Run {
  std::array<double, kQuantities> q{};
  int quantities = 2;     // 2: E, nu; 5: also C11, C12, C44
  double seconds = 0.0;   // wall of one run, packing excluded [s]
  long iterations = 0;    // CG iterations (static) or steps (explicit) [-]
  double peak_rss = 0.0;  // [bytes]
  int seed = 0;
};

struct SettingKey {
  std::string cell, path, rule;
  std::size_t particles;
  double tolerance;
  bool operator<(const SettingKey& o) const {
    return std::tie(cell, path, rule, particles, tolerance) <
           std::tie(o.cell, o.path, o.rule, o.particles, o.tolerance);
  }
};

struct Measurements {
  std::map<SettingKey, std::vector<Run>> runs;
  std::map<std::size_t, std::vector<double>> packing_seconds;  // per N, over seeds [s]
  std::vector<std::string> explicit_not_reached;
};

// The RVE case: phases from the scene's calibration table, inclusions, bonding and the continuum
// reference tensor of the scene's reference case.
struct RveCase {
  RveSetup setup;  // packing and base bonds unused: each (N, seed) gets its own
  BondingOptions bonding;
  std::array<double, 3> continuum{};  // C11, C12, C44 [Pa]
  IsotropicModuli continuum_lab;      // lab-test E, nu of the continuum cubic tensor [Pa], [-]
  std::string reference_source;
};

RveCase load_rve_case(const std::string& scene_path) {
  Scene scene = load_scene(find_data_file(scene_path));
  resolve_calibrated_materials(scene);
  if (!scene.rve || scene.rve->spec.kind != InclusionKind::solid) {
    throw InputError(scene_path +
                     ": the error bench needs a two-phase (solid inclusion) RVE scene");
  }
  if (!scene.reference) {
    throw InputError(scene_path +
                     ": the error bench needs the scene's \"reference\" case with a "
                     "continuum tensor");
  }
  RveCase c;
  rve_phases_from_scene(scene, c.setup);  // moduli come from the table: no packing needed
  c.bonding = scene.bonding;
  const ReferenceFile file = load_reference_file(scene.reference->file);
  const std::string where = scene.reference->file + ": cases." + scene.reference->name;
  const ReferenceTensor* tensor = nullptr;
  if (const auto found = file.cases.find(scene.reference->name); found != file.cases.end()) {
    for (const ReferenceTensor& t : found->second.tensors) {
      if (t.name.rfind("continuum", 0) == 0) tensor = &t;
    }
  }
  if (!tensor) throw InputError(where + " has no tensor named \"continuum ...\"");
  const std::string tensor_name = tensor->name;
  for (int k = 0; k < 3; ++k) c.continuum[k] = 1e9 * tensor->cubic_GPa[k];  // GPa -> Pa
  Matrix6d C = Matrix6d::Zero();
  C.topLeftCorner<3, 3>().setConstant(c.continuum[1]);
  for (int i = 0; i < 3; ++i) {
    C(i, i) = c.continuum[0];
    C(i + 3, i + 3) = c.continuum[2];
  }
  c.continuum_lab = lab_average(lab_tests(C));
  c.reference_source =
      scene.reference->file + " (case " + scene.reference->name + ", \"" + tensor_name + "\")";
  return c;
}

// E and nu of the three servo-controlled tension tests (along x, y, z) combined step by step as
// the lab-test means: E = mean of sigma_aa/eps_aa, nu = mean of the six -eps_bb/eps_aa. Wall time
// at a step = the three tests' wall times to that step (run one after the other); a test that
// has stopped keeps its last measurement and time.
struct Trajectory {
  std::vector<double> wall, E, nu;
  std::vector<long> steps;  // steps of the three tests together
};

Trajectory tension_trajectory(ExplicitModel& model, const ExplicitOptions& options) {
  std::vector<ExplicitTestResult> tests;
  std::size_t length = 0;
  for (int a = 0; a < 3; ++a) {
    tests.push_back(run_explicit_test(model, ExplicitTestKind::uniaxial_tension, a, options));
    if (tests.back().history.empty()) throw NumericalError("explicit test recorded no history");
    length = std::max(length, tests.back().history.size());
  }
  Trajectory t;
  for (std::size_t k = 0; k < length; ++k) {
    double E = 0.0, nu = 0.0, wall = 0.0;
    long steps = 0;
    for (int a = 0; a < 3; ++a) {
      const auto& h = tests[a].history;
      const ExplicitHistoryPoint& p = h[std::min(k, h.size() - 1)];
      E += p.stress[a] / p.strain[a] / 3.0;
      for (int b = 0; b < 3; ++b)
        if (b != a) nu -= p.strain[b] / p.strain[a] / 6.0;
      wall += p.wall_seconds;
      steps += std::min<long>(static_cast<long>(k), static_cast<long>(h.size()) - 1) + 1;
    }
    t.E.push_back(E);
    t.nu.push_back(nu);
    t.wall.push_back(wall);
    t.steps.push_back(steps);
  }
  return t;
}

// The explicit path on one cell: the model, the three tension tests, and for each level the first
// measurement from which E and nu stay within it of the static answer of the same cell (an
// oracle stop: the explicit test itself cannot know that moment).
void measure_explicit(const Sample& sample, const std::string& cell, const std::string& rule,
                      std::size_t n, int seed, Measurements& m, PeakMemory& memory) {
  StaticSolverOptions tight;
  tight.tolerance = kStaticReferenceTolerance;
  tight.cases = LoadCases::normal;
  const Homogenization exact = homogenize(sample, tight);
  memory.reset();
  const auto start = Clock::now();
  ExplicitOptions options;
  options.record_history = true;
  ExplicitModel model = build_explicit_model(sample, options);
  const double setup = seconds_since(start);
  const Trajectory t = tension_trajectory(model, options);
  const double peak = memory.bytes();
  std::vector<double> err;
  for (std::size_t k = 0; k < t.E.size(); ++k)
    err.push_back(moduli_error(t.E[k], t.nu[k], exact.isotropic.E, exact.isotropic.nu));
  std::string shown;
  for (double level : {1e-2, 1e-3, 1e-4}) {
    const long first = settled_within(err, level);
    char text[96];
    if (first < 0) {
      std::snprintf(text, sizeof text, "%s %s N=%zu seed %d: never within %.0e", cell.c_str(),
                    rule.c_str(), n, seed, level);
      m.explicit_not_reached.push_back(text);
      shown += std::string(" ") + text;
      continue;
    }
    Run r;
    r.q[0] = t.E[first];
    r.q[1] = t.nu[first];
    r.seconds = setup + t.wall[first];
    r.iterations = t.steps[first];
    r.peak_rss = peak;
    r.seed = seed;
    m.runs[{cell, "explicit", rule, n, level}].push_back(r);
    std::snprintf(text, sizeof text, " %.0e: %.2f s (%ld steps)", level, r.seconds, r.iterations);
    shown += text;
  }
  std::fprintf(stderr, "error bench:   explicit %s%s%s N=%zu seed %d, dt %.3g s:%s\n", cell.c_str(),
               rule.empty() ? "" : " ", rule.c_str(), n, seed, model.time_step.dt, shown.c_str());
}

// Runs `run` (which returns its wall time [s]) once, and again while the runs so far total less
// than 0.1 s (at most 5 runs): the median time of short runs is then robust to scheduling noise.
double timed(const std::function<double()>& run) {
  std::vector<double> t{run()};
  double total = t[0];
  while (total < 0.1 && t.size() < 5) {
    t.push_back(run());
    total += t.back();
  }
  return median(t);
}

struct Reference {
  std::array<double, kQuantities> q{};
  int quantities = 2;
  std::string source;
};

nlohmann::json fit_scaling(const std::vector<std::pair<double, double>>& points) {
  // log t = a + b log N by least squares.
  const double n = static_cast<double>(points.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [N, t] : points) {
    const double x = std::log(N), y = std::log(t);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double a = (sy - b * sx) / n;
  double ss = 0.0;
  for (const auto& [N, t] : points) ss += std::pow(std::log(t) - a - b * std::log(N), 2);
  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& p : points) sizes.push_back(p.first);
  return {{"exponent", b},
          {"seconds_at_20000", std::exp(a + b * std::log(20000.0))},
          {"rms_log_residual", std::sqrt(ss / n)},
          {"sizes", sizes}};
}

std::string first_line_of(const std::string& path, const std::string& key) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  }
  return "";
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  f >> a >> b >> c;
  char text[64];
  std::snprintf(text, sizeof text, "%.2f %.2f %.2f", a, b, c);
  return text;
}

// The bench's grid, normalised: sizes ascending and unique, tolerances loosest first, the rules.
struct BenchGrid {
  std::vector<std::size_t> sizes;           // static path
  std::vector<std::size_t> explicit_sizes;  // explicit path
  std::vector<std::size_t> all_sizes;       // the packings: sizes and explicit_sizes
  std::vector<double> tolerances;
  std::vector<InterfaceRule> rules;
  int seeds = 0;          // the most seeds of any path
  int largest_seeds = 0;  // static seeds at the largest N
  int static_seeds_below = 0;
  int explicit_seeds = 0;

  double tightest() const { return tolerances.back(); }
  std::size_t largest() const { return sizes.back(); }
  int static_seeds(std::size_t n) const {
    return n == largest() ? std::min(largest_seeds, static_seeds_below) : static_seeds_below;
  }
  bool is_static(std::size_t n, int seed) const {
    return seed <= static_seeds(n) && std::find(sizes.begin(), sizes.end(), n) != sizes.end();
  }
  bool is_explicit(std::size_t n, int seed) const {
    return seed <= explicit_seeds &&
           std::find(explicit_sizes.begin(), explicit_sizes.end(), n) != explicit_sizes.end();
  }
};

std::vector<std::size_t> sorted_unique(std::vector<std::size_t> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// The paper's rule, the two half-bond rules and the default of RveRules (what homogenize uses
// when a scene names none), so that --target-error always finds the default.
std::vector<InterfaceRule> bench_rules() {
  std::vector<InterfaceRule> rules;
  for (const std::string& r : {std::string("matrix"), std::string("series"), std::string("split")})
    rules.push_back(interface_rule_from_string(r, "rules"));
  if (std::find(rules.begin(), rules.end(), RveRules{}.interface) == rules.end())
    rules.push_back(RveRules{}.interface);
  return rules;
}

BenchGrid bench_grid(const ErrorBenchOptions& options) {
  if (options.sizes.empty()) throw InputError("--sizes: give at least one particle count");
  if (options.tolerances.empty()) throw InputError("--tolerances: give at least one tolerance");
  if (options.seeds < 1) throw InputError("--seeds must be at least 1");
  if (options.largest_seeds < 1) throw InputError("--largest-seeds must be at least 1");
  BenchGrid g;
  g.sizes = sorted_unique(options.sizes);
  g.tolerances = options.tolerances;
  std::sort(g.tolerances.rbegin(), g.tolerances.rend());  // loosest first, tightest last
  g.explicit_sizes = options.explicit_sizes;
  std::sort(g.explicit_sizes.begin(), g.explicit_sizes.end());
  g.all_sizes = g.sizes;
  g.all_sizes.insert(g.all_sizes.end(), g.explicit_sizes.begin(), g.explicit_sizes.end());
  g.all_sizes = sorted_unique(g.all_sizes);
  g.rules = bench_rules();
  g.seeds = std::max({options.seeds, options.largest_seeds, options.explicit_seeds});
  g.largest_seeds = options.largest_seeds;
  g.static_seeds_below = options.seeds;
  g.explicit_seeds = options.explicit_seeds;
  return g;
}

// What every measurement shares: the grid, the RVE case, the memory probe and the results.
struct Bench {
  const BenchGrid& grid;
  const RveCase& rve;
  PeakMemory& memory;
  Measurements m;
};

// The glass cell on a packing: the scene's matrix phase everywhere, the scene's bonding.
Sample glass_cell(Packing packing, const RveCase& rve) {
  Sample sample;
  sample.phase.assign(packing.x.size(), 0);
  sample.packing = std::move(packing);
  sample.materials = {rve.setup.phases.matrix};
  sample.phase_names = {rve.setup.phases.matrix_name};
  sample.bonding = rve.bonding;
  sample.bonding.interface_rule = InterfaceRule::matrix;
  return sample;
}

// The RVE with interface bonds in series on the glass cell's packing, installed by build_bonds
// from the phase of each sphere centre (`split` needs the inclusion geometry, which only the RVE
// builder has).
Sample series_rve_cell(const Sample& glass, const RveCase& rve) {
  Sample two = glass;
  const Inclusions inc = place_inclusions(two.packing.cell, rve.setup.spec);
  for (std::size_t p = 0; p < two.phase.size(); ++p)
    two.phase[p] = inside_inclusion(two.packing.cell, inc, two.packing.x[p]) ? 1 : 0;
  two.materials = {rve.setup.phases.matrix, rve.setup.phases.inclusion};
  two.phase_names = {rve.setup.phases.matrix_name, rve.setup.phases.inclusion_name};
  two.bonding.interface_rule = InterfaceRule::series;
  return two;
}

// The glass cell on the static path at every tolerance; E and nu need the normal load cases
// only. The network (bonds, topology, operator) is built once, as an evaluator keeps it; each
// run's time is that build plus its own solve (the median of repeated solves), the time of a
// whole run. Its peak memory is that of the solve with the network resident. @returns the
// summed run times [s].
double measure_glass_static(const Sample& sample, std::size_t n, int seed, Bench& b) {
  b.memory.reset();
  const StaticNetwork network(sample);
  double total = 0.0;
  for (double tol : b.grid.tolerances) {
    StaticSolverOptions solver;
    solver.tolerance = tol;
    solver.cases = LoadCases::normal;
    b.memory.reset();
    Homogenization h;
    Run r;
    const double solve = timed([&] {
      h = network.homogenize(solver);
      return h.seconds_solve;
    });
    r.seconds = h.seconds_bonding + h.seconds_setup + solve;
    r.peak_rss = b.memory.bytes();
    r.q[0] = h.isotropic.E;
    r.q[1] = h.isotropic.nu;
    r.iterations = h.solution.iterations;
    r.seed = seed;
    total += r.seconds;
    b.m.runs[{"glass", "static", "", n, tol}].push_back(r);
  }
  return total;
}

// The RVE on the static path: the one-phase bonds once (as `dempc homogenize` does), then every
// rule and tolerance on them; their time is part of every run's. @returns the summed run times.
double measure_rve_static(const Sample& glass, std::size_t n, int seed, Bench& b) {
  const RveSetup& setup = b.rve.setup;
  b.memory.reset();
  const auto start = Clock::now();
  const std::vector<Bond> base =
      build_bonds(glass.packing, glass.phase, {setup.phases.matrix}, glass.bonding);
  const double bonding = seconds_since(start);
  const double base_peak = b.memory.bytes();
  double total = 0.0;
  for (InterfaceRule rule : b.grid.rules) {
    for (double tol : b.grid.tolerances) {
      RveOptions ro = setup.options;
      ro.rules.interface = rule;
      ro.solver.tolerance = tol;
      ro.solver.cases = LoadCases::all;
      ro.free_boundary = false;
      b.memory.reset();
      RveResult res;
      Run r;
      r.seconds = timed([&] {
        res = analyse_rve(glass.packing, base, setup.spec, setup.phases, ro);
        return bonding + res.seconds;
      });
      const Eigen::Vector3d c = cubic_means(res.periodic.solution.C);
      r.quantities = 5;
      r.q = {res.periodic.isotropic.E, res.periodic.isotropic.nu, c[0], c[1], c[2]};
      r.iterations = res.periodic.solution.iterations;
      r.peak_rss = std::max(base_peak, b.memory.bytes());
      r.seed = seed;
      total += r.seconds;
      b.m.runs[{"ga_50", "static", to_string(rule), n, tol}].push_back(r);
    }
  }
  return total;
}

// One packing (N, seed) that some path of the grid measures: the bench's unit of work.
struct PackingItem {
  std::size_t particles;
  int seed;
};

// The packings in the order of a serial run: seed by seed, N ascending.
std::vector<PackingItem> packing_items(const BenchGrid& grid) {
  std::vector<PackingItem> items;
  for (int seed = 1; seed <= grid.seeds; ++seed)
    for (std::size_t n : grid.all_sizes)
      if (grid.is_static(n, seed) || grid.is_explicit(n, seed)) items.push_back({n, seed});
  return items;
}

// Every path the grid asks of the packing (n, seed), with a progress line after the static ones.
void measure_packing(std::size_t n, int seed, Clock::time_point bench_start, Bench& b) {
  const bool is_static = b.grid.is_static(n, seed);
  const bool is_explicit = b.grid.is_explicit(n, seed);
  PackingSpec spec;
  spec.particles = n;
  spec.seed = static_cast<std::uint64_t>(seed);
  const auto start = Clock::now();
  Packing generated = generate_packing(spec);
  const double packing = seconds_since(start);
  if (is_static) b.m.packing_seconds[n].push_back(packing);
  const Sample glass = glass_cell(std::move(generated), b.rve);
  const double glass_s = is_static ? measure_glass_static(glass, n, seed, b) : 0.0;
  const double rve_s = is_static ? measure_rve_static(glass, n, seed, b) : 0.0;
  const std::size_t tolerances = is_static ? b.grid.tolerances.size() : 0;
  std::fprintf(stderr,
               "error bench: seed %d/%d N=%zu: packing %.2f s, glass %zu tolerances %.2f s, "
               "RVE %zu rules x %zu tolerances %.2f s (%.0f s elapsed)\n",
               seed, b.grid.seeds, n, packing, tolerances, glass_s,
               is_static ? b.grid.rules.size() : 0, tolerances, rve_s, seconds_since(bench_start));
  if (is_explicit) {
    measure_explicit(glass, "glass", "", n, seed, b.m, b.memory);
    measure_explicit(series_rve_cell(glass, b.rve), "ga_50", "series", n, seed, b.m, b.memory);
  }
}

// The exact text of one packing's measurements, for the rank farm (JSON numbers round-trip).
std::string measurements_text(const Measurements& m) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& [key, list] : m.runs) {
    nlohmann::json seeds = nlohmann::json::array();
    for (const Run& r : list) {
      seeds.push_back({{"q", r.q},
                       {"quantities", r.quantities},
                       {"seconds", r.seconds},
                       {"iterations", r.iterations},
                       {"peak_rss", r.peak_rss},
                       {"seed", r.seed}});
    }
    runs.push_back({{"cell", key.cell},
                    {"path", key.path},
                    {"rule", key.rule},
                    {"particles", key.particles},
                    {"tolerance", key.tolerance},
                    {"runs", seeds}});
  }
  nlohmann::json packing = nlohmann::json::array();
  for (const auto& [n, seconds] : m.packing_seconds)
    packing.push_back({{"particles", n}, {"seconds", seconds}});
  return nlohmann::json{{"runs", runs},
                        {"packing_seconds", packing},
                        {"explicit_not_reached", m.explicit_not_reached}}
      .dump();
}

// Appends the measurements of measurements_text() to `m`. Taken in item order, every list comes
// out in the order a serial run appends to it.
void add_measurements(const std::string& text, Measurements& m) {
  const nlohmann::json j = nlohmann::json::parse(text);
  for (const nlohmann::json& setting : j.at("runs")) {
    std::vector<Run>& list =
        m.runs[{setting.at("cell").get<std::string>(), setting.at("path").get<std::string>(),
                setting.at("rule").get<std::string>(), setting.at("particles").get<std::size_t>(),
                setting.at("tolerance").get<double>()}];
    for (const nlohmann::json& s : setting.at("runs")) {
      Run r;
      r.q = s.at("q").get<std::array<double, kQuantities>>();
      r.quantities = s.at("quantities").get<int>();
      r.seconds = s.at("seconds").get<double>();
      r.iterations = s.at("iterations").get<long>();
      r.peak_rss = s.at("peak_rss").get<double>();
      r.seed = s.at("seed").get<int>();
      list.push_back(r);
    }
  }
  for (const nlohmann::json& p : j.at("packing_seconds")) {
    std::vector<double>& list = m.packing_seconds[p.at("particles").get<std::size_t>()];
    for (const nlohmann::json& t : p.at("seconds")) list.push_back(t.get<double>());
  }
  for (const nlohmann::json& line : j.at("explicit_not_reached"))
    m.explicit_not_reached.push_back(line.get<std::string>());
}

// Every packing of the grid measured. Under mpirun the ranks share the packings (farm::map,
// round-robin) and every rank gets all the measurements in item order: the rows are those of a
// serial run but for the times and peak memory, each measured on the rank that ran the packing.
Measurements measure_all(const BenchGrid& grid, const RveCase& rve, PeakMemory& memory,
                         Clock::time_point bench_start) {
  const std::vector<PackingItem> items = packing_items(grid);
  const std::vector<std::string> parts =
      farm::map(items.size(), [&](const std::vector<std::size_t>& share) {
        std::vector<std::string> texts;
        for (std::size_t i : share) {
          Bench b{grid, rve, memory, {}};
          measure_packing(items[i].particles, items[i].seed, bench_start, b);
          texts.push_back(measurements_text(b.m));
        }
        return texts;
      });
  Measurements m;
  for (const std::string& part : parts) add_measurements(part, m);
  return m;
}

// Glass: the mean over seeds at the largest N and tightest tolerance.
Reference glass_reference(const Measurements& m, const BenchGrid& grid) {
  const auto& best = m.runs.at({"glass", "static", "", grid.largest(), grid.tightest()});
  Reference g;
  for (const Run& r : best) {
    g.q[0] += r.q[0] / best.size();
    g.q[1] += r.q[1] / best.size();
  }
  char text[200];
  std::snprintf(text, sizeof text,
                "mean over %zu seeds of the static answer at the largest N (%zu) and the "
                "tightest tolerance (%.0e)",
                best.size(), grid.largest(), grid.tightest());
  g.source = text;
  return g;
}

// RVE: the continuum tensor of the same cell.
Reference rve_reference(const RveCase& rve) {
  Reference c;
  c.quantities = 5;
  c.q = {rve.continuum_lab.E, rve.continuum_lab.nu, rve.continuum[0], rve.continuum[1],
         rve.continuum[2]};
  c.source = "continuum (FFT) tensor of the same FCC cell, " + rve.reference_source +
             "; E, nu: the lab-test means of that cubic tensor";
  return c;
}

std::pair<double, double> mean_and_sample_std(const std::vector<double>& x) {
  double mean = 0.0, ss = 0.0;
  for (double a : x) mean += a / x.size();
  for (double a : x) ss += (a - mean) * (a - mean);
  return {mean, x.size() > 1 ? std::sqrt(ss / (x.size() - 1)) : 0.0};
}

// One row: per quantity the values and errors against the reference over the seeds, the worst
// errors, the median times and iterations, and for the static path the solver error.
struct RowErrors {
  nlohmann::json values, errors;  // per quantity: mean and std (errors: also worst)
  double error = 0.0;             // worst over seeds, E and nu
  double error_all = 0.0;         // worst over seeds, all quantities compared
};

// The first `nq` quantities of the runs over the seeds, against the reference.
RowErrors row_errors(const std::vector<Run>& runs, const Reference& ref, int nq) {
  RowErrors r;
  for (int q = 0; q < nq; ++q) {
    std::vector<double> v, e;
    for (const Run& r : runs) {
      v.push_back(r.q[q]);
      e.push_back(r.q[q] / ref.q[q] - 1.0);
    }
    double worst = 0.0;
    for (double a : e) worst = std::max(worst, std::abs(a));
    const auto [vm, vs] = mean_and_sample_std(v);
    const auto [em, es] = mean_and_sample_std(e);
    r.values[kQuantityName[q]] = {{"mean", vm}, {"std", vs}};
    r.errors[kQuantityName[q]] = {{"mean", em}, {"std", es}, {"worst", worst}};
    if (q < 2) r.error = std::max(r.error, worst);
    r.error_all = std::max(r.error_all, worst);
  }
  return r;
}

// The digits the tolerance buys on its own: the worst change against the same packings at the
// tightest tolerance.
double solver_error(const std::vector<Run>& runs, const std::vector<Run>& tight, int nq) {
  double e = 0.0;
  for (std::size_t s = 0; s < runs.size(); ++s)
    for (int q = 0; q < nq; ++q) e = std::max(e, std::abs(runs[s].q[q] / tight[s].q[q] - 1.0));
  return e;
}

nlohmann::json setting_row(const SettingKey& key, const std::vector<Run>& runs,
                           const Reference& ref, bool is_reference, const Measurements& m,
                           double tightest) {
  const int nq = std::min(ref.quantities, runs.front().quantities);
  const RowErrors e = row_errors(runs, ref, nq);
  nlohmann::json quantity_list = nlohmann::json::array();
  for (int q = 0; q < nq; ++q) quantity_list.push_back(kQuantityName[q]);
  std::vector<double> seconds, iterations;
  double peak = 0.0;
  nlohmann::json seed_list = nlohmann::json::array();
  for (const Run& r : runs) {
    seconds.push_back(r.seconds);
    iterations.push_back(static_cast<double>(r.iterations));
    peak = std::max(peak, r.peak_rss);
    seed_list.push_back(r.seed);
  }
  nlohmann::json row = {
      {"cell", key.cell},
      {"path", key.path},
      {"rule", key.rule},
      {"particles", key.particles},
      {"tolerance", key.tolerance},
      {"seeds", runs.size()},
      {"seed_list", seed_list},
      {"is_reference", is_reference},
      {"quantities", quantity_list},
      {"error", e.error},
      // Not measured when the row lacks some of the reference's quantities.
      {"error_all", nq < ref.quantities ? nlohmann::json(nullptr) : nlohmann::json(e.error_all)},
      {"values", e.values},
      {"errors", e.errors},
      {"seconds", median(seconds)},
      {"seconds_min", *std::min_element(seconds.begin(), seconds.end())},
      {"seconds_max", *std::max_element(seconds.begin(), seconds.end())},
      {key.path == "static" ? "iterations" : "steps", median(iterations)},
      {"peak_rss_bytes", peak}};
  if (key.path == "static") {
    const auto& tight = m.runs.at({key.cell, key.path, key.rule, key.particles, tightest});
    row["solver_error"] = solver_error(runs, tight, nq);
    row["packing_seconds"] = median(m.packing_seconds.at(key.particles));
  }
  return row;
}

nlohmann::json setting_rows(const Measurements& m, const std::map<std::string, Reference>& refs,
                            const BenchGrid& grid) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [key, runs] : m.runs) {
    // The glass cell at the reference N is measured against its own mean.
    const bool is_reference = key.cell == "glass" && key.particles == grid.largest();
    rows.push_back(setting_row(key, runs, refs.at(key.cell), is_reference, m, grid.tightest()));
  }
  return rows;
}

// Scaling of the median wall time with N, per method and tolerance (log-log least squares over
// the measured sizes).
nlohmann::json time_scaling(const ErrorBenchTable& table) {
  nlohmann::json scaling = nlohmann::json::array();
  std::map<std::tuple<std::string, std::string, std::string, double>,
           std::vector<std::pair<double, double>>>
      series;
  for (const ErrorBenchSetting& s : table.settings)
    series[{s.cell, s.path, s.rule, s.tolerance}].push_back(
        {static_cast<double>(s.particles), s.seconds});
  for (const auto& [k, points] : series) {
    if (points.size() < 2) continue;
    nlohmann::json f = fit_scaling(points);
    f["cell"] = std::get<0>(k);
    f["path"] = std::get<1>(k);
    f["rule"] = std::get<2>(k);
    f["tolerance"] = std::get<3>(k);
    scaling.push_back(f);
  }
  return scaling;
}

// Scaling of the packing generation with N; null with fewer than two sizes.
nlohmann::json packing_scaling(const Measurements& m) {
  if (m.packing_seconds.size() < 2) return nullptr;
  std::vector<std::pair<double, double>> points;
  for (const auto& [n, t] : m.packing_seconds)
    points.push_back({static_cast<double>(n), median(t)});
  return fit_scaling(points);
}

// One key point: the cheapest setting of `f` reaching `target` in `measure` (or the most
// accurate one, when none does).
nlohmann::json key_point(const ErrorBenchTable& table, const SettingFilter& f, ErrorMeasure measure,
                         double target) {
  const Recommendation r = recommend(table, target, f, measure);
  const ErrorBenchSetting& s = r.is_found ? r.setting : r.best;
  return {{"cell", f.cell},
          {"path", f.path.empty() ? "any" : f.path},
          {"rule", f.rule.empty() ? "any" : f.rule},
          {"measure", measure == ErrorMeasure::all ? "E, nu, C11, C12, C44" : "E and nu"},
          {"target", target},
          {"reached", r.is_found},
          {"setting",
           {{"path", s.path},
            {"rule", s.rule},
            {"particles", s.particles},
            {"tolerance", s.tolerance},
            {"error", measure == ErrorMeasure::all ? s.error_all : s.error},
            {"seconds", s.seconds}}},
          {"line", "[" + f.cell + ", " + (f.path.empty() ? "any path" : f.path) +
                       (f.rule.empty() ? "" : ", " + f.rule) + "] " + r.line}};
}

// Key points: the cheapest setting reaching 1 % and 0.1 %, per cell and method and overall.
nlohmann::json key_points(const ErrorBenchTable& table, const std::vector<InterfaceRule>& rules) {
  std::vector<SettingFilter> filters = {
      {"glass", "", ""}, {"glass", "static", ""}, {"glass", "explicit", ""}, {"ga_50", "", ""}};
  for (InterfaceRule rule : rules) filters.push_back({"ga_50", "static", to_string(rule)});
  filters.push_back({"ga_50", "explicit", "series"});
  nlohmann::json points = nlohmann::json::array();
  for (const SettingFilter& f : filters) {
    const bool any =
        std::any_of(table.settings.begin(), table.settings.end(), [&](const ErrorBenchSetting& s) {
          return s.cell == f.cell && (f.path.empty() || s.path == f.path) &&
                 (f.rule.empty() || s.rule == f.rule);
        });
    if (!any) continue;
    for (ErrorMeasure measure : {ErrorMeasure::E_nu, ErrorMeasure::all}) {
      if (measure == ErrorMeasure::all && (f.cell == "glass" || f.path == "explicit")) continue;
      for (double target : {1e-2, 1e-3}) points.push_back(key_point(table, f, measure, target));
    }
  }
  return points;
}

std::string machine_description(const std::string& load_start) {
  char machine[400];
  std::snprintf(machine, sizeof machine,
                "%u cores (%s), %d OpenMP threads, load average %s at "
                "the start and %s at the end (shared machine)",
                std::thread::hardware_concurrency(),
                first_line_of("/proc/cpuinfo", "model name").c_str(), max_threads(),
                load_start.c_str(), load_average().c_str());
  if (farm::size() == 1) return machine;
  // The ranks ran their packings side by side: on one machine they shared its cores.
  return std::string(machine) + "; " + std::to_string(farm::size()) +
         " MPI ranks (each with these threads) ran the packings side by side: a time or peak "
         "memory is that of the rank that ran its packing (the load above is rank 0's)";
}

nlohmann::json references_json(const Reference& glass, const Reference& rve) {
  return {{"glass", {{"E", glass.q[0]}, {"nu", glass.q[1]}, {"source", glass.source}}},
          {"ga_50",
           {{"E", rve.q[0]},
            {"nu", rve.q[1]},
            {"C11", rve.q[2]},
            {"C12", rve.q[3]},
            {"C44", rve.q[4]},
            {"source", rve.source}}}};
}

nlohmann::json cell_descriptions(const RveCase& rve, const std::string& scene) {
  return {
      {"glass", "one-phase periodic cell of the scene's matrix phase (" +
                    rve.setup.phases.matrix_name +
                    ", local parameters from the scene's calibration table), random packing "
                    "(PackingSpec defaults, seeds 1..), gap ratio " +
                    std::to_string(rve.bonding.gap_ratio) + " of the mean radius"},
      {"ga_50", "the scene's two-phase RVE (" + scene + ": " + to_string(rve.setup.spec.layout) +
                    " inclusions of " + rve.setup.phases.inclusion_name + ", geometric fraction " +
                    std::to_string(rve.setup.spec.fraction) +
                    ") on the same packings, phases from its calibration table"}};
}

// What each field of a row means.
nlohmann::json definitions(bool is_memory_per_setting) {
  return {
      {"E, nu",
       "lab-test means: E = mean of the three E_i (uniaxial stress along i, lateral "
       "stresses free), nu = mean of the six nu_ij = -eps_j/eps_i"},
      {"C11, C12, C44", "cubic means of the 6x6 C (RVE only)"},
      {"errors",
       "per seed, value / reference - 1; per row mean and sample std over the seeds and worst = "
       "max |.| over the seeds"},
      {"error", "max over the seeds of max(|E error|, |nu error|) [-]"},
      {"error_all",
       "the same over the row's quantities: E, nu, C11, C12, C44 for the static "
       "RVE; E, nu (= error) for the glass cell and the explicit path (tension "
       "tests only)"},
      {"solver_error",
       "static: max over seeds and quantities of |value / value at the tightest tolerance on "
       "the same packing - 1|: the error due to the solver tolerance alone"},
      {"tolerance",
       "static: StaticSolverOptions::tolerance (estimated relative error of the diagonal of "
       "C); explicit: the level within which E and nu of the explicit tests stay of the "
       "static answer of the same cell (tolerance 1e-10) from that moment on (an oracle "
       "stop)"},
      {"seconds",
       "median over the seeds of the wall time of one run from a packing in memory, packing "
       "generation excluded (packing_seconds, on its own; `dempc pack` saves packings). Glass "
       "static: bonding + operator set-up + solve of the 3 normal load cases (E, nu). RVE "
       "static: one-phase bonding + RVE network + set-up + solve of all 6 load cases. "
       "Explicit: model set-up (bonds, masses, time step) + the three servo-controlled tension "
       "tests (x, y, z; PFC local damping 0.7, density scaling) up to the stop"},
      {"is_reference",
       "true for the glass rows at the reference N: their error is only the seed scatter "
       "about their own mean; never recommended (run --large to measure 68000 against "
       "200000)"},
      {"peak_rss_bytes",
       is_memory_per_setting
           ? "max over the seeds of the peak resident set size during the run (VmHWM, reset "
             "before each run; includes the process's baseline and the packing)"
           : "process peak so far (the per-run reset was refused)"},
      {"scaling",
       "log-log least-squares fit seconds = a N^exponent over the sizes of a "
       "method at one tolerance"}};
}

}  // namespace

nlohmann::json run_error_bench(const ErrorBenchOptions& options) {
  const BenchGrid grid = bench_grid(options);
  const auto bench_start = Clock::now();
  const std::string load_start = load_average();
  const RveCase rve = load_rve_case(options.scene);
  PeakMemory memory;
  const Measurements m = measure_all(grid, rve, memory, bench_start);

  const std::map<std::string, Reference> refs = {{"glass", glass_reference(m, grid)},
                                                 {"ga_50", rve_reference(rve)}};
  const nlohmann::json rows = setting_rows(m, refs, grid);
  const ErrorBenchTable table = error_bench_table(
      {{"format", "dempc-error-bench"}, {"version", 1}, {"settings", rows}}, "this run");
  nlohmann::json machine = {{"description", machine_description(load_start)},
                            {"cores", std::thread::hardware_concurrency()},
                            {"threads", max_threads()}};
  if (farm::size() > 1) machine["ranks"] = farm::size();  // mpirun: the packings were shared
  return {{"format", "dempc-error-bench"},
          {"version", 1},
          {"units", "SI: moduli Pa, times s, memory bytes; errors relative [-]"},
          {"command", options.command},
          {"date", utc_now()},
          {"machine", machine},
          {"wall_seconds", seconds_since(bench_start)},
          {"options",
           {{"sizes", grid.sizes},
            {"seeds", options.seeds},
            {"largest_seeds", options.largest_seeds},
            {"tolerances", grid.tolerances},
            {"explicit_sizes", grid.explicit_sizes},
            {"explicit_seeds", options.explicit_seeds},
            {"scene", options.scene}}},
          {"cells", cell_descriptions(rve, options.scene)},
          {"definitions", definitions(memory.is_per_setting())},
          {"references", references_json(refs.at("glass"), refs.at("ga_50"))},
          {"settings", rows},
          {"scaling", time_scaling(table)},
          {"packing_scaling", packing_scaling(m)},
          {"key_points", key_points(table, grid.rules)},
          {"explicit_not_reached", m.explicit_not_reached}};
}

void write_error_bench_csv(const nlohmann::json& doc, const std::string& path) {
  std::string text =
      "cell,path,rule,particles,tolerance,seeds,error,error_all,E_error_mean,E_error_std,"
      "nu_error_mean,nu_error_std,C11_error_mean,C12_error_mean,C44_error_mean,solver_error,"
      "seconds,seconds_min,seconds_max,iterations_or_steps,peak_rss_bytes,packing_seconds\n";
  for (const auto& r : doc.at("settings")) {
    const auto& e = r.at("errors");
    const auto err = [&](const char* q, const char* stat) {
      return e.contains(q) ? std::to_string(e.at(q).at(stat).get<double>()) : std::string();
    };
    char num[64];
    const auto g = [&](double v) {
      std::snprintf(num, sizeof num, "%.6g", v);
      return std::string(num);
    };
    text += r.at("cell").get<std::string>() + "," + r.at("path").get<std::string>() + "," +
            r.at("rule").get<std::string>() + "," + std::to_string(r.at("particles").get<long>()) +
            "," + g(r.at("tolerance").get<double>()) + "," +
            std::to_string(r.at("seeds").get<int>()) + "," + g(r.at("error").get<double>()) + "," +
            (r.at("error_all").is_null() ? "" : g(r.at("error_all").get<double>())) + "," +
            err("E", "mean") + "," + err("E", "std") + "," + err("nu", "mean") + "," +
            err("nu", "std") + "," + err("C11", "mean") + "," + err("C12", "mean") + "," +
            err("C44", "mean") + "," +
            (r.contains("solver_error") ? g(r.at("solver_error").get<double>()) : "") + "," +
            g(r.at("seconds").get<double>()) + "," + g(r.at("seconds_min").get<double>()) + "," +
            g(r.at("seconds_max").get<double>()) + "," +
            g(r.contains("iterations") ? r.at("iterations").get<double>()
                                       : r.at("steps").get<double>()) +
            "," + g(r.at("peak_rss_bytes").get<double>()) + "," +
            (r.contains("packing_seconds") ? g(r.at("packing_seconds").get<double>()) : "") + "\n";
  }
  write_file_atomically(path, text);
}

std::string write_error_bench_plot(const nlohmann::json& doc, const std::string& svg_path) {
  namespace fs = std::filesystem;
  const fs::path svg(svg_path);
  const fs::path dir = svg.has_parent_path() ? svg.parent_path() : fs::path(".");
  const std::string stem = svg.stem().string();
  // One data block per (cell, method): every setting, then its front (the least error reached
  // for each time: settings sorted by time, kept when more accurate than every cheaper one).
  struct Point {
    double seconds, error;
    std::string label;
  };
  std::map<std::pair<std::string, std::string>, std::vector<Point>> methods;
  for (const auto& r : doc.at("settings")) {
    // Rows measured against their own mean (the glass reference N) would show only seed scatter.
    if (r.value("is_reference", false)) continue;
    const std::string path = r.at("path"), rule = r.at("rule");
    const std::string method = rule.empty() ? path : path + ", " + rule + " rule";
    char label[64];
    std::snprintf(label, sizeof label, "N=%ld/tol=%.0e", r.at("particles").get<long>(),
                  r.at("tolerance").get<double>());
    methods[{r.at("cell"), method}].push_back(
        {r.at("seconds").get<double>(), std::max(1e-7, r.at("error").get<double>()), label});
  }
  std::ostringstream data;
  data << "# dempc bench --error: wall time [s] (median over seeds, packing excluded) and error "
          "[%] (worst over seeds of the E and nu errors against the reference)\n";
  struct Block {
    std::string cell, method;
    int index;
  };
  std::vector<Block> blocks;
  int index = 0;
  for (auto& [key, points] : methods) {
    std::sort(points.begin(), points.end(),
              [](const Point& a, const Point& b) { return a.seconds < b.seconds; });
    data << "# " << key.first << ": " << key.second << " (all settings)\n";
    for (const Point& p : points)
      data << p.seconds << " " << 100.0 * p.error << " " << p.label << "\n";
    data << "\n\n# " << key.first << ": " << key.second << " (front)\n";
    double best = INFINITY;
    for (const Point& p : points) {
      if (p.error < best) {
        best = p.error;
        data << p.seconds << " " << 100.0 * p.error << " " << p.label << "\n";
      }
    }
    data << "\n\n";
    blocks.push_back({key.first, key.second, index});
    index += 2;
  }
  const std::string base = (dir / stem).string();
  write_file_atomically(base + ".dat", data.str());

  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};
  std::ostringstream gp;
  gp << "# Generated by dempc bench --error: time against error, one curve per method.\n"
     << "set terminal svg size 1200,560 dynamic enhanced font 'sans,13'\n"
     << "set output '" << stem << ".svg'\n"
     << "set logscale xy\nset grid\nset key top right box opaque font ',11'\n"
     << "set xlabel 'wall time of one run [s] (median over seeds, packing excluded)'\n"
     << "set ylabel 'error of E and nu [%] (worst over seeds)'\n"
     << "set multiplot layout 1,2\n";
  for (const std::string cell : {"glass", "ga_50"}) {
    const bool is_glass = cell == "glass";
    gp << "set title '"
       << (is_glass ? "glass cell (reference: largest N, tightest tolerance, seed mean; "
                      "largest N not drawn)"
                    : "50 % G/A FCC RVE (reference: continuum FFT tensor)")
       << "'\nplot ";
    int c = 0;
    bool first = true;
    for (const Block& b : blocks) {
      if (b.cell != cell) continue;
      const char* colour = colours[c++ % 6];
      if (!first) gp << ", \\\n     ";
      first = false;
      gp << "'" << stem << ".dat' index " << b.index
         << " using 1:2 with points pt 7 ps 0.5 lc rgb '" << colour << "' notitle, \\\n     '"
         << stem << ".dat' index " << b.index + 1
         << " using 1:2 with linespoints lw 2 pt 7 ps 0.9 lc rgb '" << colour << "' title '"
         << b.method << "'";
    }
    gp << ", \\\n     1 with lines dt 2 lw 1 lc rgb '#888888' title '1 %', 0.1 with lines dt 3 "
          "lw 1 lc rgb '#888888' title '0.1 %'\n";
  }
  gp << "unset multiplot\n";
  write_file_atomically(base + ".gp", gp.str());
  if (!have_gnuplot()) return "";
  const std::string command =
      "cd '" + dir.string() + "' && gnuplot '" + stem + ".gp' > /dev/null 2>&1";
  if (std::system(command.c_str()) != 0) return "";
  return fs::exists(svg_path) ? svg_path : "";
}

void print_error_bench_summary(const nlohmann::json& doc, std::ostream& os) {
  os << "Run time against error (" << doc.at("machine").at("description").get<std::string>()
     << ")\nerror = worst over seeds of |value/reference - 1|; time = median wall of one run, "
        "packing excluded\n";
  for (const auto& [cell, ref] : doc.at("references").items()) {
    os << "reference " << cell << ": " << ref.at("source").get<std::string>() << "\n";
  }
  os << "\nKey points (cheapest measured setting per target):\n";
  for (const auto& k : doc.at("key_points")) os << "  " << k.at("line").get<std::string>() << "\n";
  os << "\nScaling of the wall time with N (exponent b of a N^b):\n";
  for (const auto& s : doc.at("scaling")) {
    const double tol = s.at("tolerance");
    // The static rows at the default tolerance and at 1e-8 stand for the rest.
    const double default_tolerance = StaticSolverOptions{}.tolerance;
    if (s.at("path") == "static" && std::abs(tol - default_tolerance) > 1e-12 &&
        std::abs(tol - 1e-8) > 1e-12)
      continue;
    char line[200];
    std::snprintf(line, sizeof line, "  %-6s %-8s %-7s tolerance %.0e: b = %.3f (%.3g s at 20k)\n",
                  s.at("cell").get<std::string>().c_str(), s.at("path").get<std::string>().c_str(),
                  s.at("rule").get<std::string>().c_str(), tol, s.at("exponent").get<double>(),
                  s.at("seconds_at_20000").get<double>());
    os << line;
  }
  if (!doc.at("packing_scaling").is_null()) {
    char line[120];
    std::snprintf(line, sizeof line, "  packing generation: b = %.3f (%.3g s at 20k)\n",
                  doc.at("packing_scaling").at("exponent").get<double>(),
                  doc.at("packing_scaling").at("seconds_at_20000").get<double>());
    os << line;
  }
}

}  // namespace dem::app
