// Scene keys of RVEs: inclusions, pore and interface rules, material moduli, reference.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "core/io/scene.hpp"

namespace {

std::string scene_text(const std::string& inclusions, const std::string& bonding = "") {
  return R"({"format": "dempc-scene", "version": 1, "units": "SI",
    "packing": {"particles": 100, "seed": 1},)" +
         (bonding.empty() ? std::string() : R"("bonding": )" + bonding + ",") +
         R"("materials": {"glass": {"E_star": 1e11, "K_star": 5.7, "E": 78e9, "nu": 0.206},
                    "alumina": {"E_star": 5e11, "K_star": 12.2}},
    "matrix": "glass", "inclusions": )" +
         inclusions + R"(, "reference": {"file": "ref.json", "case": "ga_50"}})";
}

}  // namespace

TEST_CASE("RVE scenes read inclusions, rules, moduli and references", "[core][rve][scene]") {
  const dem::Scene s = dem::parse_scene(
      scene_text(R"({"layout": "fcc", "fraction": 0.5, "material": "alumina"})"), "t.json", "/d");
  REQUIRE(s.rve);
  CHECK(s.rve->spec.layout == dem::InclusionLayout::fcc);
  CHECK(s.rve->spec.fraction == 0.5);
  CHECK(s.rve->material == "alumina");
  CHECK(s.rve->rules.interface == dem::InterfaceRule::majority);  // the RVE defaults
  CHECK(s.rve->rules.pore == dem::PoreRule::fibre);
  REQUIRE(s.moduli.count("glass"));
  CHECK(s.moduli.at("glass").E == Approx(78e9));
  CHECK(s.moduli.count("alumina") == 0);
  REQUIRE(s.reference);
  CHECK(s.reference->file == "/d/ref.json");
  const dem::Scene paper =
      dem::parse_scene(scene_text(R"({"kind": "pore", "fraction": 0.3, "offset": [0.1, 0.2, 0.3]})",
                                  R"({"interface_rule": "matrix", "pore_rule": "centre"})"),
                       "t.json", "/d");
  CHECK(paper.rve->spec.kind == dem::InclusionKind::pore);
  CHECK(paper.rve->spec.offset.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  CHECK(paper.rve->rules.interface == dem::InterfaceRule::matrix);
  CHECK(paper.rve->rules.pore == dem::PoreRule::centre);
}

TEST_CASE("RVE scenes refuse bad inclusion keys", "[core][rve][scene][errors]") {
  CHECK_THROWS_AS(dem::parse_scene(scene_text(R"({"fraction": 0.5})"), "t", "/"),
                  dem::InputError);  // solid inclusions need a material
  CHECK_THROWS_AS(
      dem::parse_scene(scene_text(R"({"fraction": 0.5, "material": "steel"})"), "t", "/"),
      dem::InputError);
  CHECK_THROWS_AS(
      dem::parse_scene(scene_text(R"({"fraction": 0.8, "material": "alumina"})"), "t", "/"),
      dem::InputError);  // above FCC close packing
  CHECK_THROWS_AS(
      dem::parse_scene(scene_text(R"({"fraction": 0.5, "material": "alumina", "radius": 1})"), "t",
                       "/"),
      dem::InputError);  // unknown key
  CHECK_THROWS_AS(dem::parse_scene(scene_text(R"({"kind": "pore", "fraction": 0.3})",
                                              R"({"pore_rule": "middle"})"),
                                   "t", "/"),
                  dem::InputError);
}

TEST_CASE("Scene materials may refer to a calibration table", "[core][rve][scene]") {
  const std::string text = R"({"format": "dempc-scene", "version": 1, "units": "SI",
    "packing": {"particles": 100},
    "materials": {"glass": {"calibration": "../calibrations/paper.json"},
                  "alu": {"calibration": "/abs/t.json", "phase": "alumina"}},
    "matrix": "glass",
    "inclusions": {"fraction": 0.5, "material": "alu"}})";
  const dem::Scene s = dem::parse_scene(text, "t.json", "/d/scenes");
  REQUIRE(s.calibrations.size() == 2);
  CHECK(s.calibrations.at("glass").file == "/d/scenes/../calibrations/paper.json");
  CHECK(s.calibrations.at("glass").phase == "glass");
  CHECK(s.calibrations.at("alu").file == "/abs/t.json");
  CHECK(s.calibrations.at("alu").phase == "alumina");
  // Unresolved, the material cannot be used by mistake.
  CHECK(std::isnan(s.materials.at("glass").E_star));
  CHECK_THROWS_AS(dem::validate(s.materials.at("glass"), "materials.glass"), dem::InputError);
}
