// RVE builder: inclusion sites, radius from fraction, segment geometry, interface and pore rules.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/packing/generator.hpp"
#include "core/rve/builder.hpp"
#include "core/rve/periodic_images.hpp"
#include "core/types.hpp"
#include "lattices.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

std::vector<dem::Bond> one_phase_bonds(const dem::Packing& p, double gap_ratio) {
  dem::BondingOptions options;
  options.gap_ratio = gap_ratio;
  return dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {dem::BondMaterial{}}, options);
}

const dem::Packing& small_packing() {
  static const dem::Packing p = [] {
    dem::PackingSpec spec;
    spec.particles = 1500;
    spec.seed = 3;
    return dem::generate_packing(spec);
  }();
  return p;
}

}  // namespace

TEST_CASE("FCC sites are the corners and face centres of each unit cell", "[core][rve]") {
  const double a = 2.0;
  const std::vector<Eigen::Vector3d> one = dem::lattice_sites(dem::InclusionLayout::fcc, a, 1);
  REQUIRE(one.size() == 4);
  CHECK(one[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  CHECK(one[1].isApprox(Eigen::Vector3d(1, 1, 0)));
  CHECK(one[2].isApprox(Eigen::Vector3d(1, 0, 1)));
  CHECK(one[3].isApprox(Eigen::Vector3d(0, 1, 1)));
  // Every site has 12 nearest neighbours at a / sqrt(2) (periodic images included).
  for (const Eigen::Vector3d& s : one) {
    int neighbours = 0;
    for (const Eigen::Vector3d& t : one)
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          for (int k = -1; k <= 1; ++k) {
            const double d = (t + a * Eigen::Vector3d(i, j, k) - s).norm();
            if (std::abs(d - a / std::sqrt(2.0)) < 1e-12) ++neighbours;
          }
    CHECK(neighbours == 12);
  }
  CHECK(dem::lattice_sites(dem::InclusionLayout::fcc, a, 2).size() == 32);
  CHECK(dem::lattice_sites(dem::InclusionLayout::sc, a, 3).size() == 27);
  CHECK(dem::lattice_sites(dem::InclusionLayout::bcc, a, 1).size() == 2);
  CHECK_THROWS_AS(dem::lattice_sites(dem::InclusionLayout::random, a, 1), std::invalid_argument);
}

TEST_CASE("Inclusion radius follows from the target fraction", "[core][rve]") {
  // Four spheres of radius R in a cube of edge a fill f = 16 pi R^3 / (3 a^3).
  const double a = 1.5e-3, f = 0.5;
  const double R = dem::radius_from_fraction(f, 4, a * a * a);
  CHECK_THAT(16.0 * dem::kPi * R * R * R / (3.0 * a * a * a), WithinRel(f, 1e-14));
  dem::InclusionSpec spec;
  spec.fraction = f;
  const dem::Cell cell = dem::Cell::cube(a);
  const dem::Inclusions inc = dem::place_inclusions(cell, spec);
  CHECK(inc.centre.size() == 4);
  CHECK_THAT(inc.radius, WithinRel(R, 1e-14));
  CHECK_THAT(dem::geometric_fraction(cell, inc), WithinRel(f, 1e-14));
  // At the close-packing fraction pi / (3 sqrt 2) neighbouring FCC inclusions just touch.
  spec.fraction = dem::close_packing_fraction(dem::InclusionLayout::fcc);
  CHECK_THAT(dem::place_inclusions(cell, spec).radius,
             WithinRel(a / (2.0 * std::sqrt(2.0)), 1e-12));
  spec.fraction = 0.75;
  CHECK_THROWS_AS(dem::place_inclusions(cell, spec), dem::InputError);
  const Eigen::Vector3d edges(1, 1, 2);
  const Eigen::Matrix3d box = edges.asDiagonal();
  CHECK_THROWS_AS(dem::place_inclusions(dem::Cell(box), {}), dem::InputError);
}

TEST_CASE("Random inclusions do not overlap and fill the target fraction", "[core][rve]") {
  const dem::Cell cell = dem::Cell::cube(1.0);
  dem::InclusionSpec spec;
  spec.layout = dem::InclusionLayout::random;
  spec.count = 10;
  spec.fraction = 0.2;
  spec.seed = 5;
  const dem::Inclusions inc = dem::place_inclusions(cell, spec);
  REQUIRE(inc.centre.size() == 10);
  CHECK_THAT(dem::geometric_fraction(cell, inc), WithinRel(0.2, 1e-12));
  for (std::size_t i = 0; i < inc.centre.size(); ++i)
    for (std::size_t j = i + 1; j < inc.centre.size(); ++j) {
      const Eigen::Vector3d s = cell.fractional(inc.centre[j] - inc.centre[i]);
      const Eigen::Vector3d d = cell.h() * (s - s.array().round().matrix());
      CHECK(d.norm() >= (2.0 + spec.min_gap) * inc.radius);
    }
  spec.fraction = 0.37;
  spec.count = 3;
  spec.min_gap = 0.9;  // three spheres this large and this far apart do not fit
  CHECK_THROWS_AS(dem::place_inclusions(cell, spec), dem::InputError);
}

TEST_CASE("Segment fraction inside an inclusion, across the periodic faces", "[core][rve]") {
  const dem::Cell cell = dem::Cell::cube(1.0);
  dem::Inclusions inc;
  inc.centre = {Eigen::Vector3d(0.0, 0.5, 0.5)};  // on the face x = 0: half of it is an image
  inc.radius = 0.1;
  // From x = 0.8 to x = 1.2 through the centre's image at x = 1: 0.2 of 0.4 inside.
  CHECK_THAT(dem::segment_fraction_inside(cell, inc, Eigen::Vector3d(0.8, 0.5, 0.5),
                                          Eigen::Vector3d(0.4, 0, 0)),
             WithinAbs(0.5, 1e-12));
  // A chord at distance 0.06 from the centre has half-length 0.08.
  CHECK_THAT(dem::segment_fraction_inside(cell, inc, Eigen::Vector3d(-0.2, 0.56, 0.5),
                                          Eigen::Vector3d(0.4, 0, 0)),
             WithinAbs(0.16 / 0.4, 1e-12));
  // Starting inside: from the centre outwards over 0.2, half inside.
  CHECK_THAT(dem::segment_fraction_inside(cell, inc, Eigen::Vector3d(0.0, 0.5, 0.5),
                                          Eigen::Vector3d(0, 0.2, 0)),
             WithinAbs(0.5, 1e-12));
  CHECK(dem::inside_inclusion(cell, inc, Eigen::Vector3d(0.95, 0.5, 0.5)));
  CHECK_FALSE(dem::inside_inclusion(cell, inc, Eigen::Vector3d(0.85, 0.5, 0.5)));
}

TEST_CASE("The interface rule changes only interface bonds", "[core][rve][physics]") {
  const dem::Packing& p = small_packing();
  const std::vector<dem::Bond> base = one_phase_bonds(p, 0.4);
  dem::InclusionSpec spec;
  spec.fraction = 0.4;
  const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
  const dem::BondMaterial glass{1.0e11, 5.7, 1.0}, alumina{5.0e11, 12.2, 1.0};
  dem::RveRules rules;
  rules.interface = dem::InterfaceRule::matrix;
  const dem::RveNetwork paper = dem::build_rve_network(p, base, inc, spec, {glass, alumina}, rules);
  rules.interface = dem::InterfaceRule::series;
  const dem::RveNetwork series =
      dem::build_rve_network(p, base, inc, spec, {glass, alumina}, rules);
  rules.interface = dem::InterfaceRule::split;
  const dem::RveNetwork split = dem::build_rve_network(p, base, inc, spec, {glass, alumina}, rules);
  REQUIRE(paper.bonds.size() == base.size());
  REQUIRE(series.bonds.size() == base.size());
  std::size_t interface = 0, inclusion = 0;
  for (std::size_t b = 0; b < base.size(); ++b) {
    REQUIRE(paper.bonds[b].i == series.bonds[b].i);
    const bool is_interface = paper.bond_class[b] == dem::BondClass::interface;
    interface += is_interface ? 1 : 0;
    inclusion += paper.bond_class[b] == dem::BondClass::inclusion ? 1 : 0;
    if (is_interface) {
      // Two half-bonds in series with one alumina half are stiffer than an all-glass bond.
      CHECK(series.bonds[b].normal > paper.bonds[b].normal);
      CHECK(split.bonds[b].normal > paper.bonds[b].normal);
    } else {
      CHECK(series.bonds[b].normal == paper.bonds[b].normal);
      CHECK(series.bonds[b].shear == paper.bonds[b].shear);
      CHECK(series.bonds[b].bending == paper.bonds[b].bending);
      CHECK(series.bonds[b].twisting == paper.bonds[b].twisting);
      // Split keeps same-phase bonds, except matrix bonds whose segment clips an inclusion.
      const dem::Bond& s = split.bonds[b];
      const double frac = dem::segment_fraction_inside(p.cell, inc, p.x[s.i],
                                                       p.cell.branch(p.x[s.i], p.x[s.j], s.image));
      if (frac == 0.0 || frac == 1.0) CHECK_THAT(s.normal, WithinRel(paper.bonds[b].normal, 1e-12));
    }
  }
  CHECK(interface > 0);
  CHECK(inclusion > 0);
  // Phase by centre.
  for (std::size_t q = 0; q < p.x.size(); ++q)
    CHECK(paper.phase[q] == (dem::inside_inclusion(p.cell, inc, p.x[q]) ? 1 : 0));
}

TEST_CASE("Sphere volume inside an inclusion: exact lens volumes", "[core][rve]") {
  const dem::Cell cell = dem::Cell::cube(1.0);
  dem::Inclusions inc;
  inc.centre = {Eigen::Vector3d(0.5, 0.5, 0.5)};
  inc.radius = 0.2;
  const Eigen::Vector3d c = inc.centre[0];
  CHECK(dem::sphere_fraction_inside(cell, inc, c, 0.05) == 1.0);
  CHECK(dem::sphere_fraction_inside(cell, inc, c + Eigen::Vector3d(0.26, 0, 0), 0.05) == 0.0);
  // Equal radii at distance R: the lens is 5 pi R^3 / 12, i.e. 5/16 of either sphere.
  CHECK_THAT(dem::sphere_fraction_inside(cell, inc, c + Eigen::Vector3d(0, 0.2, 0), 0.2),
             WithinRel(5.0 / 16.0, 1e-12));
  // Across the periodic boundary: an inclusion at the corner, the sphere at the far corner.
  dem::Inclusions corner;
  corner.centre = {Eigen::Vector3d::Zero()};
  corner.radius = 0.2;
  CHECK_THAT(dem::sphere_fraction_inside(cell, corner, Eigen::Vector3d(1.0, 1.0, 0.8), 0.2),
             WithinRel(5.0 / 16.0, 1e-12));
  // A sphere centred on a convex surface lies less than half inside, by 3 r / (16 R) to first
  // order.
  const double r = 0.01;
  const double f = dem::sphere_fraction_inside(cell, inc, c + Eigen::Vector3d(0.2, 0, 0), r);
  CHECK(f < 0.5);
  CHECK_THAT(0.5 - f, WithinRel(3.0 * r / (16.0 * 0.2), 0.05));
}

TEST_CASE("The majority rule: phase by the larger part of the sphere, series bonds",
          "[core][rve][physics]") {
  const dem::Packing& p = small_packing();
  const std::vector<dem::Bond> base = one_phase_bonds(p, 0.4);
  dem::InclusionSpec spec;
  spec.fraction = 0.4;
  const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
  const dem::BondMaterial glass{1.0e11, 5.7, 1.0}, alumina{5.0e11, 12.2, 1.0};
  dem::RveRules rules;
  rules.interface = dem::InterfaceRule::series;
  const dem::RveNetwork series =
      dem::build_rve_network(p, base, inc, spec, {glass, alumina}, rules);
  rules.interface = dem::InterfaceRule::majority;
  const dem::RveNetwork major = dem::build_rve_network(p, base, inc, spec, {glass, alumina}, rules);
  REQUIRE(major.bonds.size() == base.size());
  std::size_t moved = 0;
  for (std::size_t q = 0; q < p.x.size(); ++q) {
    const double inside = dem::sphere_fraction_inside(p.cell, inc, p.x[q], p.radius[q]);
    CHECK(major.phase[q] == (inside > 0.5 ? 1 : 0));
    // A sphere centred outside a convex inclusion is less than half inside: the rule only moves
    // spheres centred inside, near the surface, to the matrix.
    CHECK(major.phase[q] <= series.phase[q]);
    moved += major.phase[q] != series.phase[q] ? 1 : 0;
  }
  CHECK(moved > 0);
  const dem::BondMaterial materials[2] = {glass, alumina};
  std::size_t changed = 0;
  for (std::size_t b = 0; b < base.size(); ++b) {
    const dem::Bond& m = major.bonds[b];
    const int pi = major.phase[m.i], pj = major.phase[m.j];
    // Every bond is the series flat-joint law of its two spheres' (majority) phases: bonds inside
    // one phase are that phase's bonds, only interface bonds mix.
    const dem::Bond expect =
        dem::flat_joint_bond(p.radius[m.i], materials[pi], p.radius[m.j], materials[pj]);
    CHECK(m.normal == expect.normal);
    CHECK(m.shear == expect.shear);
    CHECK(m.bending == expect.bending);
    CHECK(m.twisting == expect.twisting);
    CHECK((major.bond_class[b] == dem::BondClass::interface) == (pi != pj));
    // Against the centre rule, only bonds touching a moved sphere change.
    const bool touches =
        major.phase[m.i] != series.phase[m.i] || major.phase[m.j] != series.phase[m.j];
    if (!touches) CHECK(m.normal == series.bonds[b].normal);
    changed += m.normal != series.bonds[b].normal ? 1 : 0;
  }
  CHECK(changed > 0);
}

TEST_CASE("Bond disk quadrature: unit area, polar second moment 1/2", "[core][rve]") {
  const std::vector<dem::DiskPoint>& q = dem::bond_disk_quadrature();
  double w = 0.0, rho2 = 0.0, ux = 0.0, uy = 0.0;
  for (const dem::DiskPoint& d : q) {
    CHECK(d.u * d.u + d.v * d.v < 1.0);
    w += d.w;
    rho2 += d.w * (d.u * d.u + d.v * d.v);
    ux += d.w * d.u * d.u;
    uy += d.w * d.v * d.v;
  }
  CHECK_THAT(w, WithinAbs(1.0, 1e-14));
  CHECK_THAT(rho2, WithinAbs(0.5, 1e-14));
  CHECK_THAT(ux, WithinAbs(0.25, 1e-14));  // bending about either axis: I = A R^2 / 4
  CHECK_THAT(uy, WithinAbs(0.25, 1e-14));
}

TEST_CASE("A pore RVE removes the fragments it cuts loose and counts them", "[core][rve]") {
  // Simple cubic lattice of spacing a: each sphere bonds to its six face neighbours. Pores of
  // radius 0.3 a centred on the ten lattice sites around the pair (2,2,2)-(3,2,2) remove those
  // spheres (centre rule) and leave the pair bonded only to each other: one 2-sphere fragment.
  const double a = 1.0e-3;
  const int n = 6;
  const dem::Packing p = dem::testing::simple_cubic(a, n);
  const std::vector<dem::Bond> base = one_phase_bonds(p, 0.1);
  REQUIRE(base.size() == 3u * n * n * n);
  auto site = [&](int i, int j, int k) -> Eigen::Vector3d {
    return a * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  };
  auto index = [&](int i, int j, int k) { return static_cast<std::size_t>((i * n + j) * n + k); };
  dem::Inclusions pores;
  pores.radius = 0.3 * a;
  pores.centre = {site(1, 2, 2), site(4, 2, 2), site(2, 1, 2), site(2, 3, 2), site(2, 2, 1),
                  site(2, 2, 3), site(3, 1, 2), site(3, 3, 2), site(3, 2, 1), site(3, 2, 3)};
  dem::InclusionSpec spec;
  spec.kind = dem::InclusionKind::pore;
  dem::RveRules rules;
  rules.pore = dem::PoreRule::centre;
  const dem::RveNetwork rve =
      dem::build_rve_network(p, base, pores, spec, {dem::BondMaterial{}}, rules);
  CHECK(rve.pore_spheres == 10);
  CHECK(rve.fragment_clusters == 1);
  CHECK(rve.fragment_spheres == 2);
  CHECK(rve.removed[index(2, 2, 2)] == 1);
  CHECK(rve.removed[index(3, 2, 2)] == 1);
  CHECK(rve.removed[index(1, 2, 2)] == 1);
  CHECK(rve.removed[index(0, 0, 0)] == 0);
  // Removed: 6 bonds at each of the 10 pore spheres, less the 4 bonds joining two pore spheres
  // ((2,1,2)-(3,1,2) and its three like), plus the pair's own bond: 60 - 4 + 1.
  CHECK(rve.removed_bonds == 57);
  CHECK(rve.bonds.size() == base.size() - 57);
  for (const dem::Bond& b : rve.bonds) CHECK((rve.removed[b.i] == 0 && rve.removed[b.j] == 0));
  const dem::NetworkTopology topo = dem::analyse_topology(p.x.size(), rve.bonds);
  CHECK(topo.spanning_components == 1);
  CHECK(topo.floating_clusters == 0);
  CHECK(rve.removed_sphere_volume ==
        Approx(12 * 4.0 / 3.0 * dem::kPi * std::pow(0.5 * a, 3)).epsilon(1e-12));
}

TEST_CASE("Pore rules: centre removes most, segment and fibre keep partial bonds",
          "[core][rve][physics]") {
  const dem::Packing& p = small_packing();
  const std::vector<dem::Bond> base = one_phase_bonds(p, 0.4);
  dem::InclusionSpec spec;
  spec.kind = dem::InclusionKind::pore;
  spec.fraction = 0.3;
  const dem::Inclusions inc = dem::place_inclusions(p.cell, spec);
  const dem::BondMaterial glass{1.0e11, 5.7, 1.0};
  std::size_t removed[4];
  for (int k = 0; k < 4; ++k) {
    dem::RveRules rules;
    rules.pore = static_cast<dem::PoreRule>(k);
    const dem::RveNetwork rve = dem::build_rve_network(p, base, inc, spec, {glass}, rules);
    removed[k] = rve.removed_bonds;
    if (rules.pore == dem::PoreRule::segment || rules.pore == dem::PoreRule::fibre) {
      bool partial = false;
      for (const dem::Bond& b : rve.bonds) {
        const dem::Bond full = dem::flat_joint_bond(p.radius[b.i], glass, p.radius[b.j], glass);
        CHECK(b.normal <= full.normal * (1.0 + 1e-12));
        CHECK(b.twisting <= full.twisting * (1.0 + 1e-12));
        partial = partial || b.normal < 0.999 * full.normal;
        // Fibre: a bond whose whole cylinder lies in the matrix is the plain flat-joint bond.
        if (rules.pore == dem::PoreRule::fibre) {
          const std::vector<double> s = dem::fibre_fractions_inside(
              p.cell, inc, p.x[b.i], p.cell.branch(p.x[b.i], p.x[b.j], b.image),
              std::min(p.radius[b.i], p.radius[b.j]));
          bool clear = true;
          double kept = 0.0;
          for (std::size_t k = 0; k < s.size(); ++k) {
            clear = clear && s[k] == 0.0;
            kept += dem::bond_disk_quadrature()[k].w * (1.0 - s[k]);
          }
          if (clear) CHECK(b.normal == full.normal);
          CHECK_THAT(b.normal, WithinRel(kept * full.normal, 1e-12));
        }
      }
      CHECK(partial);
    }
  }
  CHECK(removed[0] > removed[1]);
  CHECK(removed[1] > removed[2]);
  // Fibre removes a bond only when its whole cylinder is in a pore, segment when its centre line
  // is: fibre removes no more.
  CHECK(removed[3] <= removed[2]);
  CHECK_THROWS_AS(dem::build_rve_network(p, base, inc, dem::InclusionSpec{}, {glass}, {}),
                  dem::InputError);
}

TEST_CASE("Fibres wholly inside a pore are inside by exactly 1, up to the pore's surface",
          "[core][rve]") {
  // One pore of radius R at the centre of a unit cube; a bond of length L and cross-section
  // radius r_b along x, its mid-point at distance d from the pore centre. Every fibre end lies
  // within hypot(L/2, r_b) of the mid-point, so for d + hypot(L/2, r_b) < R every fibre is whole
  // inside: 1 exactly, whether or not the short cut for deep bonds applies (it does well inside,
  // not near the surface).
  const dem::Cell cell = dem::Cell::cube(1.0);
  dem::Inclusions inc;
  inc.centre = {Eigen::Vector3d(0.5, 0.5, 0.5)};
  inc.radius = 0.3;
  const double L = 0.04, r_b = 0.015, ends = std::hypot(0.5 * L, r_b);
  const Eigen::Vector3d l(L, 0.0, 0.0);
  for (double d : {0.0, 0.1, 0.2, inc.radius - ends - 1e-7, inc.radius - ends - 1e-12}) {
    INFO("d = " << d);
    const Eigen::Vector3d mid = inc.centre[0] + Eigen::Vector3d(0.0, d, 0.0);
    const std::vector<double> s = dem::fibre_fractions_inside(cell, inc, mid - 0.5 * l, l, r_b);
    bool all_whole = true;
    for (double v : s) all_whole = all_whole && v == 1.0;
    CHECK(all_whole);
  }
  // Across the surface the fibres nearer the centre are more inside.
  const Eigen::Vector3d mid = inc.centre[0] + Eigen::Vector3d(0.0, inc.radius, 0.0);
  const std::vector<double> s = dem::fibre_fractions_inside(cell, inc, mid - 0.5 * l, l, r_b);
  CHECK(*std::min_element(s.begin(), s.end()) == 0.0);
  CHECK(*std::max_element(s.begin(), s.end()) > 0.5);
}

TEST_CASE("Images within reach: the short cut visits every image the 27-image loop keeps",
          "[core][rve]") {
  // Sheared and stretched cells, random centres and points (also outside the cell), reaches from
  // tiny to beyond the cell: the images at distance < reach are the same, bit for bit, in order.
  std::mt19937_64 random(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t short_cuts = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
    h(0, 1) = 0.4 * u(random);
    h(1, 2) = 0.4 * u(random);
    h(2, 2) = 1.0 + 0.5 * u(random);
    const dem::Cell cell(h);
    const Eigen::Vector3d c = h * Eigen::Vector3d(u(random), u(random), u(random)).cwiseAbs();
    const Eigen::Vector3d x = h * (1.5 * Eigen::Vector3d(u(random), u(random), u(random)));
    const double reach = std::pow(10.0, 1.5 * u(random) - 0.8);
    std::vector<Eigen::Vector3d> all, within;
    const Eigen::Vector3d s = cell.fractional(x - c);
    const Eigen::Vector3d base = c + cell.h() * s.array().round().matrix();
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const Eigen::Vector3d image = base + cell.h() * Eigen::Vector3d(i, j, k);
          if ((image - x).squaredNorm() < reach * reach) all.push_back(image);
        }
    std::size_t visits = 0;
    dem::detail::for_each_image_within(cell, dem::detail::image_spacing(cell), c, x, reach,
                                       [&](const Eigen::Vector3d& image) {
                                         ++visits;
                                         if ((image - x).squaredNorm() < reach * reach)
                                           within.push_back(image);
                                       });
    short_cuts += visits == 1 ? 1 : 0;
    REQUIRE(within.size() == all.size());
    for (std::size_t k = 0; k < all.size(); ++k) CHECK(within[k] == all[k]);
  }
  CHECK(short_cuts > 300);  // the short cut is taken, not only the full loop
}
