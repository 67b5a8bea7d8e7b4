// Internal to the foreign packing readers: lines, fields and numbers of text packing files, with
// errors that name the file, the line and the column.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dem {

/// One line of a text file: its 1-based number and its text without the line end.
struct TextLine {
  std::size_t number = 0;
  std::string_view text;
};

/// The lines of `bytes` ("\n" or "\r\n" ends).
std::vector<TextLine> text_lines(std::string_view bytes);

/// Fields of a line: split at commas when the line holds one (each field trimmed, empty fields
/// kept), else at runs of blanks and tabs.
std::vector<std::string_view> split_fields(std::string_view line);

/// Fields of a line separated by runs of blanks and tabs.
std::vector<std::string_view> split_blanks(std::string_view line);

/// `text` without leading and trailing blanks, tabs and carriage returns.
std::string_view trimmed(std::string_view text);

/// True if `a` and `b` are equal ignoring ASCII case.
bool same_name(std::string_view a, std::string_view b);

/// Where a value sits, for messages: "packing file F, line L, column C (name)".
struct FieldPlace {
  const std::string* source = nullptr;  ///< file name
  std::size_t line = 0;                 ///< 1-based line
  std::size_t column = 0;               ///< 1-based column, 0 for the whole line
  std::string_view name;                ///< the column's name ("x", "radius", ...), may be empty
};

/// "packing file F, line L, column C (name)" (the column part only when column > 0).
std::string place_text(const FieldPlace& place);

/// @throws InputError "<place_text>: <what>".
[[noreturn]] void fail_at(const FieldPlace& place, const std::string& what);

/// The number in `text`, which must be a whole decimal floating-point literal (from_chars syntax,
/// a leading '+' allowed) of a finite value.
/// @throws InputError naming the place and the text otherwise ("inf", "nan", "1e400", "1,5").
double finite_number(std::string_view text, const FieldPlace& place);

/// As finite_number(), and > 0 (a length such as a radius or a diameter) [file unit].
double positive_length(std::string_view text, const FieldPlace& place);

/// A whole decimal integer in [min, max].
/// @throws InputError naming the place, the text and the range otherwise.
std::int64_t integer_in(std::string_view text, std::int64_t min, std::int64_t max,
                        const FieldPlace& place);

/// Requires `fields.size() == names.size()`. A missing column is named by its number and name,
/// an extra one by its number.
/// @throws InputError "line L has 3 columns; a row holds 4 (x, y, z, r): column 4 (r) is missing".
void require_columns(const std::vector<std::string_view>& fields,
                     const std::vector<std::string_view>& names, const FieldPlace& line);

/// Shortest decimal text that reads back to the same double (std::to_chars).
void append_shortest(std::string& out, double value);

}  // namespace dem
