// Yade SpherePack text (SpherePack.save/load): "##PERIODIC:: a b c" then "x y z r" rows.
// SPDX-License-Identifier: MIT
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "core/io/foreign_formats.hpp"
#include "core/io/foreign_text.hpp"

namespace dem {

bool is_axis_aligned(const Eigen::Matrix3d& h) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c && h(r, c) != 0.0) return false;
  return true;
}

ForeignSpheres parse_yade_packing(std::string_view bytes, const std::string& source) {
  // Yade's own reader (pkg/dem/SpherePack.cpp, fromFile) takes "##PERIODIC::" and
  // "##USER-DATA::" lines and rows of 4 or 5 (x y z r clumpId) blank-separated columns.
  static const std::vector<std::string_view> kNames = {"x", "y", "z", "r"};
  static const std::vector<std::string_view> kNamesClump = {"x", "y", "z", "r", "clumpId"};
  ForeignSpheres out;
  out.columns = {1, 2, 3, 4};
  out.names = {"x", "y", "z", "r"};
  for (const TextLine& line : text_lines(bytes)) {
    const std::vector<std::string_view> fields = split_blanks(line.text);
    if (fields.empty()) continue;
    const FieldPlace here{&source, line.number, 0, {}};
    if (fields[0] == "##PERIODIC::") {
      if (out.h)
        fail_at(here, "a second ##PERIODIC:: line (the first is line " +
                          std::to_string(out.cell_line) + ")");
      if (fields.size() != 4) {
        fail_at(here, "##PERIODIC:: needs the 3 edge lengths a b c of the box, got " +
                          std::to_string(fields.size() - 1) + " values");
      }
      Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
      static const char* kEdges[3] = {"a", "b", "c"};
      for (int d = 0; d < 3; ++d) {
        h(d, d) = positive_length(
            fields[d + 1], {&source, line.number, static_cast<std::size_t>(d + 2), kEdges[d]});
      }
      out.h = h;
      out.cell_line = line.number;
      continue;
    }
    if (fields[0].front() == '#') continue;  // ##USER-DATA:: and comments
    // Yade 2023 writes a fifth column, the clump id, -1 for a sphere in no clump.
    if (fields.size() == 5 &&
        integer_in(fields[4], -1, INT32_MAX, {&source, line.number, 5, "clumpId"}) != -1) {
      fail_at({&source, line.number, 5, "clumpId"},
              "the sphere belongs to clump " + std::string(fields[4]) +
                  "; dempc reads single spheres only (clumpId -1 or no fifth column)");
    }
    require_columns(fields, fields.size() >= 5 ? kNamesClump : kNames, here);
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) {
      x[d] = finite_number(fields[d],
                           {&source, line.number, static_cast<std::size_t>(d + 1), kNames[d]});
    }
    out.x.push_back(x);
    out.radius.push_back(positive_length(fields[3], {&source, line.number, 4, "r"}));
    out.line.push_back(line.number);
  }
  return out;
}

std::string yade_packing_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x) {
  const Eigen::Matrix3d& h = packing.cell.h();
  if (!is_axis_aligned(h)) {
    throw InputError(
        "Yade's SpherePack text holds an axis-aligned box (##PERIODIC:: a b c) but this cell's "
        "edges are not along x, y and z; write it --to lammps or --to csv instead");
  }
  std::string out = "##PERIODIC:: ";
  for (int d = 0; d < 3; ++d) {
    if (d > 0) out += ' ';
    append_shortest(out, h(d, d));
  }
  out += '\n';
  for (std::size_t p = 0; p < x.size(); ++p) {
    for (int d = 0; d < 3; ++d) {
      append_shortest(out, x[p][d]);
      out += ' ';
    }
    append_shortest(out, packing.radius[p]);
    out += '\n';
  }
  return out;
}

}  // namespace dem
