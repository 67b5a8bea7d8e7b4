// Calibration on a small cell: targets reached, cache reuse, unreachable targets, gap shapes.
// SPDX-License-Identifier: MIT
#include <sqlite3.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <functional>

#include "calibrate/calibration_run.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "calibrate/coordination_gap.hpp"
#include "calibrate/evaluator.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"
#include "core/statics/homogenization.hpp"

using namespace dem::calibrate;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dem::calibrate::testing::homogenize_test_packing;
using dem::calibrate::testing::ScratchFolder;
using dem::calibrate::testing::test_packing;

namespace {

EvaluatorOptions with_cache(const std::string& path) {
  EvaluatorOptions o;
  o.cache_path = path;
  return o;
}

const CalibrationTarget kGlass{"glass", 78e9, 0.206};

}  // namespace

TEST_CASE("Calibration reaches glass's E and nu on a small cell, checked by an independent run",
          "[calibrate][physics]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const PhaseCalibration p = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  CHECK(p.is_converged);
  CHECK(std::abs(p.nu - 0.206) <= 1e-4);
  CHECK(std::abs(p.E - 78e9) <= 1e-4 * 78e9);
  CHECK(p.gap_ratio == 0.4);
  CHECK(p.gap_mode == "fixed");
  CHECK(p.evaluations <= 6);  // the speed target: two bracket runs, the search, verification
  CHECK(p.computed == p.evaluations);
  CHECK(p.material.K_star > 4.0);  // a 20k cell needs about 5.6; this one is close
  CHECK(p.material.K_star < 8.0);
  CHECK(p.G > 0.0);
  CHECK(p.reachable_nu_min < 0.206);
  CHECK(p.reachable_nu_max > 0.206);

  // Independent check straight through dem::homogenize, all six load cases.
  const dem::Homogenization h = homogenize_test_packing(p.material, p.gap_ratio);
  CHECK(std::abs(h.isotropic.nu - 0.206) <= 1e-4);
  CHECK(std::abs(h.isotropic.E - 78e9) <= 1e-4 * 78e9);
  CHECK_THAT(h.coordination, WithinRel(p.coordination, 1e-12));
}

TEST_CASE("A repeated calibration is answered from the cache with identical results",
          "[calibrate][cache]") {
  ScratchFolder dir;
  const std::string cache = dir.file("runs.sqlite");
  PhaseCalibration first, second;
  {
    Evaluator evaluator(PackingSource::memory(test_packing()), with_cache(cache));
    first = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  }
  {
    Evaluator evaluator(PackingSource::memory(test_packing()), with_cache(cache));
    second = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
    CHECK(evaluator.stats().computed == 0);
  }
  CHECK(second.computed == 0);
  CHECK(second.cache_hits == second.evaluations);
  CHECK(second.material.E_star == first.material.E_star);
  CHECK(second.material.K_star == first.material.K_star);
  CHECK(second.E == first.E);
  CHECK(second.nu == first.nu);
  CHECK(second.G == first.G);
  CHECK(second.C == first.C);

  // A second phase on the same packing reuses the bracket runs (same E*_trial, K* = 1, 100).
  Evaluator evaluator(PackingSource::memory(test_packing()), with_cache(cache));
  const PhaseCalibration alumina =
      calibrate_phase({"alumina", 340e9, 0.24}, CalibrationOptions{}, evaluator);
  CHECK(alumina.is_converged);
  CHECK(alumina.cache_hits >= 2);
  CHECK(alumina.evaluations <= 6);
}

TEST_CASE("Damaged cache entries are recomputed and the calibration is unchanged",
          "[calibrate][cache]") {
  ScratchFolder dir;
  const std::string cache = dir.file("runs.sqlite");
  PhaseCalibration first;
  {
    Evaluator evaluator(PackingSource::memory(test_packing()), with_cache(cache));
    first = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  }
  {
    // Damage every stored evaluation behind the cache's back: one byte more than checksummed.
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open(cache.c_str(), &db) == SQLITE_OK);
    REQUIRE(sqlite3_exec(db, "UPDATE runs SET value = value || ' '", nullptr, nullptr, nullptr) ==
            SQLITE_OK);
    sqlite3_close(db);
  }
  Evaluator evaluator(PackingSource::memory(test_packing()), with_cache(cache));
  const PhaseCalibration again = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  CHECK(evaluator.cache()->stats().corrupted == static_cast<std::size_t>(first.computed));
  CHECK(again.computed == first.computed);
  CHECK(again.material.K_star == first.material.K_star);
  CHECK(again.nu == first.nu);
}

TEST_CASE("An unreachable Poisson ratio is refused with the reachable range; nothing is written",
          "[calibrate][errors]") {
  ScratchFolder dir;
  const std::string cache = dir.file("runs.sqlite");
  const std::string table = dir.file("tables/t.json");
  Evaluator evaluator(PackingSource::memory(test_packing()), with_cache(cache));

  SECTION("the gap kept as given") {
    CalibrationOptions o;
    o.is_gap_move_allowed = false;
    // The first bracket widened to K* = 1e4, then the whole box: no gap reaches 0.45.
    CHECK_THROWS_WITH(calibrate_phase({"rubber", 1e9, 0.45}, o, evaluator),
                      Catch::Contains("out of reach") &&
                          Catch::Contains("K* in [1, 10000] at gap ratio 0.4") &&
                          Catch::Contains("gives nu in [0.0") &&
                          Catch::Contains("over the whole box, K* in [0.2, 10000] and gap ratio "
                                          "in [0.05, 1], nu spans [-0.4"));
    CHECK(evaluator.cache()->size() == evaluator.stats().computed);  // every valid run, no other
  }
  SECTION("the gap kept, but another gap reaches it") {
    CalibrationOptions o;
    o.is_gap_move_allowed = false;
    CHECK_THROWS_WITH(calibrate_phase({"zirconia", 200e9, 0.31}, o, evaluator),
                      Catch::Contains("out of reach") &&
                          Catch::Contains("it is reachable at gap ratio 0.") &&
                          Catch::Contains("over the whole box"));
  }
  SECTION("even after moving the gap") {
    const CalibrationRun run = calibrate_phases({{{"rubber", 1e9, 0.45}, {}, {}, false, {}, {}}},
                                                CalibrationOptions{}, evaluator, table);
    REQUIRE(run.failures.size() == 1);
    CHECK_THAT(run.failures[0].error, Catch::Contains("out of reach") &&
                                          Catch::Contains("moving the gap within [0.05, 1]") &&
                                          Catch::Contains("reaches at best nu = 0.4"));
    CHECK(run.phases.empty());
    CHECK_FALSE(run.is_table_written);
    CHECK_FALSE(std::filesystem::exists(table));
    CHECK_FALSE(std::filesystem::exists(dir.path() / "tables"));
  }
  // Every entry left in the cache is a valid, converged DEM run (no failed result is stored).
  for (const std::string& v :
       evaluator.cache()->family_values(evaluator.key({{kTrialModulus, 1.0, 1.0}, 0.4}).family)) {
    CHECK(evaluation_from_json(v).is_converged);
  }
}

TEST_CASE("A target beyond the given gap's reach moves the gap just enough",
          "[calibrate][physics]") {
  // nu = 0.29 exceeds nu(K* = 100) ~ 0.275 at gap 0.4; smaller gaps (fewer, softer-coupled
  // bonds) reach higher nu, so the gap moves down.
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const PhaseCalibration p = calibrate_phase({"soft", 50e9, 0.29}, CalibrationOptions{}, evaluator);
  CHECK(p.is_converged);
  CHECK(p.gap_mode == "moved");
  CHECK(p.gap_ratio < 0.4);
  CHECK(p.gap_ratio >= 0.1);
  CHECK(p.reachable_nu_max >= 0.29 + 0.5 * CalibrationOptions{}.gap_move_margin);
  CHECK(std::abs(p.nu - 0.29) <= 1e-4);
}

TEST_CASE("A target coordination number fixes the gap before K* is fitted",
          "[calibrate][physics]") {
  const double Z0 = coordination_at(test_packing(), 0.4);
  const CoordinationGap g = gap_for_coordination(test_packing(), 9.0, 0.1, 1.0);
  CHECK(g.gap_ratio < 0.4);  // Z grows with the gap and Z(0.4) is about 9.7
  CHECK(Z0 > 9.0);
  CHECK_THAT(coordination_at(test_packing(), g.gap_ratio), WithinAbs(g.coordination, 1e-12));
  CHECK_THAT(g.coordination, WithinAbs(9.0, 2.0 / 1000.0));  // one bond changes Z by ~2/N

  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  CalibrationOptions o;
  o.gap_mode = GapMode::coordination;
  o.coordination = 9.0;
  const PhaseCalibration p = calibrate_phase(kGlass, o, evaluator);
  CHECK(p.is_converged);
  CHECK(p.gap_mode == "coordination");
  CHECK(p.gap_ratio == g.gap_ratio);
  CHECK_THAT(p.coordination, WithinAbs(g.coordination, 1e-12));  // homogenize agrees

  CHECK_THROWS_WITH(gap_for_coordination(test_packing(), 30.0, 0.1, 1.0),
                    Catch::Contains("coordination number 30 is out of reach"));
}

TEST_CASE("A free gap keeps the given gap where nu is reachable there", "[calibrate][physics]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const PhaseCalibration fixed = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  CalibrationOptions o;
  o.gap_mode = GapMode::free;
  const PhaseCalibration p = calibrate_phase(kGlass, o, evaluator);
  CHECK(p.gap_mode == "free");
  CHECK(p.gap_ratio == 0.4);
  CHECK(p.material.K_star == fixed.material.K_star);  // the same search at the same gap
  CHECK(p.modulus_ratio == 0.0);                      // nothing imposed on E*
}

TEST_CASE("A free gap for a nu beyond the default gap takes the largest gap reaching it",
          "[calibrate][physics]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  CalibrationOptions o;
  o.gap_mode = GapMode::free;
  const CalibrationTarget zirconia{"zirconia", 200e9, 0.31};
  const PhaseCalibration p = calibrate_phase(zirconia, o, evaluator);
  CHECK(p.is_converged);
  CHECK(p.gap_ratio < 0.4);  // fewer bonds per sphere reach a higher nu
  CHECK(p.material.K_star > 100.0);
  CHECK(p.material.K_star <= o.K_max);
  const dem::Homogenization h = homogenize_test_packing(p.material, p.gap_ratio);
  CHECK(std::abs(h.isotropic.nu - 0.31) <= 1e-4);
  CHECK(std::abs(h.isotropic.E - 200e9) <= 1e-4 * 200e9);
  // Largest: a gap 0.03 larger (about 0.006 less nu at the K* bound) no longer reaches 0.31.
  const dem::BondMaterial bound{1e9, o.K_max, 1.0};
  CHECK(homogenize_test_packing(bound, p.gap_ratio + 0.03).isotropic.nu < 0.31);
  CHECK(homogenize_test_packing(bound, p.gap_ratio).isotropic.nu > 0.31);

  // A bound on K* is the alternative: it takes a smaller gap.
  o.K_max = 1000.0;
  const PhaseCalibration bounded = calibrate_phase(zirconia, o, evaluator);
  CHECK(bounded.is_converged);
  CHECK(bounded.material.K_star <= 1000.0);
  CHECK(bounded.gap_ratio < p.gap_ratio);
}

TEST_CASE("A negative nu is reached with K* < 1: shear stiffer than normal",
          "[calibrate][physics]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const PhaseCalibration p =
      calibrate_phase({"auxetic", 50e9, -0.05}, CalibrationOptions{}, evaluator);
  CHECK(p.is_converged);
  CHECK(p.gap_ratio == 0.4);  // reachable at the default gap
  CHECK(p.material.K_star < 1.0);
  CHECK(p.material.K_star >= CalibrationOptions{}.K_min);
  CHECK(p.K_min == CalibrationOptions{}.K_min);  // the bracket was widened to the box end
  const dem::Homogenization h = homogenize_test_packing(p.material, p.gap_ratio);
  CHECK(std::abs(h.isotropic.nu + 0.05) <= 1e-4);
  CHECK(std::abs(h.isotropic.E - 50e9) <= 1e-4 * 50e9);
}

TEST_CASE("A near-isostatic gap is refused, naming the smallest gap allowed",
          "[calibrate][errors]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  CalibrationOptions o;
  o.gap_ratio = 0.01;
  const double Z = coordination_at(test_packing(), 0.01);
  REQUIRE(Z < o.min_coordination);
  CHECK_THROWS_WITH(calibrate_phase(kGlass, o, evaluator),
                    Catch::Contains("near isostatic") && Catch::Contains("gap ratios from 0.0") &&
                        Catch::Contains("up are allowed"));
  // The edge it names is where Z reaches the minimum.
  const CoordinationGap edge = gap_for_coordination(test_packing(), o.min_coordination, 0.0, 1.0);
  CHECK(coordination_at(test_packing(), edge.gap_ratio) >= o.min_coordination - 2.0 / 1000.0);
  CHECK(edge.gap_ratio > 0.01);
}

TEST_CASE("A free gap can impose E* = E instead", "[calibrate][physics]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  CalibrationOptions o;
  o.gap_mode = GapMode::free;
  o.modulus_ratio = 1.0;
  const PhaseCalibration p = calibrate_phase(kGlass, o, evaluator);
  CHECK(p.is_converged);
  CHECK(p.gap_mode == "free");
  CHECK(p.gap_ratio > 0.4);  // E* = E needs more bonds than gap 0.4 gives (E/E* = 0.77 there)
  CHECK_THAT(p.material.E_star / 78e9,
             WithinAbs(1.0, CalibrationOptions{}.modulus_ratio_tolerance));
  CHECK(p.evaluations <= 20);
  CHECK(std::abs(p.nu - 0.206) <= 1e-4);
}

TEST_CASE("Bad targets and options are refused", "[calibrate][errors]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  CHECK_THROWS_AS(calibrate_phase({"", 78e9, 0.2}, {}, evaluator), dem::InputError);
  CHECK_THROWS_WITH(calibrate_phase({"g", -1.0, 0.2}, {}, evaluator), Catch::Contains("E must be"));
  CHECK_THROWS_WITH(calibrate_phase({"g", 78e9, 0.5}, {}, evaluator),
                    Catch::Contains("nu must be"));
  CalibrationOptions o;
  o.K_min = 10.0;
  o.K_max = 2.0;
  CHECK_THROWS_WITH(calibrate_phase(kGlass, o, evaluator), Catch::Contains("K* range"));
  o = {};
  o.gap_mode = GapMode::coordination;
  CHECK_THROWS_WITH(calibrate_phase(kGlass, o, evaluator),
                    Catch::Contains("coordination number must be"));
  CHECK(evaluator.stats().evaluations == 0);  // refused before any DEM run
}

TEST_CASE("A generated packing is saved next to the cache and reused", "[calibrate][cache]") {
  ScratchFolder dir;
  const std::string cache = dir.file("runs.sqlite");
  dem::PackingSpec spec;
  spec.particles = 600;
  EvaluationPoint p;
  p.material = {kTrialModulus, 3.0, 1.0};
  std::string hash;
  {
    Evaluator evaluator(PackingSource::generated(spec), with_cache(cache));
    evaluator.evaluate(p);
    CHECK(evaluator.packing_source().origin() == PackingOrigin::generated);
    hash = evaluator.packing_source().content_hash();
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "packings"))
    files.push_back(e.path());
  REQUIRE(files.size() == 1);
  p.material.K_star = 4.0;  // a new evaluation needs the packing
  {
    Evaluator evaluator(PackingSource::generated(spec), with_cache(cache));
    const Evaluation e = evaluator.evaluate(p);
    CHECK_FALSE(e.is_cache_hit);
    CHECK(evaluator.packing_source().origin() == PackingOrigin::packing_cache);
    CHECK(evaluator.packing_source().content_hash() == hash);
  }
  {
    // A fully cached evaluation never touches the packing.
    Evaluator evaluator(PackingSource::generated(spec), with_cache(cache));
    CHECK(evaluator.evaluate(p).is_cache_hit);
    CHECK_FALSE(evaluator.packing_source().is_loaded());
  }
  std::filesystem::resize_file(files[0], 100);  // a damaged packing file
  p.material.K_star = 5.0;
  Evaluator evaluator(PackingSource::generated(spec), with_cache(cache));
  evaluator.evaluate(p);
  CHECK(evaluator.packing_source().origin() == PackingOrigin::generated);
  CHECK(evaluator.packing_source().content_hash() == hash);  // generation is deterministic
}

TEST_CASE("Evaluations round-trip through their cache form exactly", "[calibrate][cache]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), EvaluatorOptions{});
  EvaluationPoint p;
  p.material = {kTrialModulus, 5.6, 1.0};
  p.cases = dem::LoadCases::all;
  const Evaluation e = evaluator.evaluate(p);
  const Evaluation back = evaluation_from_json(evaluation_to_json(e));
  CHECK(back.C == e.C);
  CHECK(back.E == e.E);
  CHECK(back.nu == e.nu);
  CHECK(back.G == e.G);
  CHECK(back.coordination == e.coordination);
  CHECK(back.point.material.K_star == 5.6);
  CHECK(back.point.cases == dem::LoadCases::all);
  CHECK_THROWS_AS(evaluation_from_json("{\"format\": \"dempc-evaluation\", \"version\": 1}"),
                  dem::InputError);
  CHECK_THROWS_AS(evaluation_from_json("[1, 2"), dem::InputError);
}

TEST_CASE("Cache keys cover every input that changes the result", "[calibrate][cache]") {
  Evaluator a(PackingSource::memory(test_packing()), EvaluatorOptions{});
  EvaluatorOptions tighter;
  tighter.solver_tolerance = 1e-6;
  Evaluator b(PackingSource::memory(test_packing()), tighter);
  dem::PackingSpec spec;
  spec.seed = 2;
  Evaluator c(PackingSource::generated(spec), EvaluatorOptions{});
  EvaluationPoint p;
  const std::string base = a.key(p).text;
  CHECK(b.key(p).text != base);
  CHECK(c.key(p).text != base);
  for (auto change : std::vector<std::function<void(EvaluationPoint&)>>{
           [](EvaluationPoint& q) { q.material.E_star *= 1.0 + 1e-15; },
           [](EvaluationPoint& q) { q.material.K_star = 2.0; },
           [](EvaluationPoint& q) { q.material.radius_factor = 0.9; },
           [](EvaluationPoint& q) { q.gap_ratio = 0.41; },
           [](EvaluationPoint& q) { q.interface_rule = dem::InterfaceRule::series; },
           [](EvaluationPoint& q) { q.cases = dem::LoadCases::all; }}) {
    EvaluationPoint q = p;
    change(q);
    CHECK(a.key(q).text != base);
  }
  EvaluationPoint q = p;
  q.material.K_star = 7.0;
  CHECK(a.key(q).family == a.key(p).family);  // E* and K* vary within a family
  q.gap_ratio = 0.5;
  CHECK(a.key(q).family != a.key(p).family);
}
