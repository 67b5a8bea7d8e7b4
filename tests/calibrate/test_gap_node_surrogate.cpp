// Gap-node surrogate: at its nodes it predicts fresh DEM runs within its leave-one-out error,
// it refuses gaps between nodes, round-trips through its file, and batch free gaps pick nodes.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "calibrate/batch_design.hpp"
#include "calibrate/gap_node_design.hpp"
#include "calibrate/phase_surrogate.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"
#include "surrogate/model_io.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::homogenize_test_packing;
using dem::calibrate::testing::ScratchFolder;
using dem::calibrate::testing::test_packing;

namespace {

// The wide box on the 1500-sphere test cell (below gap 0.1 it leaves spheres floating).
SurrogateDesign node_design() {
  SurrogateDesign d;
  d.K_min = 0.2;
  d.K_max = 1e4;
  d.gap_min = 0.1;
  d.gap_max = 1.0;
  d.gap_nodes = 5;
  d.node_K_samples = 17;
  d.max_degree = 12;
  return d;
}

const PhaseSurrogate& node_surrogate() {
  static const PhaseSurrogate s = [] {
    EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
    return build_phase_surrogate(pool, node_design());
  }();
  return s;
}

PhaseTarget free_phase(const std::string& name, double E, double nu) {
  PhaseTarget p;
  p.target = {name, E, nu};
  p.is_free_gap = true;
  return p;
}

}  // namespace

TEST_CASE("Gap nodes are denser at small gaps and include the ends and the default gap",
          "[calibrate][surrogate][nodes]") {
  SurrogateDesign d = node_design();
  d.gap_min = 0.05;
  d.gap_nodes = 24;
  const std::vector<double> g = gap_node_values(d);
  REQUIRE(g.size() == 24);
  CHECK(g.front() == 0.05);
  CHECK(g.back() == 1.0);
  CHECK(std::count(g.begin(), g.end(), 0.4) == 1);
  for (std::size_t i = 2; i < g.size(); ++i) {
    CHECK(g[i] - g[i - 1] > g[1] - g[0]);  // spacings grow with the gap
  }
  const std::vector<double> K = node_K_values(d);
  CHECK(K.front() == 0.2);
  CHECK(K.back() == 1e4);
  d.node_gap = 1.5;
  CHECK_THROWS_WITH(gap_node_values(d), Catch::Contains("node_gap"));
  d = node_design();
  d.node_K_samples = 3;
  EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 1);
  CHECK_THROWS_WITH(build_phase_surrogate(pool, d), Catch::Contains("node_K_samples"));
}

TEST_CASE("At its nodes the gap-node surrogate predicts fresh DEM runs within its CV error",
          "[calibrate][surrogate][nodes]") {
  const PhaseSurrogate& s = node_surrogate();
  REQUIRE(s.has_gap_nodes());
  const std::vector<double> nodes = s.gap_nodes();
  REQUIRE(nodes.size() == 5);
  CHECK(std::count(nodes.begin(), nodes.end(), 0.4) == 1);
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& report = s.node_model().model(i).report().outputs;
    // K* between the Chebyshev samples of every node.
    for (const double K : {0.37, 150.0}) {
      EvaluationPoint p;
      p.material = {kTrialModulus, K, 1.0};
      p.gap_ratio = nodes[i];
      p.cases = dem::LoadCases::all;
      const Evaluation e = evaluator.evaluate(p);
      const SurrogatePrediction q = s.predict(K, nodes[i]);
      INFO("gap " << nodes[i] << ", K* " << K << ": DEM nu " << e.nu << ", surrogate " << q.nu
                  << "; CV max nu " << report[0].cv_max_abs_error);
      CHECK(std::abs(q.nu - e.nu) <= 2.0 * report[0].cv_max_abs_error);
      CHECK(std::abs(std::log(q.E_ratio) - std::log(e.E / kTrialModulus)) <=
            2.0 * report[1].cv_max_abs_error);
      CHECK(std::abs(q.coordination - e.coordination) <= 1e-9 * e.coordination);
    }
  }
  // The wide box's targets (set for the 20k cell) are met on this cell too.
  CHECK(s.cv_max_error(0) <= 5e-4);
  CHECK(s.cv_max_error(1) <= 3e-3);
  // Over the box nu spans an auxetic value and more than zirconia's 0.31.
  const dem::surrogate::OutputRange range = s.nu_range();
  CHECK(range.min < -0.05);
  CHECK(range.max > 0.31);
}

TEST_CASE("The gap-node surrogate refuses gaps between its nodes",
          "[calibrate][surrogate][nodes]") {
  const PhaseSurrogate& s = node_surrogate();
  CHECK(s.is_inside(5.0, 0.4));
  CHECK_FALSE(s.is_inside(5.0, 0.41));
  CHECK_FALSE(s.is_inside(2e4, 0.4));
  CHECK_THROWS_AS(s.predict(5.0, 0.41), dem::surrogate::OffNode);
  CHECK_THROWS_WITH(s.predict(5.0, 0.41), Catch::Contains("not a node"));
  CHECK_THROWS_AS(s.predict(2e4, 0.4), dem::surrogate::OutOfDomain);
  CHECK_THROWS_AS(invert_nu(s, 0.2, 0.41), dem::surrogate::OffNode);
  CHECK_THROWS_AS(s.model(), std::logic_error);
}

TEST_CASE("A saved gap-node surrogate loads with identical predictions; bad kinds are refused",
          "[calibrate][surrogate][nodes][errors]") {
  ScratchFolder folder;
  const std::string path = folder.file("nodes.json");
  save_phase_surrogate(node_surrogate(), path);
  const PhaseSurrogate loaded = load_phase_surrogate(path);
  REQUIRE(loaded.has_gap_nodes());
  CHECK(loaded.gap_nodes() == node_surrogate().gap_nodes());
  CHECK(loaded.packing_identity() == node_surrogate().packing_identity());
  for (const double gap : loaded.gap_nodes()) {
    CHECK(loaded.predict(7.7, gap).nu == node_surrogate().predict(7.7, gap).nu);
    CHECK(loaded.predict(7.7, gap).E_ratio == node_surrogate().predict(7.7, gap).E_ratio);
  }
  // The file path of a gap-node design differs from the one-polynomial design's.
  SurrogateDesign polynomial = node_design();
  polynomial.gap_nodes = 0;
  CHECK(phase_surrogate_path("f", "p", 1e-5, node_design(), {}) !=
        phase_surrogate_path("f", "p", 1e-5, polynomial, {}));

  std::ifstream in(path);
  nlohmann::json doc = nlohmann::json::parse(in);
  auto refused = [&](const nlohmann::json& edited) {
    const std::string bad = folder.file("bad.json");
    std::ofstream(bad) << edited.dump();
    try {
      load_phase_surrogate(bad);
    } catch (const dem::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  nlohmann::json edited = doc;
  edited["form"] = "spline";
  CHECK_THAT(refused(edited), Catch::Contains("'form'") && Catch::Contains("spline"));
  edited = doc;
  edited["metadata"]["kind"] = "something-else";
  CHECK_THAT(refused(edited), Catch::Contains("metadata.kind"));
  edited = doc;
  edited["node_input"] = "K_star";
  CHECK_THAT(refused(edited), Catch::Contains("node_input"));
}

TEST_CASE("Batch free gaps on a gap-node surrogate pick nodes by the calibrator's rule",
          "[calibrate][batch][nodes]") {
  const PhaseSurrogate& s = node_surrogate();
  // 0.206: reachable at the default gap 0.4; 0.31: beyond gap 0.4's reach at K* = 1e4.
  std::vector<PhaseTarget> phases{free_phase("kept", 78e9, 0.206),
                                  free_phase("zirconia", 200e9, 0.31),
                                  free_phase("off", 1e11, 0.2)};
  phases[2].is_free_gap = false;
  phases[2].gap_ratio = 0.3;  // not a node: the DEM calibrator at that gap
  EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
  const BatchRun run = design_phases(phases, BatchOptions{}, s, pool, "");
  REQUIRE(run.is_complete());
  CHECK(run.phases[0].calibration->gap_ratio == 0.4);
  CHECK(run.phases[0].method != "calibrator");

  const PhaseCalibration& z = *run.phases[1].calibration;
  CHECK(run.phases[1].method != "calibrator");
  const std::vector<double> nodes = s.gap_nodes();
  const auto at = std::find(nodes.begin(), nodes.end(), z.gap_ratio);
  REQUIRE(at != nodes.end());  // a node ...
  const double margin = CalibrationOptions{}.gap_move_margin;
  CHECK(s.predict(s.K_max(), *at).nu >= 0.31 + margin);  // ... that reaches nu ...
  REQUIRE(at + 1 != nodes.end());
  CHECK(s.predict(s.K_max(), *(at + 1)).nu < 0.31 + margin);  // ... the largest such

  CHECK(run.phases[2].method == "calibrator");
  CHECK(run.phases[2].calibration->gap_ratio == 0.3);
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const PhaseCalibration& c = *run.phases[i].calibration;
    const dem::Homogenization h = homogenize_test_packing(c.material, c.gap_ratio);
    CHECK(std::abs(h.isotropic.nu - phases[i].target.nu) <= 1e-4);
    CHECK(std::abs(h.isotropic.E - phases[i].target.E) <= 1e-4 * phases[i].target.E);
  }
}
