// Contact laws: each law's stiffness formulas, installation rule and JSON form, and what the
// solvers make of them on lattices with closed-form moduli.
#include <catch2/catch.hpp>
#include <cstring>

#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/scene.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/contact_law.hpp"
#include "core/packing/generator.hpp"
#include "core/statics/homogenization.hpp"
#include "core/statics/static_network.hpp"
#include "tests/core/lattices.hpp"

using Catch::Matchers::WithinRel;

namespace {

dem::ContactLaw yade(double f, double alpha_kr = 2.0, double alpha_ktw = 2.0) {
  dem::ContactLaw law;
  law.name = dem::ContactLawName::yade_cohfrict;
  law.interaction_detection_factor = f;
  law.alpha_kr = alpha_kr;
  law.alpha_ktw = alpha_ktw;
  return law;
}

dem::ContactLaw lammps(double r_min, double r_max, bool normalize) {
  dem::ContactLaw law;
  law.name = dem::ContactLawName::lammps_bpm_rotational;
  law.r_min = r_min;
  law.r_max = r_max;
  law.normalize = normalize;
  law.Kb_per_Kr = 3e-9;
  law.Kt_per_Ks = 5e-9;
  return law;
}

dem::Sample sample_with(const dem::Packing& p, const dem::BondMaterial& m,
                        const dem::ContactLaw& law) {
  dem::Sample s;
  s.packing = p;
  s.phase.assign(p.x.size(), 0);
  s.materials = {m};
  s.phase_names = {"phase"};
  s.bonding.law = law;
  return s;
}

}  // namespace

TEST_CASE("yade_cohfrict stiffnesses are Ip2_CohFrictMat_CohFrictMat_CohFrictPhys's",
          "[core][law]") {
  // Two materials (young, 1/poisson as K*), radii 1 m and 2 m: Yade's harmonic combinations.
  const dem::BondMaterial a{7e9, 1.0 / 0.3, 1.0}, b{3e9, 1.0 / 0.5, 1.0};
  const dem::Bond k = dem::law_bond(yade(1.2, 0.7, 0.4), 1.0, a, 2.0, b, 3.2);
  const double kn = 2.0 * 7e9 * 1.0 * 3e9 * 2.0 / (7e9 * 1.0 + 3e9 * 2.0);
  const double ks = 2.0 * (7e9 * 0.3) * (3e9 * 2.0 * 0.5) / (7e9 * 0.3 + 3e9 * 2.0 * 0.5);
  CHECK_THAT(k.normal, WithinRel(kn, 1e-15));
  CHECK_THAT(k.shear, WithinRel(ks, 1e-15));
  CHECK_THAT(k.bending, WithinRel(0.7 * ks * 1.0 * 2.0, 1e-15));
  CHECK_THAT(k.twisting, WithinRel(0.4 * ks * 1.0 * 2.0, 1e-15));
  // What yade 2023.02a printed for this pair (phys.kn, ks, kr, ktw; two spheres, f = 1.2,
  // setCohesionNow): the formulas are Yade's, not a reading of its documentation.
  CHECK_THAT(k.normal, WithinRel(6461538461.538462, 1e-15));
  CHECK_THAT(k.shear, WithinRel(2470588235.2941175, 1e-15));
  CHECK_THAT(k.bending, WithinRel(3458823529.411764, 1e-15));
  CHECK_THAT(k.twisting, WithinRel(1976470588.2352943, 1e-15));
  // One material: ks = poisson kn.
  const dem::Bond one = dem::law_bond(yade(1.0), 1.0, a, 2.0, a, 3.0);
  CHECK_THAT(one.shear, WithinRel(0.3 * one.normal, 1e-15));
}

TEST_CASE("lammps_bpm_rotational takes Kr Ks Kt Kb as given, or per r0 with normalize",
          "[core][law]") {
  const dem::BondMaterial m{4e5, 2.0, 1.0};  // Kr = 4e5, Ks = Kr / 2
  const dem::Bond plain = dem::law_bond(lammps(0.0, 1.0, false), 1e-4, m, 2e-4, m, 2.5e-4);
  CHECK(plain.normal == 4e5);
  CHECK(plain.shear == 2e5);
  CHECK_THAT(plain.bending, WithinRel(3e-9 * 4e5, 1e-15));
  CHECK_THAT(plain.twisting, WithinRel(5e-9 * 2e5, 1e-15));
  const dem::Bond per_r0 = dem::law_bond(lammps(0.0, 1.0, true), 1e-4, m, 2e-4, m, 2.5e-4);
  CHECK_THAT(per_r0.normal, WithinRel(4e5 / 2.5e-4, 1e-15));
  CHECK_THAT(per_r0.shear, WithinRel(2e5 / 2.5e-4, 1e-15));
  CHECK(per_r0.bending == plain.bending);  // LAMMPS normalises forces, not torques
  CHECK(per_r0.twisting == plain.twisting);
}

TEST_CASE("flat_joint through the law is bitwise flat_joint_bond", "[core][law]") {
  const dem::BondMaterial a{1e11, 5.6, 0.8}, b{3e10, 2.0, 1.0};
  const dem::Bond via_law = dem::law_bond(dem::ContactLaw{}, 1.1e-4, a, 0.9e-4, b, 2.3e-4);
  const dem::Bond direct = dem::flat_joint_bond(1.1e-4, a, 0.9e-4, b);
  CHECK(std::memcmp(&via_law.normal, &direct.normal, 4 * sizeof(double)) == 0);
}

TEST_CASE("Each law installs the pairs of its own rule", "[core][law]") {
  // Simple cubic, touching spheres R = a/2: neighbours at a (6), face diagonals at sqrt(2) a (12).
  const double a = 1e-3;
  const dem::Packing p = dem::testing::simple_cubic(a, 4);
  const std::size_t n = p.x.size();
  const dem::BondMaterial m{1e9, 2.0, 1.0};
  auto bonds = [&](const dem::ContactLaw& law) {
    dem::BondingOptions o;
    o.law = law;
    return dem::build_bonds(p, std::vector<int>(n, 0), {m}, o).size();
  };
  CHECK(bonds(yade(1.01)) == 3 * n);          // d <= 1.01 (Ra + Rb) = 1.01 a
  CHECK(bonds(yade(1.5)) == 9 * n);           // sqrt(2) a <= 1.5 a as well
  CHECK(bonds(lammps(0.0, 1.01 * a, false)) == 3 * n);
  CHECK(bonds(lammps(1.01 * a, 1.5 * a, false)) == 6 * n);  // the diagonals only
  dem::BondingOptions o;
  o.law = lammps(1.5 * a, 1.6 * a, false);
  CHECK_THROWS_WITH(dem::build_bonds(p, std::vector<int>(n, 0), {m}, o),
                    Catch::Contains("bonds nothing"));
}

TEST_CASE("On a simple cubic lattice C11 = kn / a and C12 = 0 under each law", "[core][law]") {
  const double a = 1e-3;
  const dem::Packing p = dem::testing::simple_cubic(a, 3);
  const dem::StaticSolverOptions solver;
  // Yade: kn = 2 E R R / (2 R) = E R = E a / 2.
  const dem::Homogenization y =
      dem::homogenize(sample_with(p, {2e9, 1.0 / 0.4, 1.0}, yade(1.01)), solver);
  CHECK_THAT(y.solution.C(0, 0), WithinRel(2e9 * 0.5 * a / a, 1e-6));
  CHECK(std::abs(y.solution.C(0, 1)) <= 1e-6 * y.solution.C(0, 0));
  // LAMMPS: kn = Kr, or Kr / r0 with normalize (r0 = a).
  const dem::Homogenization l =
      dem::homogenize(sample_with(p, {5e5, 2.0, 1.0}, lammps(0.0, 1.01 * a, false)), solver);
  CHECK_THAT(l.solution.C(0, 0), WithinRel(5e5 / a, 1e-6));
  const dem::Homogenization ln =
      dem::homogenize(sample_with(p, {5e2, 2.0, 1.0}, lammps(0.0, 1.01 * a, true)), solver);
  CHECK_THAT(ln.solution.C(0, 0), WithinRel(5e2 / (a * a), 1e-6));
}

TEST_CASE("Under yade_cohfrict E is proportional to young and nu depends on poisson only",
          "[core][law]") {
  dem::PackingSpec spec;
  spec.particles = 600;
  spec.seed = 4;
  const dem::Packing p = dem::generate_packing(spec);
  const dem::StaticSolverOptions solver;
  const dem::Homogenization h1 = dem::homogenize(sample_with(p, {1e9, 3.0, 1.0}, yade(1.2)), solver);
  const dem::Homogenization h3 = dem::homogenize(sample_with(p, {3e9, 3.0, 1.0}, yade(1.2)), solver);
  CHECK_THAT(h3.isotropic.E, WithinRel(3.0 * h1.isotropic.E, 1e-9));
  CHECK_THAT(h3.isotropic.nu, WithinRel(h1.isotropic.nu, 1e-9));
  // A kept network restiffened under the law is bitwise a fresh build.
  dem::StaticNetwork kept(sample_with(p, {1e9, 3.0, 1.0}, yade(1.2)));
  kept.restiffen(std::vector<dem::BondMaterial>{{3e9, 5.0, 1.0}});
  dem::StaticNetwork fresh(sample_with(p, {3e9, 5.0, 1.0}, yade(1.2)));
  REQUIRE(kept.bonds().size() == fresh.bonds().size());
  for (std::size_t k = 0; k < kept.bonds().size(); ++k) {
    const dem::Bond &u = kept.bonds()[k], &v = fresh.bonds()[k];
    REQUIRE((u.i == v.i && u.j == v.j && u.image == v.image));
    REQUIRE(std::memcmp(&u.normal, &v.normal, 4 * sizeof(double)) == 0);
  }
}

TEST_CASE("Bad law parameters are refused naming the field and the range", "[core][law][errors]") {
  dem::ContactLaw y = yade(0.9);
  CHECK_THROWS_WITH(dem::validate(y, "law"), Catch::Contains("law.interactionDetectionFactor"));
  y = yade(1.2, -1.0);
  CHECK_THROWS_WITH(dem::validate(y, "law"), Catch::Contains("law.alphaKr"));
  y = yade(1.2);
  y.avoid_granular_ratcheting = true;
  CHECK_NOTHROW(dem::validate(y, "law"));  // Yade's default kinematics are modelled
  CHECK_THROWS_WITH(dem::validate(lammps(2e-4, 1e-4, false), "law"), Catch::Contains("law.rmax"));
  CHECK_THROWS_WITH(dem::contact_law_name_from_string("pfc", "law.name"),
                    Catch::Contains("lammps_bpm_rotational"));
}

namespace {

const std::string kYadeScene = R"({
  "format": "dempc-scene", "version": 1, "units": "SI",
  "packing": {"particles": 500, "mean_radius": 1e-4, "seed": 3},
  "law": {"name": "yade_cohfrict", "alphaKr": 1.5, "interactionDetectionFactor": 1.2,
          "avoidGranularRatcheting": false},
  "materials": {"glass": {"young": 9e10, "poisson": 0.25}},
  "matrix": "glass"
})";

std::string scene_replaced(const std::string& from, const std::string& to) {
  std::string s = kYadeScene;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("A scene selects its law and gives materials in the law's own names",
          "[core][law][scene]") {
  const dem::Scene s = dem::parse_scene(kYadeScene, "scene.json", ".");
  CHECK(s.bonding.law.name == dem::ContactLawName::yade_cohfrict);
  CHECK(s.bonding.law.alpha_kr == 1.5);
  CHECK(s.bonding.law.alpha_ktw == 2.0);  // Yade's default
  CHECK(s.bonding.law.interaction_detection_factor == 1.2);
  CHECK(s.materials.at("glass").E_star == 9e10);
  CHECK(s.materials.at("glass").K_star == 1.0 / 0.25);

  auto refused = [](const std::string& text, const std::string& names) {
    CHECK_THROWS_WITH(dem::parse_scene(text, "scene.json", "."), Catch::Contains(names));
  };
  refused(scene_replaced("\"young\"", "\"E_star\""), "young");
  refused(scene_replaced("\"alphaKr\"", "\"alpha_kr\""), "law.alpha_kr");
  refused(scene_replaced("\"yade_cohfrict\"", "\"pfc_linearpbond\""), "law.name");
  // Yade's default kinematics: the static solver's, refused on the explicit path.
  CHECK_NOTHROW(dem::parse_scene(
      scene_replaced("\"avoidGranularRatcheting\": false", "\"avoidGranularRatcheting\": true"),
      "scene.json", "."));
  refused(scene_replaced("\"avoidGranularRatcheting\": false",
                         "\"avoidGranularRatcheting\": true}, \"solver\": {\"type\": \"explicit\""),
          "avoidGranularRatcheting");
  refused(scene_replaced("\"matrix\": \"glass\"",
                         "\"matrix\": \"glass\", \"solver\": {\"type\": \"explicit\", "
                         "\"contacts\": {\"friction\": 0.5}}"),
          "solver.contacts");
  refused(scene_replaced("\"matrix\": \"glass\"",
                         "\"matrix\": \"glass\", \"inclusions\": {\"fraction\": 0.1, "
                         "\"material\": \"glass\"}"),
          "inclusions");
}

TEST_CASE("A hand-written LAMMPS law block gives bond_coeff's Kt, Kb or their ratios",
          "[core][law][io]") {
  // Export reads such blocks (no "local" row): Kr, Ks per phase, and Kt, Kb as LAMMPS takes
  // them, which must come back as lammps_bond_coeff gives them.
  nlohmann::json block = {{"name", "lammps_bpm_rotational"},
                          {"parameters",
                           {{"Kr", 1.25e7}, {"Ks", 3.5e6}, {"Kt", 2.5e-2}, {"Kb", 1.75e-2},
                            {"normalize", true}, {"rmin", 0.0}, {"rmax", 2.4e-4}}}};
  dem::BondMaterial m;
  const dem::ContactLaw law = dem::read_law_block(block, "t.json: law", m);
  const dem::LammpsBondCoeff c = dem::lammps_bond_coeff(law, m);
  CHECK(c.Kr == 1.25e7);
  CHECK(c.Ks == 3.5e6);
  CHECK(c.Kt == 2.5e-2);
  CHECK(c.Kb == 1.75e-2);
  CHECK(law.normalize);
  // The ratios instead: Kb = Kb_per_Kr Kr.
  block["parameters"].erase("Kb");
  block["parameters"]["Kb_per_Kr"] = 1.5e-9;
  CHECK(dem::lammps_bond_coeff(dem::read_law_block(block, "t.json: law", m), m).Kb ==
        1.5e-9 * 1.25e7);
  // Both, disagreeing: refused naming the value.
  block["parameters"]["Kb"] = 1.75e-2;
  CHECK_THROWS_WITH(dem::read_law_block(block, "t.json: law", m),
                    Catch::Contains("t.json: law.parameters.Kb") &&
                        Catch::Contains("disagrees"));
  // A law block without per-phase keys (a phases file's "law"): the ratios are required.
  const nlohmann::json named = {{"name", "lammps_bpm_rotational"},
                                {"parameters", {{"Kb", 1.75e-2}, {"rmin", 0.0}, {"rmax", 1.0}}}};
  CHECK_THROWS_WITH(dem::read_named_law(named, "p.json: phases[0].law"),
                    Catch::Contains("p.json: phases[0].law.parameters.Kb_per_Kr"));
}
