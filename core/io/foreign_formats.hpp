// Internal to foreign_packing.cpp: the spheres and cell as each foreign format states them, and
// the per-format readers and writers (yade_packing.cpp, lammps_data.cpp, csv_packing.cpp).
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/packing/packing.hpp"

namespace dem {

/// What a foreign file states, in its own length unit, before the common checks.
struct ForeignSpheres {
  std::vector<Eigen::Vector3d> x;    ///< centres as written
  std::vector<double> radius;        ///< radii (LAMMPS: diameter / 2)
  std::vector<std::size_t> line;     ///< the line of each sphere
  std::optional<Eigen::Matrix3d> h;  ///< the cell's edges (columns), if the file states one
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< the cell's lower corner
  std::size_t cell_line = 0;                ///< the line stating the cell (or its first line)
  std::array<std::size_t, 4> columns{};     ///< 1-based columns of x, y, z and the radius
  std::array<std::string_view, 4> names{};  ///< their names ("x", ..., "radius" or "diameter")
};

ForeignSpheres parse_yade_packing(std::string_view bytes, const std::string& source);
ForeignSpheres parse_lammps_data(std::string_view bytes, const std::string& source);
ForeignSpheres parse_pfc_csv(std::string_view bytes, const std::string& source);
ForeignSpheres parse_plain_csv(std::string_view bytes, const std::string& source);

/// True if `bytes` look like each format (see recognise_packing_format()).
bool looks_like_lammps_data(std::string_view bytes);

/// The writers take centres already in the primary cell.
/// @throws InputError if the format cannot hold the cell (Yade and PFC: axis-aligned boxes only;
///         LAMMPS: an upper-triangular edge matrix).
std::string yade_packing_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x);
std::string lammps_data_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x,
                             double density);
std::string pfc_csv_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x);
std::string plain_csv_text(const Packing& packing, const std::vector<Eigen::Vector3d>& x);

/// True if the edge matrix has no off-diagonal entry (an axis-aligned box).
bool is_axis_aligned(const Eigen::Matrix3d& h);

}  // namespace dem
