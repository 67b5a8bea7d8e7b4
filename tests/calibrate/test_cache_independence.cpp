// A calibration's answer does not depend on what the run cache happens to hold.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include "calibrate/calibration_table_io.hpp"
#include "calibrate/calibrator.hpp"
#include "calibrate/evaluator.hpp"
#include "calibrate_fixtures.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::ScratchFolder;
using dem::calibrate::testing::test_packing;

namespace {

// The phase as its table records it, without what legitimately differs between a cold and a
// warm run: computed / cache-hit counts, wall time and date.
std::string without_run_stats(PhaseCalibration p) {
  p.computed = 0;
  p.cache_hits = 0;
  p.wall_seconds = 0.0;
  p.date = "";
  return phase_calibration_json(p);
}

}  // namespace

TEST_CASE("The same calibration gives the same answer bitwise, cold or warm",
          "[calibrate][cache][determinism]") {
  // Earlier, cached runs at the same gap (other phases, unrelated K*) were free samples of the
  // K* search: they moved K* within tolerance (|d nu| up to 1.6e-5), so the table depended on
  // the cache's history.
  const CalibrationTarget glass{"glass", 78e9, 0.206};
  Evaluator cold(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const PhaseCalibration reference = calibrate_phase(glass, CalibrationOptions{}, cold);
  REQUIRE(reference.is_converged);

  ScratchFolder dir;
  EvaluatorOptions cached;
  cached.cache_path = dir.file("runs.sqlite");
  Evaluator warm(PackingSource::memory(test_packing()), cached);
  // Fill the cache at the same gap: another phase, and K* values near the answer.
  calibrate_phase({"alumina", 340e9, 0.24}, CalibrationOptions{}, warm);
  for (double K : {4.0, 5.5, 5.8, 7.0, 12.0}) {
    EvaluationPoint p;
    p.material = {kTrialModulus, K, 1.0};
    p.gap_ratio = CalibrationOptions{}.gap_ratio;
    warm.evaluate(p);
  }
  const PhaseCalibration again = calibrate_phase(glass, CalibrationOptions{}, warm);
  CHECK(again.material.K_star == reference.material.K_star);
  CHECK(again.material.E_star == reference.material.E_star);
  CHECK(again.evaluations == reference.evaluations);
  CHECK(without_run_stats(again) == without_run_stats(reference));
}
