// Checked JSON member access and atomic file writes.
// SPDX-License-Identifier: MIT
#include "core/io/json_fields.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace dem {
namespace {

// "in [1, 64]", ">= 0" (no upper end but the type's), "= 1" (one allowed value).
std::string whole_range(std::int64_t min, std::int64_t max) {
  if (min == max) return "= " + std::to_string(min);
  if (max == INT64_MAX) return ">= " + std::to_string(min);
  return "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
}

}  // namespace

JsonFields::JsonFields(const nlohmann::json& object, std::string where)
    : object_(object), where_(std::move(where)) {
  if (!object_.is_object()) throw InputError(where_ + " must be a JSON object");
}

std::string JsonFields::path(const std::string& key) const { return where_ + "." + key; }

void JsonFields::fail(const std::string& key, const std::string& what) const {
  throw InputError(path(key) + " " + what);
}

bool JsonFields::has(const std::string& key) const { return object_.contains(key); }

const nlohmann::json& JsonFields::member(const std::string& key) {
  if (!object_.contains(key)) fail(key, "is required but missing");
  read_.insert(key);
  return object_.at(key);
}

double JsonFields::number(const std::string& key, double min, double max) {
  const nlohmann::json& v = member(key);
  if (!v.is_number()) fail(key, "must be a number, got " + shown(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < min || x > max) {
    std::ostringstream msg;
    msg << "must be a finite number " << closed_range(min, max).text() << ", got " << x;
    fail(key, msg.str());
  }
  return x;
}

double JsonFields::number(const std::string& key, const ValueRange& range) {
  const nlohmann::json& v = member(key);
  if (!v.is_number()) fail(key, "must be a number, got " + shown(v));
  const double x = v.get<double>();
  if (!range.contains(x)) {
    std::ostringstream msg;
    msg << "must be a finite number " << range.text() << ", got " << x;
    fail(key, msg.str());
  }
  return x;
}

double JsonFields::number_or(const std::string& key, double fallback, const ValueRange& range) {
  return has(key) ? number(key, range) : fallback;
}

double JsonFields::number_or(const std::string& key, double fallback, double min, double max) {
  return has(key) ? number(key, min, max) : fallback;
}

std::int64_t JsonFields::integer(const std::string& key, std::int64_t min, std::int64_t max) {
  const nlohmann::json& v = member(key);
  if (!v.is_number_integer()) fail(key, "must be a whole number, got " + shown(v));
  // An unsigned value above INT64_MAX would wrap to a negative one in get<std::int64_t>().
  if (v.is_number_unsigned() &&
      (max < 0 || v.get<std::uint64_t>() > static_cast<std::uint64_t>(max))) {
    fail(key, "must be a whole number " + whole_range(min, max) + ", got " + shown(v));
  }
  const std::int64_t x = v.get<std::int64_t>();
  if (x < min || x > max) {
    fail(key, "must be a whole number " + whole_range(min, max) + ", got " + std::to_string(x));
  }
  return x;
}

std::int64_t JsonFields::integer_or(const std::string& key, std::int64_t fallback, std::int64_t min,
                                    std::int64_t max) {
  return has(key) ? integer(key, min, max) : fallback;
}

std::string JsonFields::text(const std::string& key) {
  const nlohmann::json& v = member(key);
  if (!v.is_string()) fail(key, "must be a string, got " + shown(v));
  return v.get<std::string>();
}

std::string JsonFields::text_or(const std::string& key, const std::string& fallback) {
  return has(key) ? text(key) : fallback;
}

bool JsonFields::flag_or(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  const nlohmann::json& v = member(key);
  if (!v.is_boolean()) fail(key, "must be true or false, got " + shown(v));
  return v.get<bool>();
}

void JsonFields::expect(const std::string& key, const std::string& expected) {
  const std::string got = text(key);
  if (got != expected) fail(key, "must be \"" + expected + "\", got \"" + got + "\"");
}

void JsonFields::finish() const {
  for (const auto& item : object_.items()) {
    if (!read_.count(item.key())) {
      throw InputError(path(item.key()) + " is not a known key");
    }
  }
}

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON (" + e.what() + ")");
  }
}

nlohmann::json read_json_file(const std::string& path) {
  return parse_json_text(read_text_file(path), path);
}

std::string shown(const nlohmann::json& value) {
  if (value.is_array()) {
    // A short array of scalars is shown as it is (one level deep, so still non-recursive).
    const bool is_flat =
        value.size() <= 8 && std::all_of(value.begin(), value.end(),
                                         [](const nlohmann::json& v) { return v.is_primitive(); });
    std::string text = is_flat ? value.dump() : std::string();
    if (!is_flat || text.size() > 60) {
      return "an array of " + std::to_string(value.size()) + " values";
    }
    return text;
  }
  if (value.is_object()) return "an object with " + std::to_string(value.size()) + " keys";
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

}  // namespace dem
