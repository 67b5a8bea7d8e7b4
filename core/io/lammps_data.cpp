// LAMMPS data files of atom_style sphere (read_data / write_data): header counts and box, then an
// "Atoms # sphere" section of "id type diameter density x y z [ix iy iz]" rows.
// SPDX-License-Identifier: MIT
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>

#include "core/error.hpp"
#include "core/io/foreign_formats.hpp"
#include "core/io/foreign_text.hpp"

namespace dem {
namespace {

constexpr std::int64_t kMaxId = std::numeric_limits<std::int64_t>::max();

// A line's text before any '#' comment, and the comment after it.
std::string_view content_of(std::string_view text) { return text.substr(0, text.find('#')); }
std::string_view comment_of(std::string_view text) {
  const std::size_t hash = text.find('#');
  return hash == std::string_view::npos ? std::string_view() : trimmed(text.substr(hash + 1));
}

bool starts_section(const std::vector<std::string_view>& fields) {
  return !fields.empty() && std::isalpha(static_cast<unsigned char>(fields[0][0]));
}

// Header keywords of other atom styles and topologies: counts dempc does not need.
bool is_ignored_header(const std::vector<std::string_view>& fields) {
  std::string keyword;
  for (std::size_t k = 1; k < fields.size(); ++k) {
    keyword += (k > 1 ? " " : "") + std::string(fields[k]);
  }
  static const char* kIgnored[] = {"bonds",
                                   "angles",
                                   "dihedrals",
                                   "impropers",
                                   "bond types",
                                   "angle types",
                                   "dihedral types",
                                   "improper types",
                                   "extra bond per atom",
                                   "extra angle per atom",
                                   "extra dihedral per atom",
                                   "extra improper per atom",
                                   "extra special per atom",
                                   "ellipsoids",
                                   "lines",
                                   "triangles",
                                   "bodies"};
  for (const char* ignored : kIgnored) {
    if (keyword == ignored) return true;
  }
  return false;
}

}  // namespace

bool looks_like_lammps_data(std::string_view bytes) {
  const std::vector<TextLine> lines = text_lines(bytes);
  for (std::size_t k = 1; k < lines.size() && k < 200; ++k) {  // line 1 is the title
    const std::vector<std::string_view> fields = split_blanks(content_of(lines[k].text));
    if (starts_section(fields)) return false;
    if (fields.size() == 2 && fields[1] == "atoms") return true;
  }
  return false;
}

ForeignSpheres parse_lammps_data(std::string_view bytes, const std::string& source) {
  static const std::vector<std::string_view> kRow = {"id", "type", "diameter", "density",
                                                     "x",  "y",    "z"};
  static const std::vector<std::string_view> kRowImages = {
      "id", "type", "diameter", "density", "x", "y", "z", "ix", "iy", "iz"};
  static const char* kAxes[3] = {"x", "y", "z"};
  const std::vector<TextLine> lines = text_lines(bytes);
  ForeignSpheres out;
  out.columns = {5, 6, 7, 3};
  out.names = {"x", "y", "z", "diameter"};

  // ---- header: line 1 is the title, then counts and box lines up to the first section ----
  std::int64_t atoms = -1, types = 1;
  std::size_t atoms_line = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  std::size_t box_line[3] = {0, 0, 0};
  Eigen::Vector3d tilt = Eigen::Vector3d::Zero();  // xy, xz, yz
  std::size_t k = 1;
  for (; k < lines.size(); ++k) {
    const std::vector<std::string_view> f = split_blanks(content_of(lines[k].text));
    if (f.empty()) continue;
    if (starts_section(f)) break;
    const std::size_t n = lines[k].number;
    const FieldPlace here{&source, n, 0, {}};
    if (f.size() == 2 && f[1] == "atoms") {
      atoms = integer_in(f[0], 0, kMaxId, {&source, n, 1, "atoms"});
      atoms_line = n;
    } else if (f.size() == 3 && f[1] == "atom" && f[2] == "types") {
      types = integer_in(f[0], 1, kMaxId, {&source, n, 1, "atom types"});
    } else if (f.size() == 4 && f[2].size() == 3 && f[3].size() == 3 && f[2][0] == f[3][0] &&
               f[2].substr(1) == "lo" && f[3].substr(1) == "hi" &&
               (f[2][0] == 'x' || f[2][0] == 'y' || f[2][0] == 'z')) {
      const int d = f[2][0] - 'x';
      const std::string lo_name = std::string(1, f[2][0]) + "lo";
      const std::string hi_name = std::string(1, f[2][0]) + "hi";
      lo[d] = finite_number(f[0], {&source, n, 1, lo_name});
      hi[d] = finite_number(f[1], {&source, n, 2, hi_name});
      if (!(hi[d] > lo[d])) {
        fail_at({&source, n, 2, hi_name}, hi_name + " must be greater than " + lo_name);
      }
      box_line[d] = n;
    } else if (f.size() == 6 && f[3] == "xy" && f[4] == "xz" && f[5] == "yz") {
      static const char* kTilts[3] = {"xy", "xz", "yz"};
      for (int t = 0; t < 3; ++t) {
        tilt[t] = finite_number(f[t], {&source, n, static_cast<std::size_t>(t + 1), kTilts[t]});
      }
    } else if (!is_ignored_header(f)) {
      fail_at(here,
              "not a LAMMPS data-file header line (expected e.g. \"N atoms\", "
              "\"N atom types\", \"xlo xhi\", \"xy xz yz\")");
    }
  }
  const std::size_t first_section_line = k < lines.size() ? lines[k].number : lines.size();
  if (atoms < 0) {
    fail_at({&source, first_section_line, 0, {}},
            "the header ends here without an \"N atoms\" line");
  }
  for (int d = 0; d < 3; ++d) {
    if (box_line[d] == 0) {
      fail_at({&source, first_section_line, 0, {}},
              std::string("the header ends here without a \"") + kAxes[d] + "lo " + kAxes[d] +
                  "hi\" line (dempc needs the periodic box)");
    }
  }
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int d = 0; d < 3; ++d) h(d, d) = hi[d] - lo[d];
  h(0, 1) = tilt[0], h(0, 2) = tilt[1],
       h(1, 2) = tilt[2];  // LAMMPS: b = (xy, ly, 0), c = (xz, yz, lz)
  out.h = h;
  out.origin = lo;
  out.cell_line = box_line[0];

  // ---- sections: Atoms is read, the others (Velocities, Masses, Bonds, ...) are skipped ----
  bool has_atoms = false;
  std::size_t atoms_end_line = first_section_line;
  std::unordered_map<std::int64_t, std::size_t> line_of_id;
  while (k < lines.size()) {
    const TextLine& title = lines[k++];
    const std::string_view name = trimmed(content_of(title.text));
    const bool is_atoms = name == "Atoms";
    if (is_atoms) {
      if (has_atoms) fail_at({&source, title.number, 0, {}}, "a second Atoms section");
      has_atoms = true;
      const std::string_view style = comment_of(title.text);
      if (!style.empty() && style != "sphere") {
        fail_at({&source, title.number, 0, {}},
                "the Atoms section is marked \"# " + std::string(style) +
                    "\"; dempc reads atom_style sphere (id type diameter density x y z)");
      }
    }
    for (; k < lines.size(); ++k) {
      const std::vector<std::string_view> f = split_blanks(content_of(lines[k].text));
      if (f.empty()) continue;
      if (starts_section(f)) break;
      if (!is_atoms) continue;
      const std::size_t n = lines[k].number;
      atoms_end_line = n;
      if (static_cast<std::int64_t>(out.x.size()) == atoms) {
        fail_at({&source, n, 0, {}}, "the Atoms section holds more rows than the " +
                                         std::to_string(atoms) + " atoms of the header (line " +
                                         std::to_string(atoms_line) + ")");
      }
      require_columns(f, f.size() <= kRow.size() ? kRow : kRowImages, {&source, n, 0, {}});
      const std::int64_t id = integer_in(f[0], 1, kMaxId, {&source, n, 1, "id"});
      const auto [seen, is_new] = line_of_id.emplace(id, n);
      if (!is_new) {
        fail_at({&source, n, 1, "id"}, "atom id " + std::to_string(id) +
                                           " is already used on line " +
                                           std::to_string(seen->second));
      }
      integer_in(f[1], 1, types, {&source, n, 2, "type"});
      const double diameter = positive_length(f[2], {&source, n, 3, "diameter"});
      const double density = finite_number(f[3], {&source, n, 4, "density"});
      if (!(density > 0.0)) fail_at({&source, n, 4, "density"}, "must be > 0 [kg/m^3]");
      Eigen::Vector3d x;
      for (int d = 0; d < 3; ++d) {
        x[d] = finite_number(f[4 + d], {&source, n, static_cast<std::size_t>(5 + d), kAxes[d]});
      }
      for (std::size_t c = 7; c < f.size(); ++c) {
        integer_in(f[c], std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                   {&source, n, c + 1, kRowImages[c]});
      }
      out.x.push_back(x);
      out.radius.push_back(0.5 * diameter);
      out.line.push_back(n);
    }
  }
  if (!has_atoms) {
    fail_at({&source, lines.size(), 0, {}}, "the file ends without an Atoms section");
  }
  if (static_cast<std::int64_t>(out.x.size()) != atoms) {
    fail_at({&source, atoms_end_line, 0, {}},
            "the Atoms section ends here with " + std::to_string(out.x.size()) +
                " rows but the header (line " + std::to_string(atoms_line) + ") states " +
                std::to_string(atoms) + " atoms");
  }
  return out;
}

std::string lammps_data_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x,
                             double density) {
  if (!(density > 0.0) || !std::isfinite(density)) {
    throw InputError("the LAMMPS density must be a finite value > 0 [kg/m^3]");
  }
  const Eigen::Matrix3d& h = packing.cell.h();
  if (h(1, 0) != 0.0 || h(2, 0) != 0.0 || h(2, 1) != 0.0) {
    throw InputError(
        "a LAMMPS box has its first edge along x and its second in the xy plane (edge matrix "
        "upper triangular); this cell is rotated against that, so it cannot be written as a "
        "LAMMPS data file without rotating the packing");
  }
  std::string out = "LAMMPS data file: " + std::to_string(x.size()) +
                    " spheres, atom_style sphere, units si (written by dempc)\n\n";
  out += std::to_string(x.size()) + " atoms\n1 atom types\n\n";
  static const char* kAxes[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    out += "0 ";
    append_shortest(out, h(d, d));
    out += std::string(" ") + kAxes[d] + "lo " + kAxes[d] + "hi\n";
  }
  if (h(0, 1) != 0.0 || h(0, 2) != 0.0 || h(1, 2) != 0.0) {
    append_shortest(out, h(0, 1));
    out += ' ';
    append_shortest(out, h(0, 2));
    out += ' ';
    append_shortest(out, h(1, 2));
    out += " xy xz yz\n";
  }
  out += "\nAtoms # sphere\n\n";
  std::string density_text;
  append_shortest(density_text, density);
  for (std::size_t p = 0; p < x.size(); ++p) {
    out += std::to_string(p + 1) + " 1 ";
    append_shortest(out, 2.0 * packing.radius[p]);
    out += ' ' + density_text;
    for (int d = 0; d < 3; ++d) {
      out += ' ';
      append_shortest(out, x[p][d]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace dem
