// Calibration tables: round trip, merging, lookup, and refusal of bad files naming the key.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "calibrate/calibration_table_io.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::ScratchFolder;

namespace {

PhaseCalibration sample_phase(const std::string& name, double K_star) {
  PhaseCalibration p;
  p.name = name;
  p.E_target = 78e9;
  p.nu_target = 0.206;
  p.material = {1.0093e11 + 0.1234567, K_star, 1.0};
  p.gap_ratio = 0.4;
  p.E = 78.0000001e9;
  p.nu = 0.20600123456789;
  p.G = 32.1e9 / 3.0;  // not representable in few digits: tests exact round trip
  p.E_error = 1.0 / 3.0 * 1e-9;
  p.nu_error = 1.23456789e-6;
  p.coordination = 9.6898;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) p.C(i, j) = 1e9 * (i + 1) + 1e7 * j + 0.1;
  p.is_converged = true;
  p.gap_mode = "coordination";
  p.coordination_target = 9.7;
  p.reachable_nu_min = 0.012;
  p.reachable_nu_max = 0.274;
  p.packing.spec.particles = 20000;
  p.packing.origin = "generated";
  p.evaluations = 6;
  p.computed = 4;
  p.cache_hits = 2;
  p.wall_seconds = 2.5;
  p.code_version = "0.1.0";
  p.date = "2025-01-01T00:00:00Z";
  return p;
}

void check_equal(const PhaseCalibration& a, const PhaseCalibration& b) {
  CHECK(a.name == b.name);
  CHECK(a.E_target == b.E_target);
  CHECK(a.nu_target == b.nu_target);
  CHECK(a.material.E_star == b.material.E_star);
  CHECK(a.material.K_star == b.material.K_star);
  CHECK(a.material.radius_factor == b.material.radius_factor);
  CHECK(a.gap_ratio == b.gap_ratio);
  CHECK(a.interface_rule == b.interface_rule);
  CHECK(a.E == b.E);
  CHECK(a.nu == b.nu);
  CHECK(a.G == b.G);
  CHECK(a.E_error == b.E_error);
  CHECK(a.nu_error == b.nu_error);
  CHECK(a.coordination == b.coordination);
  CHECK(a.C == b.C);
  CHECK(a.is_converged == b.is_converged);
  CHECK(a.gap_mode == b.gap_mode);
  CHECK(a.coordination_target == b.coordination_target);
  CHECK(a.reachable_nu_min == b.reachable_nu_min);
  CHECK(a.reachable_nu_max == b.reachable_nu_max);
  CHECK(a.K_min == b.K_min);
  CHECK(a.K_max == b.K_max);
  CHECK(a.gap_min == b.gap_min);
  CHECK(a.gap_max == b.gap_max);
  CHECK(a.packing.spec.particles == b.packing.spec.particles);
  CHECK(a.packing.spec.seed == b.packing.spec.seed);
  CHECK(a.packing.spec.mean_radius == b.packing.spec.mean_radius);
  CHECK(a.packing.origin == b.packing.origin);
  CHECK(a.solver_tolerance == b.solver_tolerance);
  CHECK(a.evaluations == b.evaluations);
  CHECK(a.computed == b.computed);
  CHECK(a.cache_hits == b.cache_hits);
  CHECK(a.wall_seconds == b.wall_seconds);
  CHECK(a.code_version == b.code_version);
  CHECK(a.date == b.date);
}

// The message of the InputError that parsing `doc` raises.
std::string refusal(const nlohmann::json& doc) {
  try {
    parse_calibration_table(doc.dump(), "table.json");
  } catch (const dem::InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("A table round-trips through save and load bit for bit", "[calibrate][table]") {
  ScratchFolder dir;
  CalibrationTable table;
  table.phases = {sample_phase("glass", 5.69), sample_phase("alumina", 12.2)};
  const std::string path = dir.file("paper.json");
  save_calibration_table(table, path);
  const CalibrationTable back = load_calibration_table(path);
  REQUIRE(back.phases.size() == 2);
  check_equal(table.phases[0], back.phases[0]);
  check_equal(table.phases[1], back.phases[1]);
  CHECK(calibration_table_json(back) == calibration_table_json(table));
}

TEST_CASE("Merging replaces the phase of the same name and keeps the others",
          "[calibrate][table]") {
  ScratchFolder dir;
  const std::string path = dir.file("new/folder/t.json");
  merge_into_table_file(path, {sample_phase("glass", 5.0), sample_phase("alumina", 12.0)});
  const CalibrationTable t = merge_into_table_file(path, {sample_phase("glass", 5.69)});
  REQUIRE(t.phases.size() == 2);
  CHECK(t.phases[0].name == "glass");
  CHECK(t.phases[0].material.K_star == 5.69);
  CHECK(t.phases[1].name == "alumina");
  const CalibrationTable back = load_calibration_table(path);
  CHECK(find_phase(back, "glass").material.K_star == 5.69);
  CHECK(find_phase(back, "alumina").material.K_star == 12.0);
  CHECK(has_phase(back, "alumina"));
  CHECK_FALSE(has_phase(back, "steel"));
  // Nothing but the table is left in the folder (the merge lock is on the folder itself).
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path() / "new/folder")) {
    (void)entry;
    ++files;
  }
  CHECK(files == 1);
}

TEST_CASE("Looking up a missing phase names the phases there are", "[calibrate][table][errors]") {
  CalibrationTable t;
  t.phases = {sample_phase("glass", 5.69)};
  CHECK_THROWS_AS(find_phase(t, "steel"), dem::InputError);
  CHECK_THROWS_WITH(find_phase(t, "steel"),
                    Catch::Contains("\"steel\"") && Catch::Contains("\"glass\""));
}

TEST_CASE("Bad table files are refused, naming the key", "[calibrate][table][errors]") {
  CalibrationTable t;
  t.phases = {sample_phase("glass", 5.69)};
  const nlohmann::json good = nlohmann::json::parse(calibration_table_json(t));
  REQUIRE(refusal(good) == "accepted");

  nlohmann::json doc = good;
  doc["phases"][0]["local"]["K_star_typo"] = 5.0;
  CHECK_THAT(refusal(doc), Catch::Contains("table.json.phases[0].local.K_star_typo") &&
                               Catch::Contains("not a known key"));

  doc = good;
  doc["phases"][0]["achieved"]["nu"] = nullptr;  // what a NaN becomes in JSON
  CHECK_THAT(refusal(doc), Catch::Contains("phases[0].achieved.nu"));

  doc = good;
  doc["version"] = 2;
  CHECK_THAT(refusal(doc), Catch::Contains("table.json.version"));

  doc = good;
  doc["format"] = "dempc-result";
  CHECK_THAT(refusal(doc), Catch::Contains("table.json.format"));

  doc = good;
  doc["phases"][0]["local"].erase("E_star");
  CHECK_THAT(refusal(doc), Catch::Contains("phases[0].local.E_star") && Catch::Contains("missing"));

  doc = good;
  doc["phases"][0]["targets"]["nu"] = 0.7;
  CHECK_THAT(refusal(doc), Catch::Contains("phases[0].targets.nu"));

  doc = good;
  doc["phases"][0]["definitions"]["gap_ratio"] = "of the diameter";
  CHECK_THAT(refusal(doc), Catch::Contains("phases[0].definitions.gap_ratio"));

  doc = good;
  doc["phases"].push_back(good["phases"][0]);
  CHECK_THAT(refusal(doc), Catch::Contains("phases[1].name") && Catch::Contains("twice"));

  CHECK_THROWS_AS(parse_calibration_table("{ not json", "t.json"), dem::InputError);
  CHECK_THROWS_AS(load_calibration_table("/nonexistent/folder/table.json"), dem::InputError);
}

TEST_CASE("A merge into an invalid table file leaves it untouched", "[calibrate][table][errors]") {
  ScratchFolder dir;
  const std::string path = dir.file("t.json");
  std::ofstream(path) << "{\"format\": \"dempc-calibration\", \"version\": 1, \"units\": \"SI\", "
                         "\"phases\": [], \"extra\": 1}\n";
  CHECK_THROWS_WITH(merge_into_table_file(path, {sample_phase("glass", 5.69)}),
                    Catch::Contains("extra"));
  const nlohmann::json after = dem::read_json_file(path);
  CHECK(after.contains("extra"));
}

TEST_CASE("The committed paper table holds glass and alumina within tolerance",
          "[calibrate][table][regression]") {
  // data/calibrations/paper.json is what the two-phase RVE work reads instead of recalibrating.
  const CalibrationTable t = load_calibration_table(DEM_SOURCE_DIR "/data/calibrations/paper.json");
  for (const auto& [name, E, nu] :
       {std::tuple<const char*, double, double>{"glass", 78e9, 0.206}, {"alumina", 340e9, 0.24}}) {
    const PhaseCalibration& p = find_phase(t, name);
    INFO(name);
    CHECK(p.is_converged);
    CHECK(p.E_target == E);
    CHECK(p.nu_target == nu);
    CHECK(std::abs(p.nu - nu) <= 1e-4);
    CHECK(std::abs(p.E - E) <= 1e-4 * E);
    CHECK(p.gap_ratio == 0.4);
    CHECK(p.packing.spec.particles == 20000);
    CHECK(p.packing.spec.seed == 1);
  }
}

TEST_CASE("A table carries a checksum; a hand-edited valid value is refused, naming the file",
          "[calibrate][table][errors]") {
  ScratchFolder dir;
  const std::string path = dir.file("t.json");
  CalibrationTable t;
  t.phases = {sample_phase("glass", 5.69), sample_phase("alumina", 3.1)};
  save_calibration_table(t, path);
  const nlohmann::json good = dem::read_json_file(path);
  REQUIRE(good.contains("checksum"));
  CHECK(load_calibration_table(path).has_checksum);

  // Re-indenting changes no value: still accepted.
  std::ofstream(path) << good.dump(7);
  CHECK(load_calibration_table(path).phases.size() == 2);

  nlohmann::json edited = good;
  edited["phases"][0]["local"]["K_star"] = 5.70;  // valid JSON, valid range, wrong
  std::ofstream(path) << edited.dump(2);
  CHECK_THROWS_WITH(load_calibration_table(path),
                    Catch::Contains(path + ".checksum") && Catch::Contains("edited or damaged"));
  // Merging into it refuses too, and leaves it as it was.
  CHECK_THROWS_AS(merge_into_table_file(path, {sample_phase("zirconia", 2.0)}), dem::InputError);
  CHECK(dem::read_json_file(path) == edited);
}

TEST_CASE("A table without checksum is accepted and gets one on its next write",
          "[calibrate][table]") {
  // Migration rule for tables written before checksums: accepted (with a warning on stderr),
  // and the next merge writes the checksum.
  ScratchFolder dir;
  const std::string path = dir.file("old.json");
  CalibrationTable t;
  t.phases = {sample_phase("glass", 5.69)};
  nlohmann::json old = nlohmann::json::parse(calibration_table_json(t));
  old.erase("checksum");
  std::ofstream(path) << old.dump(2);
  const CalibrationTable loaded = load_calibration_table(path);
  CHECK_FALSE(loaded.has_checksum);
  CHECK(loaded.phases[0].material.K_star == 5.69);
  merge_into_table_file(path, {sample_phase("alumina", 3.1)});
  const CalibrationTable merged = load_calibration_table(path);
  CHECK(merged.has_checksum);
  CHECK(merged.phases.size() == 2);
}
