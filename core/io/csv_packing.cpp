// CSV packings: PFC ball exports ("id, x, y, z, radius", periodic domain in a "# domain extent"
// comment) and plain "x, y, z, r" files (cell in a "# cell:" comment or from the caller).
// SPDX-License-Identifier: MIT
#include <cctype>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/error.hpp"
#include "core/io/foreign_formats.hpp"
#include "core/io/foreign_text.hpp"

namespace dem {
namespace {

bool is_column_header(const std::vector<std::string_view>& fields) {
  return !fields.empty() && !fields[0].empty() &&
         std::isalpha(static_cast<unsigned char>(fields[0][0]));
}

// A column-header line must name the columns in order (`alternative` may stand for the last).
void check_header(const std::vector<std::string_view>& fields,
                  const std::vector<std::string_view>& names, std::string_view alternative,
                  const std::string& source, std::size_t line) {
  require_columns(fields, names, {&source, line, 0, {}});
  for (std::size_t c = 0; c < names.size(); ++c) {
    const bool is_last = c + 1 == names.size();
    if (!same_name(fields[c], names[c]) && !(is_last && same_name(fields[c], alternative))) {
      fail_at({&source, line, c + 1, names[c]}, "the column header names \"" +
                                                    std::string(fields[c]) + "\" where \"" +
                                                    std::string(names[c]) + "\" belongs");
    }
  }
}

// Reads x, y, z and the radius from fields[first..first+3] of a row.
void read_sphere(const std::vector<std::string_view>& fields, std::size_t first,
                 const std::vector<std::string_view>& names, const std::string& source,
                 std::size_t line, ForeignSpheres& out) {
  Eigen::Vector3d x;
  for (int d = 0; d < 3; ++d) {
    const std::size_t c = first + static_cast<std::size_t>(d);
    x[d] = finite_number(fields[c], {&source, line, c + 1, names[c]});
  }
  out.x.push_back(x);
  out.radius.push_back(
      positive_length(fields[first + 3], {&source, line, first + 4, names[first + 3]}));
  out.line.push_back(line);
}

// Numbers of a comment line after its keyword, e.g. "# cell: 1 0 0 0 1 0 0 0 1".
std::vector<double> comment_numbers(const std::vector<std::string_view>& fields, std::size_t first,
                                    std::size_t count, const std::string& source, std::size_t line,
                                    const std::string& what) {
  if (fields.size() != first + count) {
    fail_at({&source, line, 0, {}}, what + " needs " + std::to_string(count) + " numbers, got " +
                                        std::to_string(fields.size() - first));
  }
  std::vector<double> values;
  for (std::size_t k = first; k < fields.size(); ++k) {
    values.push_back(finite_number(fields[k], {&source, line, k + 1, {}}));
  }
  return values;
}

void append_row(std::string& out, const Eigen::Vector3d& x, double r) {
  for (int d = 0; d < 3; ++d) {
    append_shortest(out, x[d]);
    out += ',';
  }
  append_shortest(out, r);
  out += '\n';
}

}  // namespace

ForeignSpheres parse_pfc_csv(std::string_view bytes, const std::string& source) {
  static const std::vector<std::string_view> kNames = {"id", "x", "y", "z", "radius"};
  ForeignSpheres out;
  out.columns = {2, 3, 4, 5};
  out.names = {"x", "y", "z", "radius"};
  std::unordered_map<double, std::size_t> line_of_id;
  for (const TextLine& line : text_lines(bytes)) {
    const std::string_view text = trimmed(line.text);
    if (text.empty()) continue;
    if (text.front() == '#') {
      const std::vector<std::string_view> f = split_blanks(text.substr(1));
      if (f.size() >= 2 && f[0] == "domain" && f[1] == "extent") {
        if (out.h) fail_at({&source, line.number, 0, {}}, "a second \"# domain extent\" line");
        const std::vector<double> e =
            comment_numbers(f, 2, 6, source, line.number, "\"# domain extent\"");
        Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
        for (int d = 0; d < 3; ++d) {
          if (!(e[2 * d + 1] > e[2 * d])) {
            fail_at({&source, line.number, static_cast<std::size_t>(2 * d + 4), {}},
                    "the domain's upper bound must exceed its lower bound on each axis");
          }
          out.origin[d] = e[2 * d];
          h(d, d) = e[2 * d + 1] - e[2 * d];
        }
        out.h = h;
        out.cell_line = line.number;
      }
      continue;
    }
    const std::vector<std::string_view> f = split_fields(text);
    if (out.x.empty() && line_of_id.empty() && is_column_header(f)) {
      check_header(f, kNames, "rad", source, line.number);
      continue;
    }
    require_columns(f, kNames, {&source, line.number, 0, {}});
    // Ids may be written as floats (numpy.savetxt's default format); their value must be whole.
    const double id = finite_number(f[0], {&source, line.number, 1, "id"});
    if (!(id >= 0.0) || id != std::floor(id)) {
      fail_at({&source, line.number, 1, "id"}, "a ball id must be a whole number >= 0");
    }
    const auto [seen, is_new] = line_of_id.emplace(id, line.number);
    if (!is_new) {
      fail_at({&source, line.number, 1, "id"},
              "ball id already used on line " + std::to_string(seen->second));
    }
    read_sphere(f, 1, kNames, source, line.number, out);
  }
  return out;
}

ForeignSpheres parse_plain_csv(std::string_view bytes, const std::string& source) {
  static const std::vector<std::string_view> kNames = {"x", "y", "z", "r"};
  ForeignSpheres out;
  out.columns = {1, 2, 3, 4};
  out.names = {"x", "y", "z", "r"};
  bool has_header = false;
  for (const TextLine& line : text_lines(bytes)) {
    const std::string_view text = trimmed(line.text);
    if (text.empty()) continue;
    if (text.front() == '#') {
      const std::vector<std::string_view> f = split_blanks(text.substr(1));
      if (!f.empty() && f[0] == "cell:") {
        if (out.h) fail_at({&source, line.number, 0, {}}, "a second \"# cell:\" line");
        const std::vector<double> e =
            comment_numbers(f, 1, 9, source, line.number, "\"# cell:\" (edge vectors a, b, c)");
        Eigen::Matrix3d h;
        for (int c = 0; c < 3; ++c)
          for (int r = 0; r < 3; ++r) h(r, c) = e[3 * c + r];
        out.h = h;
        out.cell_line = line.number;
      }
      continue;
    }
    const std::vector<std::string_view> f = split_fields(text);
    if (out.x.empty() && !has_header && is_column_header(f)) {
      check_header(f, kNames, "radius", source, line.number);
      has_header = true;
      continue;
    }
    require_columns(f, kNames, {&source, line.number, 0, {}});
    read_sphere(f, 0, kNames, source, line.number, out);
  }
  return out;
}

std::string pfc_csv_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x) {
  const Eigen::Matrix3d& h = packing.cell.h();
  if (!is_axis_aligned(h)) {
    throw InputError(
        "a PFC periodic domain is an axis-aligned box (domain extent) but this cell's edges are "
        "not along x, y and z; write it --to lammps or --to csv instead");
  }
  std::string out = "# domain extent";
  for (int d = 0; d < 3; ++d) {
    out += " 0 ";
    append_shortest(out, h(d, d));
  }
  out += "\nid,x,y,z,radius\n";
  for (std::size_t p = 0; p < x.size(); ++p) {
    out += std::to_string(p + 1) + ',';
    append_row(out, x[p], packing.radius[p]);
  }
  return out;
}

std::string plain_csv_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x) {
  const Eigen::Matrix3d& h = packing.cell.h();
  std::string out = "# cell:";
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      out += ' ';
      append_shortest(out, h(r, c));
    }
  out += "\nx,y,z,r\n";
  for (std::size_t p = 0; p < x.size(); ++p) append_row(out, x[p], packing.radius[p]);
  return out;
}

}  // namespace dem
