// Ranges of user-given quantities and their human-readable form.
// SPDX-License-Identifier: MIT
#include "core/io/value_range.hpp"

#include <cmath>
#include <sstream>

namespace dem {
namespace {

bool is_unbounded(double end) { return !std::isfinite(end) || std::abs(end) >= 1e300; }

std::string number(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

}  // namespace

bool ValueRange::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (is_min_open ? !(x > min) : !(x >= min)) return false;
  if (is_max_open ? !(x < max) : !(x <= max)) return false;
  return true;
}

std::string ValueRange::text() const {
  const bool has_min = !is_unbounded(min), has_max = !is_unbounded(max);
  std::string t;
  if (has_min && has_max) {
    t = std::string("in ") + (is_min_open ? "(" : "[") + number(min) + ", " + number(max) +
        (is_max_open ? ")" : "]");
  } else if (has_min) {
    t = (is_min_open ? "> " : ">= ") + number(min);
  } else if (has_max) {
    t = (is_max_open ? "< " : "<= ") + number(max);
  } else {
    t = "finite";
  }
  if (*unit) t += std::string(" ") + unit;
  return t;
}

ValueRange closed_range(double min, double max) {
  ValueRange r{min, max, false, false, ""};
  // The smallest positive normal double (or 1e-300) as a lower end means "positive".
  if (min > 0.0 && min <= 1e-300) {
    r.min = 0.0;
    r.is_min_open = true;
  }
  if (is_unbounded(max)) r.max = std::numeric_limits<double>::infinity();
  if (is_unbounded(min)) r.min = -std::numeric_limits<double>::infinity();
  return r;
}

}  // namespace dem
