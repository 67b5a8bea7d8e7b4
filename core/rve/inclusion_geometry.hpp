// Spherical inclusions (or pores) in a periodic cube: their sites and the fractions of points,
// segments, spheres and bond cross-sections that lie inside them.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/cell.hpp"

namespace dem {

/// Where the spherical inclusions (or pores) sit in the periodic cube.
enum class InclusionLayout {
  fcc,     ///< face-centred cubic: 4 sites per unit cell, corners and face centres (the paper's)
  sc,      ///< simple cubic: 1 site per unit cell, at the corner
  bcc,     ///< body-centred cubic: 2 sites per unit cell, corner and centre
  random,  ///< `count` random non-overlapping sites (random sequential addition)
};

/// What the inclusions are made of.
enum class InclusionKind {
  solid,  ///< a second phase (e.g. alumina in glass)
  pore,   ///< voids: spheres and bonds inside are removed
};

std::string to_string(InclusionLayout layout);
std::string to_string(InclusionKind kind);
/// @throws InputError naming `field` for an unknown name.
InclusionLayout inclusion_layout_from_string(const std::string& name, const std::string& field);
InclusionKind inclusion_kind_from_string(const std::string& name, const std::string& field);

/// The inclusions of an RVE.
struct InclusionSpec {
  InclusionLayout layout = InclusionLayout::fcc;
  InclusionKind kind = InclusionKind::solid;
  /// Target geometric volume fraction of the inclusions or pores: their total volume over the
  /// cell volume [-], in [0, the layout's close-packing fraction].
  double fraction = 0.0;
  int cells = 1;  ///< lattice layouts: unit cells per cube edge [-]
  /// Lattice layouts: shift of the lattice origin as a fraction of the cell edges [-]; the
  /// result's statistics over shifts measure the discretisation noise of one packing.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::size_t count = 8;   ///< random layout: number of inclusions [-]
  std::uint64_t seed = 1;  ///< random layout: seed
  /// Random layout: smallest surface gap between two inclusions, relative to their radius [-].
  double min_gap = 0.05;
};

/// Spherical inclusions of one radius in a periodic cell.
struct Inclusions {
  std::vector<Eigen::Vector3d> centre;  ///< [m], in the primary cell
  double radius = 0.0;                  ///< [m]
};

/// Sites of a lattice layout in a cube of edge `edge` with `cells` unit cells per edge [m]:
/// fcc 4, sc 1, bcc 2 per unit cell, the first one at the origin.
/// @throws std::invalid_argument for the random layout or cells < 1.
std::vector<Eigen::Vector3d> lattice_sites(InclusionLayout layout, double edge, int cells);

/// Largest fraction a layout reaches with touching spheres: fcc pi/(3 sqrt 2) = 0.7405,
/// bcc pi sqrt(3)/8 = 0.6802, sc pi/6 = 0.5236; random: 0.38 (random sequential addition jams at
/// about 0.38, well below the lattices) [-].
double close_packing_fraction(InclusionLayout layout);

/// Radius of n equal spheres filling the fraction f of a volume V: R = (3 f V / (4 pi n))^(1/3)
/// [m].
/// @throws std::invalid_argument if n == 0, V <= 0 or f < 0.
double radius_from_fraction(double fraction, std::size_t count, double volume);

/// Checks a spec without placing anything: the fraction in [0, close packing], cells >= 1, and
/// for the random layout count >= 1 and f (1 + min_gap/2)^3 within random close packing.
/// @throws InputError prefixed with `where` (when not empty).
void check_inclusion_spec(const InclusionSpec& spec, const std::string& where);

/// Prints one progress line on stderr.
void stderr_progress_line(const std::string& line);

/// Inclusion centres and radius for a spec in a cubic cell.
/// Random layout: random sequential addition (random_inclusions.hpp) with at most 200000 count
/// tries; refused before any try when the fraction with its gap, f (1 + min_gap/2)^3, exceeds
/// random close packing.
/// @param progress optional; lines about a long random placement (default: printed on stderr).
/// @throws InputError if the fraction is out of [0, close packing] (overlapping inclusions), the
/// cell is not a cube for a lattice layout, or random addition cannot place `count` inclusions.
Inclusions place_inclusions(const Cell& cell, const InclusionSpec& spec,
                            const std::function<void(const std::string&)>& progress =
                                stderr_progress_line);

/// Exact geometric volume fraction of non-overlapping inclusions: n (4/3) pi R^3 / V [-].
double geometric_fraction(const Cell& cell, const Inclusions& inclusions);

/// True if the point lies in an inclusion (any periodic image).
bool inside_inclusion(const Cell& cell, const Inclusions& inclusions, const Eigen::Vector3d& x);

/// Fraction of the segment from a to a + l that lies inside the inclusions (any periodic image)
/// [-]. Exact for non-overlapping inclusions whose radius plus |l| is below half the cell width.
double segment_fraction_inside(const Cell& cell, const Inclusions& inclusions,
                               const Eigen::Vector3d& a, const Eigen::Vector3d& l);

/// Fraction of the sphere (x, r) that lies inside the inclusions (any periodic image; exact lens
/// volumes for non-overlapping inclusions) [-].
double sphere_fraction_inside(const Cell& cell, const Inclusions& inclusions,
                              const Eigen::Vector3d& x, double r);

/// Fractions inside the inclusions of the fibres of a bond from a to a + l with cross-section
/// radius r_b: one per point of `bond_disk_quadrature()` [-].
std::vector<double> fibre_fractions_inside(const Cell& cell, const Inclusions& inclusions,
                                           const Eigen::Vector3d& a, const Eigen::Vector3d& l,
                                           double r_b);

/// A point of the bond's cross-section disk in units of R_b, with its area weight (the weights
/// sum to 1 and the second moment sum w (u^2 + v^2) is exactly 1/2, so a uniform bundle is the
/// flat-joint bond).
struct DiskPoint {
  double u = 0.0, v = 0.0, w = 0.0;
};
const std::vector<DiskPoint>& bond_disk_quadrature();

}  // namespace dem
