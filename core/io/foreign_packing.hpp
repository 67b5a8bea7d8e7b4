// Packings of other codes in and out: Yade SpherePack text, LAMMPS data files (atom_style sphere),
// PFC ball CSV and plain x, y, z, r CSV, next to dempc's own JSON and binary forms.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/packing/packing.hpp"
#include "core/packing/packing_checks.hpp"

namespace dem {

/// Every packing file form dempc reads; `automatic` recognises the form from the content.
enum class PackingFileFormat { automatic, json, binary, yade, lammps, pfc, csv };

/// "auto", "json", "binary", "yade", "lammps", "pfc" or "csv".
std::string to_string(PackingFileFormat format);

/// The format named `name` (one of to_string()'s names).
/// @throws InputError naming `where`, the name and the allowed names.
PackingFileFormat packing_file_format(const std::string& name, const std::string& where);

/// How to read a packing file.
struct PackingReadOptions {
  PackingFileFormat format = PackingFileFormat::automatic;
  /// The periodic cell of a file that states none (Yade without "##PERIODIC::", PFC without
  /// "# domain extent", CSV without "# cell:"): edge vectors as columns, the cell's lower corner
  /// at the origin, in the file's length unit (scaled with it). Refused for a file with a cell.
  std::optional<Eigen::Matrix3d> cell;
  double scale = 1.0;  ///< metres per length unit of the file [m], e.g. 1e-3 for mm; > 0
};

/// The edge matrix of a cell given as 3 numbers (box edges a, b, c along x, y, z) or 9 (edge
/// vectors a, b, c one after the other), as --cell and the scene key packing.cell take it.
/// @throws InputError naming `where` for another count or a non-finite number.
Eigen::Matrix3d cell_from_numbers(const std::vector<double>& numbers, const std::string& where);

/// Largest overlap r_i + r_j - |l| a foreign packing may hold, relative to the smaller radius [-]:
/// the limit of every loaded packing. Bonded PFC samples carry overlaps of about 1e-3 to 1e-2 of
/// a radius: those are read, with a warning.
constexpr double kMaxForeignOverlap = kMaxLoadedOverlap;

/// Tolerance of the inside-the-cell check, in fractional coordinates [-]: a centre must have
/// h^-1 (x - origin) in [-kCellTolerance, 1 + kCellTolerance] on every edge.
constexpr double kCellTolerance = 1e-9;

/// A packing as read, with what the checks found.
struct PackingReadReport {
  Packing packing;
  PackingFileFormat format = PackingFileFormat::json;  ///< the form read (never automatic)
  double max_overlap = 0.0;  ///< largest overlap over pairs / smaller radius [-], 0 if none
  std::size_t overlapping_pairs = 0;  ///< pairs (any periodic image) with |l| < r_i + r_j
  std::string warning;                ///< "" or the overlap warning to show the user
};

/// The form of `bytes` by content: the binary magic; JSON ('{' or '[' first); Yade
/// ("##PERIODIC::" or "##USER-DATA::" first, or rows of 4 blank-separated numbers: plain XYZ
/// text is the same thing); LAMMPS (an "N atoms" header line); PFC ("# domain extent", an
/// "id,x,y,z,radius" header or rows of 5 comma-separated numbers); CSV ("# cell:", an "x,y,z,r"
/// header or rows of 4 comma-separated numbers).
/// @throws InputError naming `source` if none fits.
PackingFileFormat recognise_packing_format(std::string_view bytes, const std::string& source);

/// The foreign form of `bytes` by content as recognise_packing_format() tells it, or nullopt for
/// the binary magic, JSON ('{' or '[' first), blank text and anything unrecognised.
std::optional<PackingFileFormat> foreign_packing_format(std::string_view bytes);

/// Reads a packing in any form. Foreign files are checked and refused with an InputError naming
/// the file, the line and the column: malformed or non-finite numbers, radii (diameters) <= 0,
/// missing or extra columns, a count disagreeing with the header (LAMMPS), duplicate ids, a
/// missing cell (no cell in the file and none given) or a cell given twice, centres outside the
/// cell (kCellTolerance), radii above the smallest cell width, r_max / r_min above 100, and a
/// pair overlapping by more than kMaxForeignOverlap of the smaller radius (naming both lines).
/// Centres are moved by -origin (the cell's lower corner) and every length multiplied by
/// options.scale; the spec is taken from the data (particles, mean radius, r_max / r_min,
/// packing fraction; seed 0). JSON and binary files go through parse_packing() (then scaled).
/// @throws InputError as described.
PackingReadReport parse_packing_file(std::string_view bytes, const std::string& source,
                                     const PackingReadOptions& options);

/// parse_packing_file() of the file at `path` (read_text_file(), up to kMaxPackingFileBytes).
PackingReadReport read_packing_file(const std::string& path, const PackingReadOptions& options);

/// Default density written into LAMMPS data files [kg/m^3] (glass); dempc's statics need none.
constexpr double kDefaultLammpsDensity = 2500.0;

/// The text of `packing` in a foreign form (yade, lammps, pfc or csv), every number written in
/// the shortest form that reads back to the same double, so that reading it back gives the same
/// cell, centres and radii bit for bit. Centres outside the primary cell are first wrapped into
/// it (Cell::wrap) because the readers of those codes expect that; others are written as they
/// are. LAMMPS: box [0, h(d,d)] per axis with the tilts xy xz yz when any is non-zero, every
/// sphere type 1 with `density` [kg/m^3], diameter 2 r.
/// @throws InputError if the form cannot hold the cell (Yade and PFC: axis-aligned boxes only;
///         LAMMPS: edge matrix upper triangular).
/// @throws std::invalid_argument for automatic, json or binary.
std::string foreign_packing_text(const Packing& packing, PackingFileFormat format,
                                 double density = kDefaultLammpsDensity);

/// Writes foreign_packing_text() to `path` atomically (write_file_atomically()).
void write_foreign_packing(const Packing& packing, const std::string& path,
                           PackingFileFormat format, double density = kDefaultLammpsDensity);

}  // namespace dem
