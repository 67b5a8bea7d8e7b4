// Inclusion sites and the geometry of spheres and segments against them.
// SPDX-License-Identifier: MIT
#include "core/rve/inclusion_geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/rve/periodic_images.hpp"
#include "core/rve/random_inclusions.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

using detail::for_each_image_within;
using detail::image_spacing;

// Length fraction of the segment a + t l, t in [0, 1], inside the sphere (c, R).
double chord_fraction(const Eigen::Vector3d& a, const Eigen::Vector3d& l, const Eigen::Vector3d& c,
                      double R) {
  const Eigen::Vector3d d = a - c;
  const double qa = l.squaredNorm();
  const double qb = 2.0 * d.dot(l);
  const double qc = d.squaredNorm() - R * R;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (!(disc > 0.0) || !(qa > 0.0)) return 0.0;
  const double root = std::sqrt(disc);
  const double t0 = std::max(0.0, (-qb - root) / (2.0 * qa));
  const double t1 = std::min(1.0, (-qb + root) / (2.0 * qa));
  return std::max(0.0, t1 - t0);
}

void require_cube(const Cell& cell, const char* what) {
  const Eigen::Matrix3d& h = cell.h();
  const double a = h(0, 0);
  const Eigen::Matrix3d cube = a * Eigen::Matrix3d::Identity();
  if (!((h - cube).cwiseAbs().maxCoeff() <= 1e-9 * a)) {
    throw InputError(std::string(what) + " needs a cubic cell (diagonal edges of equal length)");
  }
}

}  // namespace

void stderr_progress_line(const std::string& line) { std::cerr << line << "\n"; }

std::string to_string(InclusionLayout layout) {
  switch (layout) {
    case InclusionLayout::fcc:
      return "fcc";
    case InclusionLayout::sc:
      return "sc";
    case InclusionLayout::bcc:
      return "bcc";
    case InclusionLayout::random:
      return "random";
  }
  return "unknown";
}

std::string to_string(InclusionKind kind) {
  return kind == InclusionKind::solid ? "solid" : "pore";
}

InclusionLayout inclusion_layout_from_string(const std::string& name, const std::string& field) {
  if (name == "fcc") return InclusionLayout::fcc;
  if (name == "sc") return InclusionLayout::sc;
  if (name == "bcc") return InclusionLayout::bcc;
  if (name == "random") return InclusionLayout::random;
  throw InputError(field + ": unknown inclusion layout \"" + name +
                   "\" (allowed: \"fcc\", \"sc\", \"bcc\", \"random\")");
}

InclusionKind inclusion_kind_from_string(const std::string& name, const std::string& field) {
  if (name == "solid") return InclusionKind::solid;
  if (name == "pore") return InclusionKind::pore;
  throw InputError(field + ": unknown inclusion kind \"" + name +
                   "\" (allowed: \"solid\", \"pore\")");
}

std::vector<Eigen::Vector3d> lattice_sites(InclusionLayout layout, double edge, int cells) {
  if (cells < 1) throw std::invalid_argument("lattice_sites: cells must be >= 1");
  std::vector<Eigen::Vector3d> basis;
  switch (layout) {
    case InclusionLayout::fcc:
      basis = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
      break;
    case InclusionLayout::sc:
      basis = {{0, 0, 0}};
      break;
    case InclusionLayout::bcc:
      basis = {{0, 0, 0}, {0.5, 0.5, 0.5}};
      break;
    case InclusionLayout::random:
      throw std::invalid_argument("lattice_sites: the random layout has no lattice sites");
  }
  const double a = edge / cells;
  std::vector<Eigen::Vector3d> sites;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const Eigen::Vector3d& b : basis) sites.push_back(a * (Eigen::Vector3d(i, j, k) + b));
  return sites;
}

double close_packing_fraction(InclusionLayout layout) {
  switch (layout) {
    case InclusionLayout::fcc:
      return kPi / (3.0 * std::sqrt(2.0));
    case InclusionLayout::sc:
      return kPi / 6.0;
    case InclusionLayout::bcc:
      return kPi * std::sqrt(3.0) / 8.0;
    case InclusionLayout::random:
      return 0.38;
  }
  return 0.0;
}

double radius_from_fraction(double fraction, std::size_t count, double volume) {
  if (count == 0 || !(volume > 0.0) || !(fraction >= 0.0)) {
    throw std::invalid_argument("radius_from_fraction: needs count > 0, volume > 0, fraction >= 0");
  }
  return std::cbrt(3.0 * fraction * volume / (4.0 * kPi * static_cast<double>(count)));
}

void check_inclusion_spec(const InclusionSpec& spec, const std::string& where) {
  const std::string at = where.empty() ? std::string() : where + ": ";
  const double limit = close_packing_fraction(spec.layout);
  if (!(spec.fraction >= 0.0) || !(spec.fraction <= limit)) {
    std::ostringstream msg;
    msg << at << "inclusions.fraction must be in [0, " << limit << "] for the "
        << to_string(spec.layout) << " layout (above it the inclusions overlap), got "
        << spec.fraction;
    throw InputError(msg.str());
  }
  if (spec.layout != InclusionLayout::random) {
    if (spec.cells < 1) throw InputError(at + "inclusions.cells must be >= 1");
    return;
  }
  if (spec.count == 0) throw InputError(at + "inclusions.count must be >= 1 for the random layout");
  // Spheres kept min_gap R apart fill f_eff = f (1 + g/2)^3 as hard spheres, and no random
  // placement of equal hard spheres reaches random close packing.
  const double f_eff = effective_fraction(spec.fraction, spec.min_gap);
  if (f_eff > kRandomClosePackingFraction) {
    std::ostringstream msg;
    msg << at << "inclusions: fraction " << spec.fraction << " with min_gap " << spec.min_gap
        << " fills f (1 + min_gap/2)^3 = " << f_eff
        << " as hard spheres, beyond random close packing (" << kRandomClosePackingFraction
        << "); random sequential addition jams near " << kRsaJammingFraction
        << ": lower inclusions.fraction or inclusions.min_gap";
    throw InputError(msg.str());
  }
}

Inclusions place_inclusions(const Cell& cell, const InclusionSpec& spec,
                            const std::function<void(const std::string&)>& progress) {
  check_inclusion_spec(spec, "");
  Inclusions inc;
  if (spec.layout != InclusionLayout::random) {
    require_cube(cell, "a lattice inclusion layout");
    inc.centre = lattice_sites(spec.layout, cell.h()(0, 0), spec.cells);
    for (Eigen::Vector3d& c : inc.centre) c = cell.wrap(c + cell.h() * spec.offset);
    inc.radius = radius_from_fraction(spec.fraction, inc.centre.size(), cell.volume());
    if (spec.fraction == 0.0) inc.centre.clear();
    return inc;
  }
  inc.radius = radius_from_fraction(spec.fraction, spec.count, cell.volume());
  if (spec.fraction == 0.0) return inc;
  const double min_distance = (2.0 + spec.min_gap) * inc.radius;
  const std::size_t max_attempts = 200000 * spec.count;
  RsaResult placed =
      random_sequential_addition(cell, spec.count, min_distance, spec.seed, max_attempts,
                                 kRsaMaxMissesInARow, progress);
  if (placed.centre.size() < spec.count) {
    std::ostringstream msg;
    msg << "inclusions: random sequential addition placed only " << placed.centre.size() << " of "
        << spec.count << " (inclusions.count) non-overlapping spheres of inclusions.fraction "
        << spec.fraction << " with inclusions.min_gap " << spec.min_gap << " R after "
        << placed.attempts << " attempts (the last " << placed.longest_miss_run
        << " in a row placed nothing); as hard spheres they fill f (1 + min_gap/2)^3 = "
        << effective_fraction(spec.fraction, spec.min_gap)
        << ", and random sequential addition jams near " << kRsaJammingFraction
        << ": lower the fraction or the gap";
    throw InputError(msg.str());
  }
  inc.centre = std::move(placed.centre);
  return inc;
}

double geometric_fraction(const Cell& cell, const Inclusions& inclusions) {
  const double r = inclusions.radius;
  return static_cast<double>(inclusions.centre.size()) * 4.0 / 3.0 * kPi * r * r * r /
         cell.volume();
}

bool inside_inclusion(const Cell& cell, const Inclusions& inclusions, const Eigen::Vector3d& x) {
  const double r2 = inclusions.radius * inclusions.radius;
  const double spacing = image_spacing(cell);
  for (const Eigen::Vector3d& c : inclusions.centre) {
    bool inside = false;
    for_each_image_within(cell, spacing, c, x, inclusions.radius,
                          [&](const Eigen::Vector3d& image) {
                            if ((image - x).squaredNorm() < r2) inside = true;
                          });
    if (inside) return true;
  }
  return false;
}

double segment_fraction_inside(const Cell& cell, const Inclusions& inclusions,
                               const Eigen::Vector3d& a, const Eigen::Vector3d& l) {
  const Eigen::Vector3d mid = a + 0.5 * l;
  const double reach = inclusions.radius + 0.5 * l.norm();
  const double spacing = image_spacing(cell);
  double inside = 0.0;
  for (const Eigen::Vector3d& c : inclusions.centre) {
    for_each_image_within(cell, spacing, c, mid, reach, [&](const Eigen::Vector3d& image) {
      if ((image - mid).squaredNorm() < reach * reach) {
        inside += chord_fraction(a, l, image, inclusions.radius);
      }
    });
  }
  return std::min(1.0, inside);
}

double sphere_fraction_inside(const Cell& cell, const Inclusions& inclusions,
                              const Eigen::Vector3d& x, double r) {
  const double R = inclusions.radius;
  const double own = 4.0 / 3.0 * kPi * r * r * r;
  const double spacing = image_spacing(cell);
  double volume = 0.0;
  for (const Eigen::Vector3d& c : inclusions.centre) {
    for_each_image_within(cell, spacing, c, x, R + r, [&](const Eigen::Vector3d& image) {
      const double d = (image - x).norm();
      if (d >= R + r) return;
      if (d <= std::abs(R - r)) {
        volume += r <= R ? own : 4.0 / 3.0 * kPi * R * R * R;
        return;
      }
      // Lens of two spheres at distance d.
      const double h = R + r - d;
      volume += kPi * h * h *
                (d * d + 2.0 * d * r - 3.0 * r * r + 2.0 * d * R + 6.0 * r * R - 3.0 * R * R) /
                (12.0 * d);
    });
  }
  return std::min(1.0, volume / own);
}

const std::vector<DiskPoint>& bond_disk_quadrature() {
  // Midpoint rule in area: rings of equal area, sectors of equal angle, alternate rings rotated
  // by half a sector.
  static const std::vector<DiskPoint> points = [] {
    constexpr int kRings = 6, kSectors = 16;
    std::vector<DiskPoint> q;
    for (int k = 0; k < kRings; ++k) {
      const double r = std::sqrt((k + 0.5) / kRings);
      for (int m = 0; m < kSectors; ++m) {
        const double phi = 2.0 * kPi * (m + 0.5 * (k % 2)) / kSectors;
        q.push_back({r * std::cos(phi), r * std::sin(phi), 1.0 / (kRings * kSectors)});
      }
    }
    return q;
  }();
  return points;
}

std::vector<double> fibre_fractions_inside(const Cell& cell, const Inclusions& inclusions,
                                           const Eigen::Vector3d& a, const Eigen::Vector3d& l,
                                           double r_b) {
  const std::vector<DiskPoint>& q = bond_disk_quadrature();
  std::vector<double> s(q.size(), 0.0);
  const double length = l.norm();
  if (!(length > 0.0)) return s;
  const Eigen::Vector3d t = l / length;
  const Eigen::Vector3d helper =
      std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = t.cross(helper).normalized();
  const Eigen::Vector3d e2 = t.cross(e1);
  const Eigen::Vector3d mid = a + 0.5 * l;
  // Every fibre end lies within `ends` of the bond's mid-point.
  const double ends = std::hypot(0.5 * length, r_b);
  const double reach = inclusions.radius + ends;
  // An image this close holds every fibre whole: chord_fraction() gives exactly 1 for each (both
  // roots lie beyond [0, 1] by far more than their rounding), so it is not evaluated.
  const double holds_all = (1.0 - 1e-6) * inclusions.radius - ends;
  const double spacing = image_spacing(cell);
  for (const Eigen::Vector3d& c : inclusions.centre) {
    for_each_image_within(cell, spacing, c, mid, reach, [&](const Eigen::Vector3d& image) {
      const double distance2 = (image - mid).squaredNorm();
      if (distance2 >= reach * reach) return;
      if (holds_all > 0.0 && distance2 < holds_all * holds_all) {
        for (double& v : s) v += 1.0;
        return;
      }
      for (std::size_t k = 0; k < q.size(); ++k) {
        const Eigen::Vector3d start = a + r_b * (q[k].u * e1 + q[k].v * e2);
        s[k] += chord_fraction(start, l, image, inclusions.radius);
      }
    });
  }
  for (double& v : s) v = std::min(1.0, v);
  return s;
}

}  // namespace dem
