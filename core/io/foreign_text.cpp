// Lines, fields and checked numbers of the foreign packing readers.
// SPDX-License-Identifier: MIT
#include "core/io/foreign_text.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

#include "core/error.hpp"

namespace dem {

std::vector<TextLine> text_lines(std::string_view bytes) {
  std::vector<TextLine> lines;
  std::size_t start = 0, number = 1;
  while (start < bytes.size()) {
    std::size_t end = bytes.find('\n', start);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view text = bytes.substr(start, end - start);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    lines.push_back({number++, text});
    start = end + 1;
  }
  return lines;
}

std::string_view trimmed(std::string_view text) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> split_blanks(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t p = 0;
  while (p < line.size()) {
    while (p < line.size() && (line[p] == ' ' || line[p] == '\t')) ++p;
    const std::size_t start = p;
    while (p < line.size() && line[p] != ' ' && line[p] != '\t') ++p;
    if (p > start) fields.push_back(line.substr(start, p - start));
  }
  return fields;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  if (line.find(',') != std::string_view::npos) {
    std::vector<std::string_view> fields;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(trimmed(line.substr(start, comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return fields;
  }
  return split_blanks(line);
}

bool same_name(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::tolower(static_cast<unsigned char>(a[k])) !=
        std::tolower(static_cast<unsigned char>(b[k]))) {
      return false;
    }
  }
  return true;
}

std::string place_text(const FieldPlace& place) {
  std::string out = "packing file " + *place.source + ", line " + std::to_string(place.line);
  if (place.column > 0) {
    out += ", column " + std::to_string(place.column);
    if (!place.name.empty()) out += " (" + std::string(place.name) + ")";
  }
  return out;
}

void fail_at(const FieldPlace& place, const std::string& what) {
  throw InputError(place_text(place) + ": " + what);
}

namespace {

// The text as shown in a message: quoted, and shortened when long.
std::string quoted(std::string_view text) {
  constexpr std::size_t kShown = 40;
  if (text.size() > kShown) return "\"" + std::string(text.substr(0, kShown)) + "...\"";
  return "\"" + std::string(text) + "\"";
}

}  // namespace

double finite_number(std::string_view text, const FieldPlace& place) {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size() ||
      !std::isfinite(value)) {
    fail_at(place, "must be a finite number, got " + quoted(text));
  }
  return value;
}

double positive_length(std::string_view text, const FieldPlace& place) {
  const double value = finite_number(text, place);
  if (!(value > 0.0)) fail_at(place, "must be a length > 0, got " + quoted(text));
  return value;
}

std::int64_t integer_in(std::string_view text, std::int64_t min, std::int64_t max,
                        const FieldPlace& place) {
  std::int64_t value = 0;
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size() ||
      value < min || value > max) {
    fail_at(place, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                       "], got " + quoted(text));
  }
  return value;
}

void require_columns(const std::vector<std::string_view>& fields,
                     const std::vector<std::string_view>& names, const FieldPlace& line) {
  if (fields.size() == names.size()) return;
  std::string list;
  for (std::string_view name : names) list += (list.empty() ? "" : ", ") + std::string(name);
  std::string what = "has " + std::to_string(fields.size()) + " columns; a row holds " +
                     std::to_string(names.size()) + " (" + list + "): column ";
  if (fields.size() < names.size()) {
    what += std::to_string(fields.size() + 1) + " (" + std::string(names[fields.size()]) +
            ") is missing";
  } else {
    what += std::to_string(names.size() + 1) + " is extra";
  }
  fail_at(line, what);
}

void append_shortest(std::string& out, double value) {
  char buffer[40];
  out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

}  // namespace dem
