// Phase target files: layout, per-phase gap choices and refusals naming the key.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <fstream>

#include "calibrate/phase_targets_io.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::ScratchFolder;

namespace {

std::string write(const ScratchFolder& dir, const std::string& phases) {
  const std::string path = dir.file("phases.json");
  std::ofstream(path) << "{\"format\": \"dempc-phases\", \"version\": 1, \"units\": \"SI\", "
                         "\"phases\": "
                      << phases << "}";
  return path;
}

}  // namespace

TEST_CASE("A phases file gives each phase its targets and gap choice", "[calibrate][phases]") {
  ScratchFolder dir;
  const auto phases = load_phase_targets(write(dir, R"([{"name": "glass", "E": 78e9, "nu": 0.206},
               {"name": "alumina", "E": 3.4e11, "nu": 0.24, "gap_ratio": 0.5},
               {"name": "z", "E": 1e11, "nu": 0.1, "coordination": 9},
               {"name": "f", "E": 1e11, "nu": 0.2, "free_gap": true, "modulus_ratio": 1.2}])"));
  REQUIRE(phases.size() == 4);
  CHECK(phases[0].target.name == "glass");
  CHECK(phases[0].target.E == 78e9);
  CalibrationOptions base;
  base.gap_ratio = 0.3;
  CHECK(options_for(phases[0], base).gap_ratio == 0.3);
  CHECK(options_for(phases[1], base).gap_ratio == 0.5);
  CHECK(options_for(phases[2], base).gap_mode == GapMode::coordination);
  CHECK(options_for(phases[2], base).coordination == 9.0);
  CHECK(options_for(phases[3], base).gap_mode == GapMode::free);
  CHECK(options_for(phases[3], base).modulus_ratio == 1.2);
}

TEST_CASE("Bad phases files are refused, naming the key", "[calibrate][phases][errors]") {
  ScratchFolder dir;
  CHECK_THROWS_WITH(
      load_phase_targets(write(dir, R"([{"name": "g", "E": 78e9, "nu": 0.2, "Nu": 1}])")),
      Catch::Contains("phases[0].Nu") && Catch::Contains("not a known key"));
  CHECK_THROWS_WITH(load_phase_targets(write(dir, R"([{"name": "g", "E": -78e9, "nu": 0.2}])")),
                    Catch::Contains("phases[0].E"));
  CHECK_THROWS_WITH(load_phase_targets(write(dir, R"([{"name": "g", "E": 78e9, "nu": 0.6}])")),
                    Catch::Contains("phases[0].nu"));
  CHECK_THROWS_WITH(load_phase_targets(write(dir, R"([{"name": "g", "E": 78e9}])")),
                    Catch::Contains("phases[0].nu") && Catch::Contains("missing"));
  CHECK_THROWS_WITH(
      load_phase_targets(write(
          dir, R"([{"name": "g", "E": 1e9, "nu": 0.2, "gap_ratio": 0.4, "coordination": 9}])")),
      Catch::Contains("at most one"));
  CHECK_THROWS_WITH(load_phase_targets(write(dir, R"([{"name": "g", "E": 1e9, "nu": 0.2},
                                                       {"name": "g", "E": 2e9, "nu": 0.2}])")),
                    Catch::Contains("phases[1].name") && Catch::Contains("twice"));
  CHECK_THROWS_WITH(load_phase_targets(write(dir, "[]")), Catch::Contains("non-empty"));
  CHECK_THROWS_AS(load_phase_targets(dir.file("missing.json")), dem::InputError);
}
