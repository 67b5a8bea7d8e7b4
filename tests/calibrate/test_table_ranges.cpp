// A calibration table is read with the ranges the calibrator writes: targets nu in (-1, 0.5),
// E > 0, the solver tolerance of the scenes and the command line.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"

using Catch::Matchers::Contains;

namespace {

nlohmann::json small_table() {
  std::ifstream in(std::string(DEM_SOURCE_DIR) + "/tests/hostile/data/table.json");
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

std::string refusal(const nlohmann::json& table) {
  try {
    dem::calibrate::parse_calibration_table(table.dump(), "t.json");
  } catch (const dem::InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("A table with targets nu at or beyond the isotropic limits is refused",
          "[calibrate][table][errors]") {
  nlohmann::json t = small_table();
  REQUIRE(refusal(t) == "accepted");
  for (double nu : {0.5, -1.0, 0.7}) {
    t["phases"][0]["targets"]["nu"] = nu;
    const std::string what = refusal(t);
    CHECK_THAT(what, Contains("targets.nu") && Contains("in (-1, 0.5)"));
  }
}

TEST_CASE("A table's solver tolerance and local moduli use the scene's ranges",
          "[calibrate][table][errors]") {
  nlohmann::json t = small_table();
  t["phases"][0]["solver"]["tolerance"] = 2.0;  // what `calibrate --solver-tolerance 2` wrote
  CHECK_THAT(refusal(t), Contains("solver.tolerance") && Contains("in [1e-14, 0.1]"));
  t = small_table();
  t["phases"][0]["local"]["E_star"] = 1e-300;
  CHECK_THAT(refusal(t), Contains("local.E_star") && Contains("Pa"));
  t = small_table();
  t["phases"][0]["targets"]["E"] = 0.0;
  CHECK_THAT(refusal(t), Contains("targets.E") && Contains("> 0 Pa"));
}
