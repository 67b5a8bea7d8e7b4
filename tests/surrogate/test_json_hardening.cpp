// Surrogate model files against hostile input: ModelFileError, never another exception or a crash.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <string>

#include "surrogate/model_io.hpp"

using dem::surrogate::model_from_json;
using dem::surrogate::ModelFileError;

TEST_CASE("Model files with overflowing numbers or deep nesting are ModelFileErrors",
          "[surrogate][io][errors]") {
  // nlohmann reports 1e400 as out_of_range, not parse_error.
  CHECK_THROWS_AS(model_from_json("{\"format\": \"dempc-surrogate\", \"version\": 1e400}"),
                  ModelFileError);
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  CHECK_THROWS_WITH(
      model_from_json("{\"format\": \"dempc-surrogate\", \"version\": " + deep + "}", "m.json"),
      Catch::Contains("m.json") && Catch::Contains("version") && Catch::Contains("array"));
}
