// Rattlers, floating clusters and the spanning check of a bond network.
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "core/io/scene.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/statics/bond_operator.hpp"
#include "lattices.hpp"

namespace {

dem::Bond bond(std::uint32_t i, std::uint32_t j, Eigen::Vector3i image) {
  dem::Bond b;
  b.i = i;
  b.j = j;
  b.image = image;
  b.normal = b.shear = b.bending = b.twisting = 1.0;
  return b;
}

}  // namespace

TEST_CASE("A sphere bonded to its own images in three directions spans the cell",
          "[core][topology]") {
  const auto t = dem::analyse_topology(
      1, {bond(0, 0, {1, 0, 0}), bond(0, 0, {0, 1, 0}), bond(0, 0, {0, 0, 1})});
  CHECK(t.spanning_components == 1);
  CHECK(t.loaded_spheres == 1);
  CHECK(t.component[0] == 0);
}

TEST_CASE("Rattlers, floating clusters and slabs are excluded and counted", "[core][topology]") {
  // Sphere 0 spans alone; 1-2 form a floating pair; 3 is a rattler; 4 spans only along x and y (a
  // slab), which has zero-energy modes of its own.
  const auto t = dem::analyse_topology(
      5, {bond(0, 0, {1, 0, 0}), bond(0, 0, {0, 1, 0}), bond(0, 0, {0, 0, 1}),
          bond(1, 2, {0, 0, 0}), bond(4, 4, {1, 0, 0}), bond(4, 4, {0, 1, 0})});
  CHECK(t.spanning_components == 1);
  CHECK(t.loaded_spheres == 1);
  CHECK(t.rattlers == 1);
  CHECK(t.floating_clusters == 2);
  CHECK(t.floating_spheres == 3);
  CHECK(t.component == std::vector<int>{0, -1, -1, -1, -1});
}

TEST_CASE("A network that does not span the cell is refused", "[core][topology][errors]") {
  // A simple cubic lattice bonded only along x: chains, no stiffness across them.
  dem::Packing p = dem::testing::simple_cubic(1e-3, 2);
  std::vector<dem::Bond> chains;
  for (std::uint32_t s = 0; s < p.x.size(); ++s) chains.push_back(bond(s, s, {1, 0, 0}));
  const auto t = dem::analyse_topology(p.x.size(), chains);
  CHECK(t.spanning_components == 0);
  CHECK_THROWS_AS(dem::BondOperator(p.cell, p.x, p.radius, chains, t), dem::NumericalError);
}

TEST_CASE("A gap that bonds nothing is refused naming the gap ratio", "[core][bonding][errors]") {
  dem::Packing p = dem::testing::simple_cubic(1e-3, 2);
  for (double& r : p.radius) r *= 0.5;  // spheres far apart
  dem::BondingOptions options;
  options.gap_ratio = 0.1;
  CHECK_THROWS_WITH(
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {{1e9, 2.0, 1.0}}, options),
      Catch::Contains("gap ratio = 0.1 bonds nothing"));
  options.gap_ratio = -1.0;
  CHECK_THROWS_AS(dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {{1e9, 2.0, 1.0}}, options),
                  dem::InputError);
}

TEST_CASE("Gap errors name where the gap came from, not a scene key for a command-line value",
          "[core][bonding][errors]") {
  dem::Packing p = dem::testing::simple_cubic(1e-3, 2);
  for (double& r : p.radius) r *= 0.5;  // spheres far apart
  dem::BondingOptions options;
  options.gap_ratio = 0.1;
  options.gap_ratio_name = "--gap";
  const std::vector<int> phase(p.x.size(), 0);
  CHECK_THROWS_WITH(
      dem::build_bonds(p, phase, {{1e9, 2.0, 1.0}}, options),
      Catch::StartsWith("--gap = 0.1 bonds nothing") && !Catch::Contains("bonding.gap_ratio"));
  options.gap_ratio = -1.0;
  CHECK_THROWS_WITH(dem::build_bonds(p, phase, {{1e9, 2.0, 1.0}}, options),
                    Catch::StartsWith("--gap must be a finite ratio"));
  const dem::Scene scene = dem::parse_scene(
      R"({"format": "dempc-scene", "version": 1, "units": "SI", "packing": {"particles": 10},
          "materials": {"glass": {"E_star": 1e11, "K_star": 5.6}}, "matrix": "glass"})",
      "scene.json", ".");
  CHECK(scene.bonding.gap_ratio_name == "bonding.gap_ratio");
}
