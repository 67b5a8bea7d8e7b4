// Per-packing surrogate: it predicts fresh DEM runs within its cross-validated error, refuses to
// extrapolate, round-trips through its file and is rebuilt for another packing.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "calibrate/calibrator.hpp"
#include "calibrate/phase_surrogate.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"
#include "core/packing/generator.hpp"
#include "surrogate/input_space.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::ScratchFolder;
using dem::calibrate::testing::test_packing;

namespace {

SurrogateDesign small_design() {
  SurrogateDesign d;
  d.samples = 64;
  d.max_degree = 6;
  return d;
}

// One surrogate of the test packing, built once for the whole file.
const PhaseSurrogate& test_surrogate() {
  static const PhaseSurrogate s = [] {
    EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
    return build_phase_surrogate(pool, small_design());
  }();
  return s;
}

}  // namespace

TEST_CASE("The surrogate predicts DEM runs it was not trained on within its CV error",
          "[calibrate][surrogate]") {
  const PhaseSurrogate& s = test_surrogate();
  const auto& report = s.model().report();
  REQUIRE(report.sample_count == 64);
  const double nu_cv_max = report.outputs[0].cv_max_abs_error;
  const double lnE_cv_max = report.outputs[1].cv_max_abs_error;
  INFO("CV max: nu " << nu_cv_max << ", ln E/E* " << lnE_cv_max);
  // A 1500-sphere cell: the gap adds bonds in visible steps, yet the map stays smooth.
  CHECK(nu_cv_max < 5e-3);
  CHECK(lnE_cv_max < 0.02);

  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  // Off-design points (Sobol' never samples these exact values).
  for (const auto& [K, gap] : {std::pair{3.3, 0.37}, {11.0, 0.55}, {27.0, 0.71}}) {
    EvaluationPoint p;
    p.material = {kTrialModulus, K, 1.0};
    p.gap_ratio = gap;
    p.cases = dem::LoadCases::all;
    const Evaluation e = evaluator.evaluate(p);
    const SurrogatePrediction q = s.predict(K, gap);
    INFO("K* = " << K << ", gap " << gap << ": DEM nu " << e.nu << ", surrogate " << q.nu);
    CHECK(std::abs(q.nu - e.nu) <= 2.0 * nu_cv_max);
    CHECK(std::abs(std::log(q.E_ratio) - std::log(e.E / kTrialModulus)) <= 2.0 * lnE_cv_max);
    CHECK(std::abs(std::log(q.G_ratio) - std::log(e.G / kTrialModulus)) <=
          2.0 * report.outputs[2].cv_max_abs_error);
    CHECK(std::abs(q.coordination - e.coordination) <= 2.0 * report.outputs[3].cv_max_abs_error);
  }
  // The physics the slope carries: stiffer normal springs raise nu and lower E/E*.
  const SurrogatePrediction mid = s.predict(5.0, 0.4);
  CHECK(mid.dnu_dlnK > 0.0);
  CHECK(mid.dlnE_dlnK < 0.0);
}

TEST_CASE("The surrogate refuses points outside its training box", "[calibrate][surrogate]") {
  const PhaseSurrogate& s = test_surrogate();
  CHECK(s.is_inside(1.0, 0.2));
  CHECK(s.is_inside(50.0, 0.8));
  CHECK_FALSE(s.is_inside(60.0, 0.4));
  CHECK_THROWS_AS(s.predict(60.0, 0.4), dem::surrogate::OutOfDomain);
  CHECK_THROWS_AS(s.predict(5.0, 0.9), dem::surrogate::OutOfDomain);
}

TEST_CASE("A saved surrogate loads with identical predictions and is reused",
          "[calibrate][surrogate]") {
  ScratchFolder folder;
  const std::string path = folder.file("s.json");
  save_phase_surrogate(test_surrogate(), path);
  const PhaseSurrogate loaded = load_phase_surrogate(path);
  CHECK(loaded.packing_identity() == test_surrogate().packing_identity());
  const SurrogatePrediction a = test_surrogate().predict(7.7, 0.44);
  const SurrogatePrediction b = loaded.predict(7.7, 0.44);
  CHECK(a.nu == b.nu);
  CHECK(a.E_ratio == b.E_ratio);

  // obtain_phase_surrogate reads a matching file instead of building.
  EvaluatorPool same(PackingSource::memory(test_packing()), EvaluatorOptions{}, 1);
  bool is_built = true;
  obtain_phase_surrogate(same, small_design(), path, false, {}, &is_built);
  CHECK_FALSE(is_built);
  CHECK(same.stats().evaluations == 0);

  // ... but not one of another packing: it is rebuilt (and the file replaced).
  dem::PackingSpec spec;
  spec.particles = 400;
  spec.seed = 3;
  SurrogateDesign tiny = small_design();
  tiny.samples = 24;
  tiny.max_degree = 3;
  tiny.folds = 4;
  EvaluatorPool other(PackingSource::memory(dem::generate_packing(spec)), EvaluatorOptions{}, 1);
  const PhaseSurrogate rebuilt = obtain_phase_surrogate(other, tiny, path, false, {}, &is_built);
  CHECK(is_built);
  CHECK(other.stats().evaluations == 24);
  CHECK(load_phase_surrogate(path).packing_identity() == rebuilt.packing_identity());
  CHECK(rebuilt.packing_identity() != test_surrogate().packing_identity());
}

TEST_CASE("Files that are not phase surrogates are refused by name", "[calibrate][surrogate]") {
  ScratchFolder folder;
  const std::string path = folder.file("bad.json");
  std::ofstream(path) << "{\"format\": \"dempc-surrogate\", \"version\": 1}";
  CHECK_THROWS_WITH(load_phase_surrogate(path), Catch::Contains(path));
  CHECK_THROWS_AS(load_phase_surrogate(folder.file("missing.json")), dem::InputError);

  SurrogateDesign d = small_design();
  d.samples = 8;
  EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 1);
  CHECK_THROWS_WITH(build_phase_surrogate(pool, d), Catch::Contains("samples"));
  d = small_design();
  d.gap_min = 0.9;
  CHECK_THROWS_WITH(build_phase_surrogate(pool, d), Catch::Contains("gap range"));
}
