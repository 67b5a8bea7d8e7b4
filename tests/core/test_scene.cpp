// Scene files: every bad key is refused with a message that names it.
#include <catch2/catch.hpp>
#include <string>

#include "core/error.hpp"
#include "core/io/scene.hpp"

namespace {

const std::string kGood = R"({
  "format": "dempc-scene", "version": 1, "units": "SI",
  "packing": {"particles": 500, "mean_radius": 1e-4, "seed": 3},
  "bonding": {"gap_ratio": 0.4},
  "materials": {"glass": {"E_star": 1e11, "K_star": 5.6}},
  "matrix": "glass",
  "solver": {"tolerance": 1e-6}
})";

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

void check_refused(const std::string& text, const std::string& names) {
  INFO(text);
  CHECK_THROWS_AS(dem::parse_scene(text, "scene.json", "."), dem::InputError);
  CHECK_THROWS_WITH(dem::parse_scene(text, "scene.json", "."), Catch::Contains(names));
}

}  // namespace

TEST_CASE("A good scene is read with its values and defaults", "[core][scene]") {
  const dem::Scene s = dem::parse_scene(kGood, "scene.json", ".");
  REQUIRE(s.generate);
  CHECK(s.generate->particles == 500);
  CHECK(s.generate->seed == 3);
  CHECK(s.generate->radius_ratio == 1.66);
  CHECK(s.bonding.gap_ratio == 0.4);
  CHECK(s.materials.at("glass").K_star == 5.6);
  CHECK(s.materials.at("glass").radius_factor == 1.0);
  CHECK(s.solver.tolerance == 1e-6);
}

TEST_CASE("Bad scenes are refused naming the field", "[core][scene][errors]") {
  check_refused(replaced(R"("matrix": "glass",)", ""), "matrix");
  check_refused(replaced(R"("mean_radius": 1e-4)", R"("mean_radius": -1e-4)"),
                "packing.mean_radius");
  check_refused(replaced(R"("K_star": 5.6)", R"("K_star": 0)"), "materials.glass.K_star");
  check_refused(replaced(R"("K_star": 5.6)", R"("K_star": -2)"), "materials.glass.K_star");
  check_refused(replaced(R"("E_star": 1e11)", R"("E_star": "big")"), "materials.glass.E_star");
  check_refused(replaced(R"("gap_ratio": 0.4)", R"("gap_ratio": -0.1)"), "bonding.gap_ratio");
  check_refused(replaced(R"("units": "SI")", R"("units": "mm")"), "units");
  check_refused(replaced(R"("version": 1)", R"("version": 2)"), "version");
  check_refused(replaced(R"("seed": 3)", R"("seed": 3, "colour": "red")"), "packing.colour");
  check_refused(replaced(R"("matrix": "glass")", R"("matrix": "steel")"), "matrix");
  check_refused(replaced(R"("tolerance": 1e-6)", R"("tolerance": 0)"), "solver.tolerance");
  check_refused("{\"format\": ", "not valid JSON");
}
