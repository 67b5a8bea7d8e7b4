// JSON loaders of the calibration layer (tables, phase targets, run-cache entries) against hostile
// input: every failure is an InputError naming the source and key.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <string>

#include "calibrate/calibration_table_io.hpp"
#include "calibrate/evaluation.hpp"
#include "calibrate/phase_targets_io.hpp"
#include "core/error.hpp"

using namespace dem::calibrate;

namespace {

const std::string kPhases = R"({"format": "dempc-phases", "version": 1, "units": "SI",
  "phases": [{"name": "glass", "E": 78e9, "nu": 0.206},
             {"name": "alumina", "E": 3.4e11, "nu": 0.24, "gap_ratio": 0.4}]})";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

std::string nested(int depth) { return std::string(depth, '[') + "1" + std::string(depth, ']'); }

}  // namespace

TEST_CASE("Phase targets parse from text as from a file", "[calibrate][phases][json]") {
  const std::vector<PhaseTarget> p = parse_phase_targets(kPhases, "phases.json");
  REQUIRE(p.size() == 2);
  CHECK(p[0].target.name == "glass");
  CHECK(p[0].target.E == 78e9);
  CHECK(p[1].gap_ratio == 0.4);
  CHECK_THROWS_WITH(parse_phase_targets(replaced(kPhases, "78e9", "-1"), "phases.json"),
                    Catch::Contains("phases.json.phases[0].E"));
  CHECK_THROWS_WITH(parse_phase_targets(replaced(kPhases, "78e9", "1e999"), "phases.json"),
                    Catch::Contains("phases.json") && Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(parse_phase_targets(replaced(kPhases, "\"glass\"", nested(100000)), "p"),
                    Catch::Contains("phases[0].name") && Catch::Contains("an array"));
  CHECK_THROWS_WITH(load_phase_targets("/nonexistent/phases.json"),
                    Catch::Contains("/nonexistent/phases.json"));
  // The bundled file reads the same through both paths.
  const std::string bundled = std::string(DEM_SOURCE_DIR) + "/data/calibrations/paper_phases.json";
  CHECK(load_phase_targets(bundled).size() == 2);
}

TEST_CASE("Tables and run-cache entries refuse overflow and deep nesting as InputErrors",
          "[calibrate][json][errors]") {
  CHECK_THROWS_WITH(parse_calibration_table("{\"format\": 1e400}", "t.json"),
                    Catch::Contains("t.json") && Catch::Contains("not valid JSON"));
  CHECK_THROWS_AS(parse_calibration_table("{\"format\": " + nested(100000) + "}", "t.json"),
                  dem::InputError);
  CHECK_THROWS_WITH(evaluation_from_json("{\"format\": -1e400}"),
                    Catch::Contains("evaluation") && Catch::Contains("not valid JSON"));
  CHECK_THROWS_AS(evaluation_from_json("{\"format\": " + nested(100000) + "}"), dem::InputError);
  CHECK_THROWS_AS(evaluation_from_json("\xff\xfe"), dem::InputError);
}
