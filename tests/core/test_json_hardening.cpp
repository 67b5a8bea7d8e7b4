// JSON loaders of the core (scenes, sweeps, packings) against hostile input: number overflow,
// deep nesting, huge integers and wrong types are InputErrors naming the source, never another
// exception type, a crash or a wrapped value.
// SPDX-License-Identifier: MIT
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/io/scene.hpp"
#include "core/io/sweep_file.hpp"

namespace {

const std::string kScene = R"({
  "format": "dempc-scene", "version": 1, "units": "SI",
  "packing": {"particles": 500, "mean_radius": 1e-4, "seed": 3},
  "materials": {"glass": {"E_star": 1e11, "K_star": 5.6}},
  "matrix": "glass"
})";

const std::string kSweep = R"({
  "format": "dempc-sweep", "version": 1, "reference": "../reference/paper.json",
  "series": [ { "name": "ga", "title": "G/A", "scene": "../scenes/ga_50.json",
                "paper_table": "table5", "fractions": [0.0, 0.25, 0.5] },
              { "name": "gp", "scene": "/abs/gp.json", "fractions": [0.3] } ]
})";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

// `depth` nested arrays around a number.
std::string nested(int depth) { return std::string(depth, '[') + "1" + std::string(depth, ']'); }

}  // namespace

TEST_CASE("Number overflow in any core loader is an InputError, not a JSON library exception",
          "[core][json][errors]") {
  // nlohmann reports 1e400 as out_of_range, not parse_error: both must become InputErrors.
  CHECK_THROWS_AS(dem::parse_scene(replaced(kScene, "1e11", "1e400"), "s.json", "."),
                  dem::InputError);
  CHECK_THROWS_WITH(dem::parse_scene(replaced(kScene, "1e11", "1e400"), "s.json", "."),
                    Catch::Contains("s.json") && Catch::Contains("not valid JSON"));
  CHECK_THROWS_AS(dem::parse_sweep_file(replaced(kSweep, "0.25", "-1e999"), "w.json", "."),
                  dem::InputError);
}

TEST_CASE("Deeply nested values are reported without recursing over them", "[core][json][errors]") {
  // A value 100000 levels deep where a string or number belongs: the message names the key and
  // the kind of value; rendering it whole would recurse 100000 frames deep.
  const std::string deep = nested(100000);
  const std::string scene = replaced(kScene, "\"matrix\": \"glass\"", "\"matrix\": " + deep);
  CHECK_THROWS_WITH(dem::parse_scene(scene, "s.json", "."),
                    Catch::Contains("matrix") && Catch::Contains("an array of 1 values"));
  CHECK_THROWS_WITH(
      dem::parse_sweep_file(replaced(kSweep, "[0.3]", "[" + deep + "]"), "w.json", "."),
      Catch::Contains("series[1].fractions[0]"));
}

TEST_CASE("Integers beyond the signed range are refused, not wrapped", "[core][json][errors]") {
  // 2^64 - 1 would wrap to -1 in a signed conversion.
  CHECK_THROWS_WITH(
      dem::parse_scene(
          replaced(kScene, "\"particles\": 500", "\"particles\": 18446744073709551615"), "s.json",
          "."),
      Catch::Contains("packing.particles") && Catch::Contains("18446744073709551615"));
  CHECK_THROWS_WITH(
      dem::parse_scene(replaced(kScene, "\"seed\": 3", "\"seed\": 18446744073709551615"), "s.json",
                       "."),
      Catch::Contains("packing.seed"));
}

TEST_CASE("Inclusion offsets must be fractions of the cell edges", "[core][json][errors]") {
  const std::string rve = replaced(
      kScene, "\"matrix\": \"glass\"",
      "\"matrix\": \"glass\", \"inclusions\": {\"kind\": \"pore\", \"fraction\": 0.3, \"offset\": "
      "[0.1, 0.2, OFFSET]}");
  CHECK(dem::parse_scene(replaced(rve, "OFFSET", "0.3"), "s.json", ".").rve->spec.offset.z() ==
        0.3);
  for (const char* bad : {"1e300", "-2", "\"x\"", "[0]"}) {
    INFO(bad);
    CHECK_THROWS_WITH(dem::parse_scene(replaced(rve, "OFFSET", bad), "s.json", "."),
                      Catch::Contains("inclusions.offset") && Catch::Contains("[-1, 1]"));
  }
}

TEST_CASE("A sweep file is read with its paths resolved, and bad ones refused naming the key",
          "[core][json][sweep]") {
  const dem::SweepFile s = dem::parse_sweep_file(kSweep, "sweeps/w.json", "sweeps");
  CHECK_FALSE(s.is_free_boundary);
  CHECK(s.reference == "sweeps/../reference/paper.json");
  REQUIRE(s.series.size() == 2);
  CHECK(s.series[0].name == "ga");
  CHECK(s.series[0].title == "G/A");
  CHECK(s.series[0].scene == "sweeps/../scenes/ga_50.json");
  CHECK(s.series[0].paper_table == "table5");
  CHECK(s.series[0].fractions == std::vector<double>{0.0, 0.25, 0.5});
  CHECK(s.series[1].title == "gp");  // the name when absent
  CHECK(s.series[1].scene == "/abs/gp.json");
  const std::pair<std::string, std::string> bad[] = {
      {replaced(kSweep, "dempc-sweep", "dempc-scene"), "w.json.format"},
      {replaced(kSweep, "\"version\": 1", "\"version\": 2"), "w.json.version"},
      {replaced(kSweep, "\"version\": 1", "\"version\": 1, \"extra\": 0"), "w.json.extra"},
      {replaced(kSweep, "0.25", "0.8"), "series[0].fractions[1]"},
      {replaced(kSweep, "0.25", "null"), "series[0].fractions[1]"},
      {replaced(kSweep, "[0.3]", "[]"), "series[1].fractions"},
      {replaced(kSweep, "\"name\": \"gp\"", "\"name\": \"\""), "series[1].name"},
      {replaced(kSweep, "\"title\": \"G/A\"", "\"titel\": \"G/A\""), "series[0].titel"},
      {"{\"format\": \"dempc-sweep\", \"version\": 1, \"series\": []}", "w.json.series"},
      {"[1, 2]", "w.json"},
      {"{\"format\": ", "not valid JSON"},
  };
  for (const auto& [text, names] : bad) {
    INFO(text);
    CHECK_THROWS_AS(dem::parse_sweep_file(text, "w.json", "."), dem::InputError);
    CHECK_THROWS_WITH(dem::parse_sweep_file(text, "w.json", "."), Catch::Contains(names));
  }
  CHECK_THROWS_WITH(dem::load_sweep_file("/nonexistent/w.json"),
                    Catch::Contains("/nonexistent/w.json"));
  // The bundled sweeps are valid.
  for (const char* name : {"paper.json", "ga.json", "gp.json"}) {
    CHECK_NOTHROW(dem::load_sweep_file(std::string(DEM_SOURCE_DIR) + "/data/sweeps/" + name));
  }
}

TEST_CASE("A packing file with an overflowing or deeply nested value is an InputError",
          "[core][json][errors][packing]") {
  const std::string path = "/tmp/dempc-test-packing-" + std::to_string(::getpid()) + ".json";
  const std::string good =
      R"({"format": "dempc-packing", "version": 1, "units": "SI",
          "spec": {"particles": 1, "mean_radius": 1e-4, "radius_ratio": 1,
                   "packing_fraction": 4.18879020478639e-3,
                   "seed": 1},
          "cell": {"edges": [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]]},
          "spheres": {"x": [[5e-4, 5e-4, 5e-4]], "radius": [1e-4]}})";
  auto load = [&](const std::string& text) {
    std::ofstream(path) << text;
    return dem::load_packing(path);
  };
  CHECK(load(good).x.size() == 1);
  CHECK_THROWS_WITH(load(replaced(good, "[1e-4]}", "[1e400]}")), Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(load(replaced(good, "[1e-4]}", "[" + nested(100000) + "]}")),
                    Catch::Contains("spheres.radius[0]") && Catch::Contains("an array"));
  CHECK_THROWS_WITH(load(replaced(good, "[1e-3, 0, 0], ", nested(100000) + ", ")),
                    Catch::Contains("cell.edges[0]"));
  std::remove(path.c_str());
}
