// Batch inverse design: every reachable phase verified by DEM within 1e-4, the unreachable one
// reported with its range, results independent of the number of jobs.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>

#include "calibrate/batch_design.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "calibrate_fixtures.hpp"
#include "core/statics/homogenization.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::homogenize_test_packing;
using dem::calibrate::testing::ScratchFolder;
using dem::calibrate::testing::test_packing;

namespace {

const PhaseSurrogate& batch_surrogate() {
  static const PhaseSurrogate s = [] {
    SurrogateDesign d;
    d.samples = 64;
    d.max_degree = 6;
    EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
    return build_phase_surrogate(pool, d);
  }();
  return s;
}

PhaseTarget phase(const std::string& name, double E, double nu) {
  PhaseTarget p;
  p.target = {name, E, nu};
  return p;
}

}  // namespace

TEST_CASE("A batch designs every reachable phase and reports the unreachable one",
          "[calibrate][batch]") {
  std::vector<PhaseTarget> phases{phase("glass", 78e9, 0.206), phase("alumina", 340e9, 0.24),
                                  phase("rubbery", 1e9, 0.45), phase("soft", 50e9, 0.12)};
  phases[3].gap_ratio = 0.6;
  ScratchFolder folder;
  const std::string table = folder.file("batch.json");
  EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
  const BatchRun run = design_phases(phases, BatchOptions{}, batch_surrogate(), pool, table);
  REQUIRE(run.phases.size() == 4);
  CHECK_FALSE(run.is_complete());
  CHECK(run.is_table_written);

  const BatchPhase& bad = run.phases[2];
  CHECK(bad.name == "rubbery");
  CHECK_FALSE(bad.calibration);
  CHECK_THAT(bad.error, Catch::Contains("out of reach") && Catch::Contains("nu in ["));

  for (std::size_t i : {0u, 1u, 3u}) {
    const BatchPhase& p = run.phases[i];
    REQUIRE(p.calibration);
    const PhaseCalibration& c = *p.calibration;
    INFO(p.name << " by " << p.method << " in " << p.dem_runs << " DEM runs");
    CHECK(c.is_converged);
    CHECK(p.dem_runs <= 4);
    // Independent DEM check of the recorded parameters.
    const dem::Homogenization h = homogenize_test_packing(c.material, c.gap_ratio);
    CHECK(std::abs(h.isotropic.nu - phases[i].target.nu) <= 1e-4);
    CHECK(std::abs(h.isotropic.E - phases[i].target.E) <= 1e-4 * phases[i].target.E);
  }
  CHECK(run.phases[3].calibration->gap_ratio == 0.6);

  // The table holds the three designed phases and not the failed one.
  const CalibrationTable saved = load_calibration_table(table);
  CHECK(saved.phases.size() == 3);
  CHECK_FALSE(has_phase(saved, "rubbery"));
}

TEST_CASE("Batch phases may choose their gap by coordination number or leave it free",
          "[calibrate][batch]") {
  std::vector<PhaseTarget> phases{phase("by_coordination", 200e9, 0.2),
                                  phase("free_gap", 100e9, 0.22)};
  phases[0].coordination = 9.0;
  phases[1].is_free_gap = true;
  phases[1].modulus_ratio = 1.4;
  EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
  const BatchRun run = design_phases(phases, BatchOptions{}, batch_surrogate(), pool, "");
  REQUIRE(run.is_complete());
  const PhaseCalibration& z = *run.phases[0].calibration;
  CHECK(z.gap_mode == "coordination");
  CHECK(std::abs(z.coordination - 9.0) < 0.01);  // one pair changes Z by 2/1500
  const PhaseCalibration& f = *run.phases[1].calibration;
  CHECK(f.gap_mode == "free");
  CHECK(f.gap_ratio != 0.4);
  // E*/E = 1.4 as closely as the surrogate's E/E* (1500 spheres: CV max ~2 %) allows.
  CHECK(std::abs(f.material.E_star / f.E / 1.4 - 1.0) < 0.03);
  CHECK(std::abs(f.nu - 0.22) <= 1e-4);
}

TEST_CASE("Batch results do not depend on the number of jobs", "[calibrate][batch]") {
  const std::vector<PhaseTarget> phases{phase("a", 100e9, 0.15), phase("b", 200e9, 0.22),
                                        phase("c", 300e9, 0.25)};
  EvaluatorPool one(PackingSource::memory(test_packing()), EvaluatorOptions{}, 1);
  EvaluatorPool two(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
  const BatchRun a = design_phases(phases, BatchOptions{}, batch_surrogate(), one, "");
  const BatchRun b = design_phases(phases, BatchOptions{}, batch_surrogate(), two, "");
  REQUIRE(a.is_complete());
  REQUIRE(b.is_complete());
  for (std::size_t i = 0; i < phases.size(); ++i) {
    CHECK(a.phases[i].calibration->material.K_star == b.phases[i].calibration->material.K_star);
    CHECK(a.phases[i].calibration->material.E_star == b.phases[i].calibration->material.E_star);
    CHECK(a.phases[i].calibration->C == b.phases[i].calibration->C);
  }
}

TEST_CASE("A batch refuses a surrogate of another packing", "[calibrate][batch]") {
  dem::PackingSpec spec;
  spec.particles = 300;
  EvaluatorPool pool(PackingSource::generated(spec), EvaluatorOptions{}, 1);
  CHECK_THROWS_WITH(
      design_phases({phase("glass", 78e9, 0.206)}, BatchOptions{}, batch_surrogate(), pool, ""),
      Catch::Contains("another packing") || Catch::Contains("not on this"));
}

TEST_CASE("Batch free gaps follow the calibrator's rule, beyond the surrogate's box too",
          "[calibrate][batch]") {
  // 0.29: above the reach of gap 0.4 (about 0.275 at the surrogate's K* = 50), inside the
  // surrogate's box at a smaller gap; 0.31: beyond the whole surrogate box (K* <= 50).
  std::vector<PhaseTarget> phases{phase("kept", 78e9, 0.206), phase("smaller_gap", 150e9, 0.29),
                                  phase("zirconia", 200e9, 0.31)};
  for (PhaseTarget& p : phases) p.is_free_gap = true;
  EvaluatorPool pool(PackingSource::memory(test_packing()), EvaluatorOptions{}, 2);
  const BatchRun run = design_phases(phases, BatchOptions{}, batch_surrogate(), pool, "");
  REQUIRE(run.is_complete());
  const PhaseCalibration& kept = *run.phases[0].calibration;
  CHECK(kept.gap_ratio == 0.4);  // reachable at the default gap: kept
  const PhaseCalibration& smaller = *run.phases[1].calibration;
  CHECK(run.phases[1].method != "calibrator");
  CHECK(smaller.gap_ratio < 0.4);
  CHECK(smaller.gap_ratio >= batch_surrogate().gap_min());
  CHECK(run.phases[2].method == "calibrator");
  // The same answer as calibrate --free-gap, verified independently.
  CalibrationOptions free;
  free.gap_mode = GapMode::free;
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const PhaseCalibration alone = calibrate_phase(phases[2].target, free, evaluator);
  const PhaseCalibration& zirconia = *run.phases[2].calibration;
  CHECK(zirconia.gap_ratio == alone.gap_ratio);
  CHECK(zirconia.material.K_star == alone.material.K_star);
  CHECK(zirconia.material.K_star > batch_surrogate().K_max());
  for (const BatchPhase& p : run.phases) {
    const dem::Homogenization h =
        homogenize_test_packing(p.calibration->material, p.calibration->gap_ratio);
    CHECK(std::abs(h.isotropic.nu - p.calibration->nu_target) <= 1e-4);
    CHECK(std::abs(h.isotropic.E - p.calibration->E_target) <= 1e-4 * p.calibration->E_target);
  }
}
