// Scene materials from calibration tables: the scene bonds at the tables' gap unless it sets one.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "calibrate/calibration_table_io.hpp"
#include "calibrate/scene_calibration.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"

using namespace dem::calibrate;
using dem::calibrate::testing::ScratchFolder;

namespace {

PhaseCalibration phase_at_gap(const std::string& name, double gap_ratio) {
  PhaseCalibration p;
  p.name = name;
  p.E_target = 78e9;
  p.nu_target = 0.206;
  p.material = {1.0e11, 5.7, 1.0};
  p.gap_ratio = gap_ratio;
  p.E = 78e9;
  p.nu = 0.206;
  p.G = 32e9;
  p.is_converged = true;
  p.packing.spec.particles = 2000;
  p.packing.origin = "generated";
  p.code_version = "0.1.0";
  p.date = "2025-01-01T00:00:00Z";
  return p;
}

std::string table_at_gap(const ScratchFolder& dir, const std::string& file, double gap_ratio) {
  CalibrationTable table;
  merge_phase(table, phase_at_gap("glass", gap_ratio));
  merge_phase(table, phase_at_gap("alumina", gap_ratio));
  save_calibration_table(table, dir.file(file));
  return dir.file(file);
}

dem::Scene scene_of(const std::string& bonding, const std::string& glass_table,
                    const std::string& alumina_table) {
  return dem::parse_scene(R"({"format": "dempc-scene", "version": 1, "units": "SI",
      "packing": {"particles": 100}, )" +
                              bonding + R"(
      "materials": {"glass": {"calibration": ")" +
                              glass_table + R"("},
                    "alumina": {"calibration": ")" +
                              alumina_table + R"("}},
      "matrix": "glass"})",
                          "scene.json", "/");
}

}  // namespace

TEST_CASE("A scene without a gap bonds at its calibration tables' gap", "[calibrate][scene]") {
  ScratchFolder dir;
  const std::string table = table_at_gap(dir, "t.json", 0.3);
  dem::Scene scene = scene_of("", table, table);
  std::vector<std::string> notes;
  resolve_calibrated_materials(scene, [&](const std::string& line) { notes.push_back(line); });
  CHECK(scene.bonding.gap_ratio == 0.3);
  CHECK(notes.size() == 2);  // one line per material, no warning
  CHECK(scene.calibrations.empty());
  CHECK(scene.materials.at("glass").E_star == 1.0e11);
}

TEST_CASE("A scene's own gap overrides the tables' gap, with a warning", "[calibrate][scene]") {
  ScratchFolder dir;
  const std::string table = table_at_gap(dir, "t.json", 0.3);
  dem::Scene same = scene_of(R"("bonding": {"gap_ratio": 0.3},)", table, table);
  std::vector<std::string> notes;
  resolve_calibrated_materials(same, [&](const std::string& line) { notes.push_back(line); });
  CHECK(notes.size() == 2);
  dem::Scene other = scene_of(R"("bonding": {"gap_ratio": 0.5},)", table, table);
  notes.clear();
  resolve_calibrated_materials(other, [&](const std::string& line) { notes.push_back(line); });
  CHECK(other.bonding.gap_ratio == 0.5);
  REQUIRE(notes.size() == 4);
  CHECK(notes[0].find("overrides") != std::string::npos);
}

TEST_CASE("Tables of different gaps need the scene to choose one", "[calibrate][scene][errors]") {
  ScratchFolder dir;
  dem::Scene scene =
      scene_of("", table_at_gap(dir, "a.json", 0.3), table_at_gap(dir, "b.json", 0.5));
  CHECK_THROWS_WITH(resolve_calibrated_materials(scene, [](const std::string&) {}),
                    Catch::Contains("bonding.gap_ratio"));
}
