// Checked reading of JSON objects: every key named, typed and range-checked, unknown keys refused.
// The one JSON reader of every loader (core/io, calibrate, apps); nlohmann-json stays out of the
// engines' headers (cmake/check_layering.cmake).
// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "core/io/text_file.hpp"
#include "core/io/value_range.hpp"

namespace dem {

/// Reads the members of one JSON object. Every accessor names the full path of the key in its
/// InputError ("scene.json: bonding.gap_ratio must be a number in [0, 10], got -1"); finish()
/// refuses any key that no accessor asked for.
class JsonFields {
 public:
  /// @throws InputError if `object` is not a JSON object. `where` prefixes every message.
  JsonFields(const nlohmann::json& object, std::string where);

  bool has(const std::string& key) const;
  /// A finite number in [min, max]; required.
  double number(const std::string& key, double min, double max);
  /// A finite number in [min, max], or `fallback` when absent.
  double number_or(const std::string& key, double fallback, double min, double max);
  /// A finite number inside `range` (value_range.hpp); required, or `fallback` when absent.
  double number(const std::string& key, const ValueRange& range);
  double number_or(const std::string& key, double fallback, const ValueRange& range);
  /// A whole number in [min, max]; required.
  std::int64_t integer(const std::string& key, std::int64_t min, std::int64_t max);
  std::int64_t integer_or(const std::string& key, std::int64_t fallback, std::int64_t min,
                          std::int64_t max);
  std::string text(const std::string& key);
  std::string text_or(const std::string& key, const std::string& fallback);
  bool flag_or(const std::string& key, bool fallback);
  /// A required member of any type, marked as read.
  const nlohmann::json& member(const std::string& key);
  /// Requires key == expected (e.g. "format", "units").
  void expect(const std::string& key, const std::string& expected);
  /// Path prefix of a member, for nested readers: "<where>.<key>".
  std::string path(const std::string& key) const;
  /// @throws InputError naming the first key that was not read.
  void finish() const;

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  const nlohmann::json& object_;
  std::string where_;
  std::set<std::string> read_;
};

/// Parses JSON text. Every nlohmann exception (syntax errors, but also number overflow such as
/// 1e400, which nlohmann reports as out_of_range) becomes an InputError naming `source`.
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

/// Parses a JSON document from a file. @throws InputError naming the path on I/O or syntax errors.
nlohmann::json read_json_file(const std::string& path);

/// A short, non-recursive rendering of a value for messages: scalars as JSON (strings cut at 60
/// characters), arrays of at most 8 scalars as JSON ("[1.0,2.0]"), other containers by kind and
/// size ("an array of 3 values"), so a deeply nested input cannot exhaust the stack while an
/// error is reported.
std::string shown(const nlohmann::json& value);

}  // namespace dem
