// Shared ranges: open and closed ends where the physics puts them, printed as a person writes
// them, and the JSON readers refusing with those words.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <limits>

#include "core/error.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/scene.hpp"
#include "core/io/value_range.hpp"

using Catch::Matchers::Contains;

TEST_CASE("Poisson ratio and Young's modulus ranges have open ends", "[core][io][errors]") {
  const dem::ValueRange& nu = dem::ranges::kPoissonRatio;
  CHECK(nu.contains(0.2));
  CHECK(nu.contains(-0.999999));
  CHECK(nu.contains(0.499999));
  CHECK_FALSE(nu.contains(0.5));  // incompressible: the bulk modulus is infinite
  CHECK_FALSE(nu.contains(-1.0));  // the shear modulus is infinite
  CHECK_FALSE(nu.contains(std::numeric_limits<double>::quiet_NaN()));
  CHECK(nu.text() == "in (-1, 0.5)");
  const dem::ValueRange& E = dem::ranges::kYoungModulus;
  CHECK_FALSE(E.contains(0.0));
  CHECK_FALSE(E.contains(std::numeric_limits<double>::infinity()));
  CHECK(E.contains(std::numeric_limits<double>::denorm_min()));
  CHECK(E.text() == "> 0 Pa");
  CHECK(dem::ranges::kSolverTolerance.text() == "in [1e-14, 0.1]");
}

TEST_CASE("Legacy (min, max) ranges print without the double-precision limits",
          "[core][io][errors]") {
  CHECK(dem::closed_range(std::numeric_limits<double>::min(), std::numeric_limits<double>::max())
            .text() == "> 0");
  CHECK(dem::closed_range(0.0, std::numeric_limits<double>::max()).text() == ">= 0");
  CHECK(dem::closed_range(-1e300, 1e300).text() == "finite");
  CHECK(dem::closed_range(0.0, 10.0).text() == "in [0, 10]");
  const nlohmann::json doc = {{"x", -1.0}};
  dem::JsonFields f(doc, "t.json");
  CHECK_THROWS_WITH(f.number("x", std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::max()),
                    "t.json.x must be a finite number > 0, got -1");
}

TEST_CASE("A scene refuses E* = 1e-300 naming the key and a readable range", "[core][io][errors]") {
  const std::string scene = R"({"format": "dempc-scene", "version": 1, "units": "SI",
    "packing": {"particles": 100}, "materials": {"glass": {"E_star": 1e-300, "K_star": 5}},
    "matrix": "glass"})";
  CHECK_THROWS_WITH(dem::parse_scene(scene, "s.json", "."),
                    Contains("s.json.materials.glass.E_star") && Contains("in [1e-06, 1e+18] Pa"));
  const std::string nu = R"({"format": "dempc-scene", "version": 1, "units": "SI",
    "packing": {"particles": 100},
    "materials": {"glass": {"E_star": 1e11, "K_star": 5, "E": 78e9, "nu": 0.5}},
    "matrix": "glass"})";
  CHECK_THROWS_WITH(dem::parse_scene(nu, "s.json", "."),
                    Contains("materials.glass.nu") && Contains("in (-1, 0.5)"));
}
