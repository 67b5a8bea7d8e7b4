// Timing helpers: median of odd and even counts, elapsed time, UTC stamp format.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <regex>

#include "core/timing.hpp"

TEST_CASE("median takes the middle value, or the mean of the two middle ones", "[timing]") {
  CHECK(dem::median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(dem::median({4.0, 1.0, 3.0, 2.0}) == 2.5);
  CHECK(dem::median({7.0}) == 7.0);
}

TEST_CASE("seconds_since counts forward from its start", "[timing]") {
  const auto start = std::chrono::steady_clock::now();
  CHECK(dem::seconds_since(start) >= 0.0);
  CHECK(dem::seconds_since(start - std::chrono::seconds(2)) >= 2.0);
}

TEST_CASE("utc_now is an ISO 8601 UTC stamp", "[timing]") {
  CHECK(std::regex_match(dem::utc_now(), std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z)")));
}
