// Foreign packing files: recognition by content, the checks every foreign file passes, and the
// writers' common part (wrapping into the primary cell, atomic write).
// SPDX-License-Identifier: MIT
#include "core/io/foreign_packing.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/io/foreign_formats.hpp"
#include "core/io/foreign_text.hpp"
#include "core/io/packing_binary.hpp"
#include "core/io/packing_io.hpp"
#include "core/io/text_file.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/packing/packing_checks.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

struct FormatName {
  PackingFileFormat format;
  const char* name;
};
constexpr FormatName kFormatNames[] = {
    {PackingFileFormat::automatic, "auto"}, {PackingFileFormat::json, "json"},
    {PackingFileFormat::binary, "binary"},  {PackingFileFormat::yade, "yade"},
    {PackingFileFormat::lammps, "lammps"},  {PackingFileFormat::pfc, "pfc"},
    {PackingFileFormat::csv, "csv"}};

std::string number(double value) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

// The largest overlap of a packing, relative to the smaller radius of its pair.
struct OverlapSummary {
  double worst = 0.0;  ///< [-]
  std::size_t pairs = 0;
  std::size_t i = 0, j = 0;  ///< the worst pair
};

OverlapSummary overlaps_of(const Packing& p) {
  OverlapSummary s;
  for (const NeighbourPair& pair : find_neighbour_pairs(p.cell, p.x, p.radius, 0.0)) {
    if (!(pair.surface_gap < 0.0)) continue;
    ++s.pairs;
    const double ratio = -pair.surface_gap / std::min(p.radius[pair.i], p.radius[pair.j]);
    if (ratio > s.worst) s.worst = ratio, s.i = pair.i, s.j = pair.j;
  }
  return s;
}

std::string overlap_warning(const std::string& source, const OverlapSummary& s,
                            const std::string& where) {
  return "packing file " + source + ": " + std::to_string(s.pairs) +
         " pairs of spheres overlap; the largest overlap is " + number(s.worst) +
         " of the smaller radius (" + where + "), within the accepted " +
         number(kMaxForeignOverlap) + "; the spheres are used as they are";
}

void scale_packing(Packing& p, double scale) {
  p.cell = Cell(p.cell.h() * scale);
  for (Eigen::Vector3d& x : p.x) x *= scale;
  for (double& r : p.radius) r *= scale;
  p.spec.mean_radius *= scale;
}

// What a file without a cell should have held, for the message.
const char* cell_hint(PackingFileFormat format) {
  switch (format) {
    case PackingFileFormat::yade:
      return "no \"##PERIODIC:: a b c\" line";
    case PackingFileFormat::pfc:
      return "no \"# domain extent xmin xmax ymin ymax zmin zmax\" line";
    default:
      return "no \"# cell: ax ay az bx by bz cx cy cz\" line";
  }
}

PackingReadReport finish(ForeignSpheres s, const std::string& source,
                         const PackingReadOptions& options, PackingFileFormat format) {
  if (s.x.empty()) throw InputError("packing file " + source + " holds no spheres");
  if (s.h && options.cell) {
    fail_at({&source, s.cell_line, 0, {}},
            "the file states its periodic cell here; do not give one as well (--cell, "
            "packing.cell)");
  }
  if (!s.h && !options.cell) {
    throw InputError("packing file " + source + " (" + to_string(format) + ") states no " +
                     "periodic cell (" + cell_hint(format) +
                     "): give it with --cell A B C (box edges) or 9 numbers (edge vectors), or "
                     "the scene key packing.cell");
  }
  const Eigen::Matrix3d h = s.h ? *s.h : *options.cell;
  std::optional<Cell> file_cell;
  try {
    file_cell.emplace(h);
  } catch (const InputError& e) {
    if (s.h) fail_at({&source, s.cell_line, 0, {}}, std::string("the cell: ") + e.what());
    throw InputError("packing file " + source + ": the given cell: " + e.what());
  }
  const bool is_box = is_axis_aligned(h);
  for (std::size_t p = 0; p < s.x.size(); ++p) {
    const Eigen::Vector3d f = file_cell->fractional(s.x[p] - s.origin);
    for (int d = 0; d < 3; ++d) {
      if (f[d] >= -kCellTolerance && f[d] <= 1.0 + kCellTolerance) continue;
      if (is_box) {
        fail_at({&source, s.line[p], s.columns[d], s.names[d]},
                "the centre lies outside the periodic cell: " + number(s.x[p][d]) + " is not in [" +
                    number(s.origin[d]) + ", " + number(s.origin[d] + h(d, d)) + "]");
      }
      fail_at({&source, s.line[p], 0, {}},
              "the centre lies outside the periodic cell: its fractional coordinate along edge " +
                  std::to_string(d) + " is " + number(f[d]) + ", not in [0, 1]");
    }
  }
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw InputError("packing scale must be a finite factor > 0 [m per file unit], got " +
                     number(options.scale));
  }

  PackingReadReport report;
  report.format = format;
  Packing& packing = report.packing;
  packing.cell = Cell(h * options.scale);
  packing.x.resize(s.x.size());
  packing.radius.resize(s.x.size());
  const double width =
      std::min({packing.cell.width(0), packing.cell.width(1), packing.cell.width(2)});  // [m]
  std::size_t p_min = 0, p_max = 0;
  double sum = 0.0, solid = 0.0;
  for (std::size_t p = 0; p < s.x.size(); ++p) {
    packing.x[p] = (s.x[p] - s.origin) * options.scale;
    const double r = s.radius[p] * options.scale;
    packing.radius[p] = r;
    if (r > width) {
      fail_at({&source, s.line[p], s.columns[3], s.names[3]},
              "the sphere is larger than the cell: radius " + number(r) +
                  " m exceeds the smallest cell width " + number(width) + " m");
    }
    if (r < packing.radius[p_min]) p_min = p;
    if (r > packing.radius[p_max]) p_max = p;
    sum += r;
    solid += 4.0 / 3.0 * kPi * r * r * r;
  }
  const double r_min = packing.radius[p_min], r_max = packing.radius[p_max];
  if (r_max > kMaxLoadedRadiusRatio * r_min) {
    fail_at({&source, s.line[p_max], s.columns[3], s.names[3]},
            "r_max / r_min = " + number(r_max / r_min) + " (the smallest sphere is on line " +
                std::to_string(s.line[p_min]) +
                "); radii must differ by a factor <= " + number(kMaxLoadedRadiusRatio));
  }
  const std::size_t n = packing.x.size();
  packing.spec.particles = n;
  packing.spec.mean_radius = sum / static_cast<double>(n);
  packing.spec.radius_ratio = r_max / r_min;
  packing.spec.packing_fraction = solid / packing.cell.volume();
  packing.spec.seed = 0;

  const OverlapSummary o = overlaps_of(packing);
  const std::string lines =
      "lines " + std::to_string(s.line[o.i]) + " and " + std::to_string(s.line[o.j]);
  if (o.worst > kMaxForeignOverlap) {
    throw InputError("packing file " + source + ", " + lines + ": the spheres overlap by " +
                     number(o.worst) +
                     " of the smaller radius, the largest overlap in the file; at most " +
                     number(kMaxForeignOverlap) + " is accepted");
  }
  report.max_overlap = o.worst;
  report.overlapping_pairs = o.pairs;
  if (o.pairs > 0) report.warning = overlap_warning(source, o, lines);
  check_loaded_packing(packing, source);  // the checks every loaded packing passes
  return report;
}

}  // namespace

std::string to_string(PackingFileFormat format) {
  for (const FormatName& f : kFormatNames) {
    if (f.format == format) return f.name;
  }
  return "?";
}

PackingFileFormat packing_file_format(const std::string& name, const std::string& where) {
  std::string list;
  for (const FormatName& f : kFormatNames) {
    if (name == f.name) return f.format;
    list += std::string(list.empty() ? "" : ", ") + f.name;
  }
  throw InputError(where + " must be one of " + list + ", got \"" + name + "\"");
}

Eigen::Matrix3d cell_from_numbers(const std::vector<double>& numbers, const std::string& where) {
  for (double v : numbers) {
    if (!std::isfinite(v)) throw InputError(where + ": every number must be finite");
  }
  if (numbers.size() == 3) return Eigen::Vector3d(numbers[0], numbers[1], numbers[2]).asDiagonal();
  if (numbers.size() == 9) return Eigen::Map<const Eigen::Matrix3d>(numbers.data());
  throw InputError(where + " takes 3 numbers (box edges a b c) or 9 (edge vectors a, b, c), got " +
                   std::to_string(numbers.size()));
}

std::optional<PackingFileFormat> foreign_packing_format(std::string_view bytes) {
  if (is_binary_packing(bytes)) return std::nullopt;
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos || bytes[first] == '{' || bytes[first] == '[') {
    return std::nullopt;  // JSON (or nothing): the JSON reader explains what is wrong
  }
  if (looks_like_lammps_data(bytes)) return PackingFileFormat::lammps;
  for (const TextLine& line : text_lines(bytes)) {
    const std::string_view t = trimmed(line.text);
    if (t.empty()) continue;
    if (t.rfind("##PERIODIC::", 0) == 0 || t.rfind("##USER-DATA::", 0) == 0) {
      return PackingFileFormat::yade;
    }
    if (t.front() == '#') {
      const std::vector<std::string_view> f = split_blanks(t.substr(1));
      if (f.size() >= 2 && f[0] == "domain" && f[1] == "extent") return PackingFileFormat::pfc;
      if (!f.empty() && f[0] == "cell:") return PackingFileFormat::csv;
      continue;
    }
    const std::vector<std::string_view> f = split_fields(t);
    const bool has_commas = t.find(',') != std::string_view::npos;
    if (same_name(f[0], "id")) return PackingFileFormat::pfc;
    if (same_name(f[0], "x")) return PackingFileFormat::csv;
    if (has_commas && f.size() == 5) return PackingFileFormat::pfc;
    if (has_commas && f.size() == 4) return PackingFileFormat::csv;
    if (!has_commas && f.size() == 4) return PackingFileFormat::yade;
    break;
  }
  return std::nullopt;
}

PackingFileFormat recognise_packing_format(std::string_view bytes, const std::string& source) {
  if (is_binary_packing(bytes)) return PackingFileFormat::binary;
  if (const std::optional<PackingFileFormat> foreign = foreign_packing_format(bytes)) {
    return *foreign;
  }
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && (bytes[first] == '{' || bytes[first] == '[')) {
    return PackingFileFormat::json;
  }
  throw InputError("packing file " + source +
                   ": its format cannot be told from its content (not dempc JSON or binary, no "
                   "\"##PERIODIC::\", \"N atoms\", \"# domain extent\" or \"# cell:\" line, no "
                   "column header, first row not of 4 or 5 numbers); name it: --from json, "
                   "binary, yade, lammps, pfc or csv (scene key packing.format)");
}

PackingReadReport parse_packing_file(std::string_view bytes, const std::string& source,
                                     const PackingReadOptions& options) {
  const PackingFileFormat format = options.format == PackingFileFormat::automatic
                                       ? recognise_packing_format(bytes, source)
                                       : options.format;
  switch (format) {
    case PackingFileFormat::yade:
      return finish(parse_yade_packing(bytes, source), source, options, format);
    case PackingFileFormat::lammps:
      return finish(parse_lammps_data(bytes, source), source, options, format);
    case PackingFileFormat::pfc:
      return finish(parse_pfc_csv(bytes, source), source, options, format);
    case PackingFileFormat::csv:
      return finish(parse_plain_csv(bytes, source), source, options, format);
    default:
      break;
  }
  const bool is_binary = is_binary_packing(bytes);
  if (is_binary != (format == PackingFileFormat::binary)) {
    throw InputError("packing file " + source + " is not a dempc " + to_string(format) +
                     " packing (it holds " + (is_binary ? "the binary form" : "no binary magic") +
                     ")");
  }
  if (options.cell) {
    throw InputError("packing file " + source +
                     ": a dempc packing states its own cell; do not give one (--cell, "
                     "packing.cell)");
  }
  PackingReadReport report;
  report.format = format;
  report.packing = parse_packing(bytes, source);
  if (options.scale != 1.0) {
    if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
      throw InputError("packing scale must be a finite factor > 0 [m per file unit], got " +
                       number(options.scale));
    }
    scale_packing(report.packing, options.scale);
  }
  const OverlapSummary o = overlaps_of(report.packing);
  report.max_overlap = o.worst;
  report.overlapping_pairs = o.pairs;
  if (o.pairs > 0) {
    report.warning = overlap_warning(
        source, o, "spheres " + std::to_string(o.i) + " and " + std::to_string(o.j));
  }
  return report;
}

PackingReadReport read_packing_file(const std::string& path, const PackingReadOptions& options) {
  return parse_packing_file(read_text_file(path, kMaxPackingFileBytes), path, options);
}

std::string foreign_packing_text(const Packing& packing, PackingFileFormat format, double density) {
  if (packing.x.size() != packing.radius.size()) {
    throw std::invalid_argument("foreign_packing_text: positions and radii differ in number");
  }
  // Centres already in the primary cell are written untouched (bit-exact round trips).
  std::vector<Eigen::Vector3d> x = packing.x;
  for (Eigen::Vector3d& c : x) {
    if (!packing.cell.image_of(c).isZero()) c = packing.cell.wrap(c);
  }
  switch (format) {
    case PackingFileFormat::yade:
      return yade_packing_text(packing, x);
    case PackingFileFormat::lammps:
      return lammps_data_text(packing, x, density);
    case PackingFileFormat::pfc:
      return pfc_csv_text(packing, x);
    case PackingFileFormat::csv:
      return plain_csv_text(packing, x);
    default:
      break;
  }
  throw std::invalid_argument("foreign_packing_text: " + to_string(format) +
                              " is not a foreign format (use save_packing)");
}

void write_foreign_packing(const Packing& packing, const std::string& path,
                           PackingFileFormat format, double density) {
  const std::string text = foreign_packing_text(packing, format, density);
  try {
    write_file_atomically(path, text);
  } catch (const InputError& e) {
    throw InputError(std::string("packing file ") + e.what());
  }
}

}  // namespace dem
