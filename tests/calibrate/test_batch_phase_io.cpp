// The batch outcome of a phase as the MPI farm moves it: every number back bit for bit.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>

#include "calibrate/batch_phase_io.hpp"
#include "core/error.hpp"

using namespace dem::calibrate;

namespace {

// Numbers with no short decimal form: a lossy round trip would move their last bits.
BatchPhase designed_phase() {
  BatchPhase b;
  b.name = "alumina";
  b.method = "surrogate+secant";
  b.surrogate_K_star = 10.0 / 3.0;
  b.surrogate_gap_ratio = 0.1 + 0.2;
  b.surrogate_E_star = 3.4e11 / 7.0;
  b.surrogate_nu_miss = -std::sqrt(2.0) * 1e-5;
  b.dem_runs = 2;
  b.seconds = 1.0 / 9.0;
  PhaseCalibration p;
  p.name = b.name;
  p.E_target = 340e9;
  p.nu_target = 0.24;
  p.material = {3.4e11 / 3.0, 10.0 / 3.0 + 1e-12, 1.0};
  p.gap_ratio = 0.5;
  p.E = 340e9 * (1.0 + 1.0 / 3.0 * 1e-5);
  p.nu = 0.24 + std::sqrt(3.0) * 1e-6;
  p.G = 1.37e11 / 3.0;
  p.E_error = 1.0 / 3.0 * 1e-5;
  p.nu_error = std::sqrt(3.0) * 1e-6;
  p.coordination = 6.0 + 1.0 / 7.0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) p.C(i, j) = (i == j ? 4e11 : 1e11) / (3.0 + i + j);
  p.is_converged = true;
  p.gap_mode = "fixed";
  p.gap_requested = 0.5;
  p.packing.origin = "generated";
  p.evaluations = 3;
  p.computed = 3;
  p.code_version = "0.1.0";
  p.date = "2026-12-22T07:00:00Z";
  b.calibration = p;
  return b;
}

}  // namespace

TEST_CASE("a designed phase survives the farm's JSON form bit for bit", "[json]") {
  const BatchPhase a = designed_phase();
  const BatchPhase b = batch_phase_from_json(batch_phase_to_json(a));
  CHECK(b.name == a.name);
  CHECK(b.method == a.method);
  CHECK(b.surrogate_K_star == a.surrogate_K_star);
  CHECK(b.surrogate_gap_ratio == a.surrogate_gap_ratio);
  CHECK(b.surrogate_E_star == a.surrogate_E_star);
  CHECK(b.surrogate_nu_miss == a.surrogate_nu_miss);
  CHECK(b.dem_runs == a.dem_runs);
  CHECK(b.seconds == a.seconds);
  CHECK(b.error.empty());
  REQUIRE(b.calibration);
  CHECK(b.calibration->material.E_star == a.calibration->material.E_star);
  CHECK(b.calibration->material.K_star == a.calibration->material.K_star);
  CHECK(b.calibration->E == a.calibration->E);
  CHECK(b.calibration->nu == a.calibration->nu);
  CHECK(b.calibration->G == a.calibration->G);
  CHECK(b.calibration->coordination == a.calibration->coordination);
  CHECK(b.calibration->C == a.calibration->C);
  // Written again, it is the same text: nothing was lost or reordered.
  CHECK(batch_phase_to_json(b) == batch_phase_to_json(a));
}

TEST_CASE("a refused phase keeps its error and has no calibration", "[json]") {
  BatchPhase a;
  a.name = "rubbery";
  a.error = "phase rubbery: target nu = 0.45 is out of reach";
  const BatchPhase b = batch_phase_from_json(batch_phase_to_json(a));
  CHECK(b.name == "rubbery");
  CHECK(b.error == a.error);
  CHECK_FALSE(b.calibration);
}

TEST_CASE("a damaged batch phase is refused naming the key", "[json][errors]") {
  std::string text = batch_phase_to_json(designed_phase());
  text.replace(text.find("\"dem_runs\""), 10, "\"dem_ruins\"");
  CHECK_THROWS_WITH(batch_phase_from_json(text), Catch::Contains("dem_runs"));
  CHECK_THROWS_AS(batch_phase_from_json("{\"name\": 1}"), dem::InputError);
}
