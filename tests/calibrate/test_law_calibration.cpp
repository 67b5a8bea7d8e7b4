// Calibration in a target code's own parameters: each contact law reaches glass's E and nu,
// checked by an independent run, and its table row names the law's parameters.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "calibrate/batch_design.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "calibrate/calibrator.hpp"
#include "calibrate/evaluator.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"
#include "core/statics/homogenization.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::test_packing;

namespace {

const CalibrationTarget kGlass{"glass", 78e9, 0.206};

dem::ContactLaw yade_law() {
  dem::ContactLaw law;
  law.name = dem::ContactLawName::yade_cohfrict;
  law.interaction_detection_factor = 1.2;
  return law;
}

dem::ContactLaw lammps_law(bool normalize) {
  // On radii around 1e-4 m: the flat-joint gap of 0.4 mean radii is a centre distance of
  // about 2.4e-4 m, and a disc of the mean radius has I/A = r^2/4, J/A = r^2/2.
  dem::ContactLaw law;
  law.name = dem::ContactLawName::lammps_bpm_rotational;
  law.r_min = 0.0;
  law.r_max = 2.4e-4;
  law.normalize = normalize;
  const double per_r0 = normalize ? 2e-4 : 1.0;  // Kr is per r0 with normalize
  law.Kb_per_Kr = 2.5e-9 / per_r0;
  law.Kt_per_Ks = 5e-9 / per_r0;
  return law;
}

EvaluatorOptions with_law(const dem::ContactLaw& law) {
  EvaluatorOptions o;
  o.law = law;
  return o;
}

// The independent check: the calibrated row straight through dem::homogenize under its law.
dem::Homogenization rerun(const dem::Packing& packing, const PhaseCalibration& row) {
  dem::Sample sample;
  sample.packing = packing;
  sample.phase.assign(packing.x.size(), 0);
  sample.materials = {row.material};
  sample.bonding.law = row.law;
  return dem::homogenize(sample, dem::StaticSolverOptions{});
}

void check_hits_glass(const PhaseCalibration& row, const dem::Homogenization& h) {
  CHECK(row.is_converged);
  CHECK(std::abs(row.nu - 0.206) <= 1e-4);
  CHECK(std::abs(row.E - 78e9) <= 1e-4 * 78e9);
  CHECK(std::abs(h.isotropic.nu - 0.206) <= 1e-4);
  CHECK(std::abs(h.isotropic.E - 78e9) <= 1e-4 * 78e9);
}

}  // namespace

TEST_CASE("yade_cohfrict: glass on the bundled 20k packing in Yade's own parameters",
          "[calibrate][law][physics]") {
  const std::string path = std::string(DEM_SOURCE_DIR) + "/data/packings/random_20k_seed1.json";
  Evaluator evaluator(PackingSource::file(path), with_law(yade_law()));
  const PhaseCalibration row = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  check_hits_glass(row, rerun(evaluator.packing(), row));
  CHECK(row.law.name == dem::ContactLawName::yade_cohfrict);
  CHECK(row.packing.origin == "file");
  CHECK(row.packing.content_hash.size() == 16);

  // The row names Yade's parameters; young and poisson are the fitted modulus and ratio.
  const nlohmann::json j = nlohmann::json::parse(phase_calibration_json(row));
  const nlohmann::json& p = j.at("law").at("parameters");
  CHECK(j.at("law").at("name") == "yade_cohfrict");
  CHECK(p.at("young").get<double>() == row.material.E_star);
  CHECK(p.at("poisson").get<double>() == 1.0 / row.material.K_star);
  CHECK(p.at("interactionDetectionFactor").get<double>() == 1.2);
  CHECK(p.at("avoidGranularRatcheting") == false);
  CHECK(p.at("poisson").get<double>() > 0.0);
  CHECK(p.at("poisson").get<double>() < 1.0);  // ks < kn, as for the flat joint's K* > 1
}

TEST_CASE("lammps_bpm_rotational: glass with and without normalize in LAMMPS's bond_coeff",
          "[calibrate][law][physics]") {
  for (const bool normalize : {false, true}) {
    Evaluator evaluator(PackingSource::memory(test_packing()), with_law(lammps_law(normalize)));
    const PhaseCalibration row = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
    check_hits_glass(row, rerun(test_packing(), row));
    const nlohmann::json p =
        nlohmann::json::parse(phase_calibration_json(row)).at("law").at("parameters");
    CHECK(p.at("Kr").get<double>() == row.material.E_star);
    CHECK(p.at("Ks").get<double>() == row.material.E_star / row.material.K_star);
    CHECK(p.at("Kb").get<double>() == row.law.Kb_per_Kr * row.material.E_star);
    CHECK(p.at("normalize") == normalize);
  }
}

TEST_CASE("Law rows round-trip through a table; flat-joint rows keep the old layout",
          "[calibrate][law][table]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), with_law(yade_law()));
  const PhaseCalibration row = calibrate_phase(kGlass, CalibrationOptions{}, evaluator);
  CalibrationTable table;
  table.phases = {row};
  const std::string text = calibration_table_json(table);
  const CalibrationTable back = parse_calibration_table(text, "t.json");
  CHECK(back.phases.at(0).law.name == dem::ContactLawName::yade_cohfrict);
  CHECK(back.phases.at(0).law.interaction_detection_factor == 1.2);
  CHECK(calibration_table_json(back) == text);

  // A poisson edited by hand (checksum removed to get past it) disagrees with K*: refused.
  nlohmann::json doc = nlohmann::json::parse(text);
  doc.erase("checksum");
  doc["phases"][0]["law"]["parameters"]["poisson"] = 0.3;
  CHECK_THROWS_WITH(parse_calibration_table(doc.dump(), "t.json"),
                    Catch::Contains("law.parameters.poisson"));

  PhaseCalibration flat = row;
  flat.law = dem::ContactLaw{};
  CHECK(nlohmann::json::parse(phase_calibration_json(flat)).count("law") == 0);
}

TEST_CASE("A law's evaluations are keyed apart from the flat joint's", "[calibrate][law][cache]") {
  EvaluationPoint point;
  point.material = {1e9, 3.0, 1.0};
  const Evaluator flat(PackingSource::memory(test_packing()), EvaluatorOptions{});
  const Evaluator yade(PackingSource::memory(test_packing()), with_law(yade_law()));
  CHECK(flat.key(point).text.find("law=") == std::string::npos);  // old keys unchanged
  CHECK(yade.key(point).text != flat.key(point).text);
  CHECK(yade.key(point).text.find("interactionDetectionFactor=1.2") != std::string::npos);
}

TEST_CASE("A law other than flat_joint refuses gap searches", "[calibrate][law][errors]") {
  Evaluator evaluator(PackingSource::memory(test_packing()), with_law(yade_law()));
  CalibrationOptions options;
  options.gap_mode = GapMode::free;
  CHECK_THROWS_WITH(calibrate_phase(kGlass, options, evaluator),
                    Catch::Contains("needs the flat_joint law"));
}

TEST_CASE("A batch designs phases under a law from a surrogate of that law only",
          "[calibrate][law][batch]") {
  SurrogateDesign d;
  d.samples = 32;
  d.max_degree = 4;
  EvaluatorPool pool(PackingSource::memory(test_packing()), with_law(yade_law()), 2);
  const PhaseSurrogate s = build_phase_surrogate(pool, d);
  CHECK(s.law() == dem::key_text(yade_law()));
  PhaseTarget glass;
  glass.target = kGlass;
  const BatchRun run = design_phases({glass}, BatchOptions{}, s, pool, "");
  REQUIRE(run.phases.size() == 1);
  REQUIRE(run.phases[0].calibration);
  const PhaseCalibration& row = *run.phases[0].calibration;
  check_hits_glass(row, rerun(test_packing(), row));
  CHECK(row.law.name == dem::ContactLawName::yade_cohfrict);

  // A flat-joint pool refuses the Yade surrogate, and the two surrogates live in two files.
  EvaluatorPool flat(PackingSource::memory(test_packing()), EvaluatorOptions{}, 1);
  CHECK_THROWS_WITH(design_phases({glass}, BatchOptions{}, s, flat, ""),
                    Catch::Contains("build one for this law"));
  const std::string id = pool.primary().packing_source().identity();
  CHECK(phase_surrogate_path(".", id, 1e-5, d, yade_law()) !=
        phase_surrogate_path(".", id, 1e-5, d, dem::ContactLaw{}));
}
