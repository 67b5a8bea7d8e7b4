// The direct JSON packing reader against the strict parse-tree reader: bitwise equal packings on
// every valid form, and every defect left to the strict reader, which names it.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/io/packing_json.hpp"

namespace {

bool same_bits(const dem::Packing& a, const dem::Packing& b) {
  auto same = [](const void* p, const void* q, std::size_t bytes) {
    return bytes == 0 || std::memcmp(p, q, bytes) == 0;
  };
  const dem::PackingSpec &s = a.spec, &t = b.spec;
  return a.x.size() == b.x.size() && a.radius.size() == b.radius.size() &&
         same(a.x.data(), b.x.data(), a.x.size() * sizeof(Eigen::Vector3d)) &&
         same(a.radius.data(), b.radius.data(), a.radius.size() * sizeof(double)) &&
         same(a.cell.h().data(), b.cell.h().data(), 9 * sizeof(double)) &&
         s.particles == t.particles && s.seed == t.seed &&
         same(&s.mean_radius, &t.mean_radius, sizeof(double)) &&
         same(&s.radius_ratio, &t.radius_ratio, sizeof(double)) &&
         same(&s.packing_fraction, &t.packing_fraction, sizeof(double));
}

// A document with the given members of spec, cell and spheres (JSON text of their values).
std::string document(
    const std::string& x = "[[0.1, 0.2, 0.3], [0.6, 0.7, 0.8]]",
    const std::string& radius = "[0.1, 0.12]",
    const std::string& edges = "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]",
    const std::string& version = "1") {
  return "{\"format\": \"dempc-packing\", \"version\": " + version +
         ", \"units\": \"SI\", \"spec\": {\"particles\": 2, \"mean_radius\": 0.11, "
         "\"radius_ratio\": 1.2, \"packing_fraction\": 0.01, \"seed\": 7}, \"cell\": {\"edges\": " +
         edges + "}, \"spheres\": {\"x\": " + x + ", \"radius\": " + radius + "}}";
}

}  // namespace

TEST_CASE("The direct JSON packing reader gives bitwise the parse tree's packing in every form",
          "[core][packing][io]") {
  const std::vector<std::pair<const char*, std::string>> forms = {
      {"the writer's form", document()},
      {"keys in another order, other whitespace",
       "\r\n\t{ \"spheres\" :{\"radius\":[0.1,0.12],\"x\":[[0.1,0.2,0.3],[0.6,0.7,0.8]]},"
       "\"cell\":{\"edges\":[[1.0,0,0],[0,1.0,0],[0,0,1.0]]},\"units\":\"SI\",\"spec\":{\"seed\":7,"
       "\"packing_fraction\":0.01,\"radius_ratio\":1.2,\"mean_radius\":0.11,\"particles\":2},"
       "\"version\":1,\"format\":\"dempc-packing\"} \n"},
      // "-0" is the integer 0 to the parse tree (+0.0); "-0.0" keeps its sign.
      {"integers, signed zeros", document("[[0, -0, 3], [-0.0, 1, 0]]", "[1, 2]")},
      {"exponents and long mantissas",
       document("[[1e-1, 2.5E-1, 3.0e+0], [0.60000000000000000000000001, 7E-1, 8e-1]]",
                "[1.0e-1, 0.11999999999999999555910790149937383830547332763671875]")},
      {"integers beyond 64 bits", document("[[123456789012345678901234567890, 0.5, 0.5], "
                                           "[-98765432109876543210987654321, 0.5, 0.5]]")},
      {"a sheared cell and no spheres",
       document("[]", "[]", "[[1.0, 0.0, 0.0], [0.3, 1.0, 0.0], [-0.2, 0.1, 1.0]]")},
  };
  for (const auto& [name, text] : forms) {
    INFO(name);
    const std::optional<dem::Packing> direct = dem::read_packing_json_direct(text);
    REQUIRE(direct.has_value());
    CHECK(same_bits(*direct, dem::read_packing_json_tree(text, "p.json")));
  }
}

TEST_CASE(
    "The direct JSON packing reader declines every defect and unusual form; the strict "
    "reader names the defect",
    "[core][packing][io]") {
  // Each is declined; where the strict reader refuses, its message names the part.
  const std::vector<std::tuple<const char*, std::string, const char*>> cases = {
      {"not JSON", "{\"format\": ", "not valid JSON"},
      {"trailing text", document() + " x", "not valid JSON"},
      {"a leading zero", document("[[01, 0.2, 0.3], [0.6, 0.7, 0.8]]"), "not valid JSON"},
      {"a bare fraction", document("[[.5, 0.2, 0.3], [0.6, 0.7, 0.8]]"), "not valid JSON"},
      {"a plus sign", document("[[+1, 0.2, 0.3], [0.6, 0.7, 0.8]]"), "not valid JSON"},
      {"an empty exponent", document("[[1e, 0.2, 0.3], [0.6, 0.7, 0.8]]"), "not valid JSON"},
      {"an overflowing number", document("[[1e400, 0.2, 0.3], [0.6, 0.7, 0.8]]"),
       "number overflow"},
      {"two numbers for a centre", document("[[0.1, 0.2], [0.6, 0.7, 0.8]]"), "spheres.x[0]"},
      {"a string for a coordinate", document("[[\"0.1\", 0.2, 0.3], [0.6, 0.7, 0.8]]"),
       "spheres.x[0]"},
      {"a zero radius", document("[[0.1, 0.2, 0.3], [0.6, 0.7, 0.8]]", "[0.1, 0.0]"),
       "spheres.radius[1] must be a finite length > 0 m"},
      {"fewer radii than centres", document("[[0.1, 0.2, 0.3], [0.6, 0.7, 0.8]]", "[0.1]"),
       "spheres.radius has 1"},
      {"version 1.0", document().replace(document().find("\"version\": 1"), 12, "\"version\": 1.0"),
       "version must be 1"},
      {"version 2",
       document("[[0.1, 0.2, 0.3], [0.6, 0.7, 0.8]]", "[0.1, 0.12]",
                "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]", "2"),
       "version must be 1"},
      {"a left-handed cell",
       document("[[0.1, 0.2, 0.3], [0.6, 0.7, 0.8]]", "[0.1, 0.12]",
                "[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]"),
       "cell.edges"},
      {"an unknown key", document().substr(0, document().size() - 1) + ", \"extra\": 1}",
       "unknown key \"extra\""},
      // Valid documents in forms only the parse tree takes: it reads them.
      {"an escaped string", document().replace(document().find("\"SI\""), 4, "\"\\u0053I\""),
       nullptr},
      {"a byte order mark", "\xEF\xBB\xBF" + document(), nullptr},
  };
  for (const auto& [name, text, part] : cases) {
    INFO(name);
    CHECK_FALSE(dem::read_packing_json_direct(text).has_value());
    if (part == nullptr) {
      CHECK(dem::read_packing_json_tree(text, "p.json").x.size() == 2);
      continue;
    }
    try {
      dem::read_packing_json_tree(text, "p.json");
      FAIL("the strict reader accepted it");
    } catch (const dem::InputError& e) {
      CHECK_THAT(std::string(e.what()), Catch::Matchers::Contains("packing file p.json") &&
                                            Catch::Matchers::Contains(part));
    }
  }
  // A valid document with a duplicate key: the parse tree decides which value counts.
  const std::string duplicate =
      document().substr(0, document().size() - 1) + ", \"units\": \"SI\"}";
  CHECK_FALSE(dem::read_packing_json_direct(duplicate).has_value());
}
