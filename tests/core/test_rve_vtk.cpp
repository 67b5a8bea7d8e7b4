// VTK export of an RVE: the .vtu files are well-formed XML with the right counts, and the bond
// forces are those of the bond operator.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/elasticity/voigt.hpp"
#include "core/io/vtk_export.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/packing/generator.hpp"
#include "core/rve/builder.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/homogenization.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Well-formedness of the XML subset the writer uses: a declaration, then properly nested
// <tag ...>, </tag> and <tag .../>; returns "" or the first problem.
std::string xml_problem(const std::string& text) {
  std::vector<std::string> open;
  std::size_t pos = 0;
  if (text.rfind("<?xml", 0) != 0) return "no XML declaration";
  pos = text.find("?>") + 2;
  while ((pos = text.find('<', pos)) != std::string::npos) {
    const std::size_t end = text.find('>', pos);
    if (end == std::string::npos) return "unterminated tag";
    const std::string tag = text.substr(pos + 1, end - pos - 1);
    if (tag.empty()) return "empty tag";
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return "mismatched </" + tag + ">";
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find(' ')));
    }
    pos = end + 1;
  }
  return open.empty() ? "" : "unclosed <" + open.back() + ">";
}

// The values of data array `name` (empty if there is none).
std::vector<double> values_in(const std::string& text, const std::string& name) {
  const std::size_t at = text.find("Name=\"" + name + "\"");
  if (at == std::string::npos) return {};
  const std::size_t begin = text.find('>', at) + 1, end = text.find("</DataArray>", begin);
  std::istringstream body(text.substr(begin, end - begin));
  std::vector<double> values;
  std::string token;
  while (body >> token) values.push_back(std::stod(token));
  return values;
}

std::size_t tokens_in(const std::string& text, const std::string& name) {
  return values_in(text, name).size();
}

std::size_t attribute(const std::string& text, const std::string& name) {
  std::smatch m;
  REQUIRE(std::regex_search(text, m, std::regex(name + "=\"([0-9]+)\"")));
  return std::stoul(m[1]);
}

}  // namespace

TEST_CASE("VTK files of a porous RVE parse and hold every sphere and bond", "[core][vtk]") {
  dem::PackingSpec spec;
  spec.particles = 800;
  spec.seed = 4;
  const dem::Packing p = dem::generate_packing(spec);
  const dem::BondMaterial glass{1e11, 5.7, 1.0};
  const std::vector<dem::Bond> base =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {glass}, dem::BondingOptions{});
  dem::InclusionSpec is;
  is.kind = dem::InclusionKind::pore;
  is.fraction = 0.2;
  const dem::RveNetwork rve =
      dem::build_rve_network(p, base, dem::place_inclusions(p.cell, is), is, {glass}, {});
  dem::Sample sample;
  sample.packing = p;
  sample.phase.assign(p.x.size(), 0);
  sample.materials = {glass};
  const dem::Homogenization h = dem::homogenize(sample, rve.bonds, dem::StaticSolverOptions{});
  const std::string dir = (std::filesystem::temp_directory_path() / "dempc_test_vtk").string();
  std::filesystem::create_directories(dir);
  std::vector<int> classes;
  for (dem::BondClass c : rve.bond_class) classes.push_back(static_cast<int>(c));
  dem::VtkExportOptions options;
  options.load_case = 5;
  const std::vector<std::string> files = dem::write_vtk(
      dir + "/rve", p, rve.phase, rve.removed, rve.bonds, classes, h.topology, h.solution, options);
  REQUIRE(files.size() == 2);
  const std::string spheres = slurp(files[0]), bonds = slurp(files[1]);
  CHECK(xml_problem(spheres) == "");
  CHECK(xml_problem(bonds) == "");
  std::size_t kept = 0;
  for (char r : rve.removed) kept += r ? 0 : 1;
  CHECK(kept < p.x.size());
  CHECK(attribute(spheres, "NumberOfPoints") == kept);
  CHECK(attribute(spheres, "NumberOfCells") == kept);
  CHECK(tokens_in(spheres, "radius") == kept);
  CHECK(tokens_in(spheres, "displacement") == 3 * kept);
  CHECK(tokens_in(spheres, "connectivity") == kept);
  CHECK(attribute(bonds, "NumberOfPoints") == 2 * rve.bonds.size());
  CHECK(attribute(bonds, "NumberOfCells") == rve.bonds.size());
  CHECK(tokens_in(bonds, "normal_force") == rve.bonds.size());
  CHECK(tokens_in(bonds, "connectivity") == 2 * rve.bonds.size());
  CHECK(tokens_in(bonds, "types") == rve.bonds.size());
  CHECK_THROWS_AS(dem::write_vtk(dir + "/bad", p, std::vector<int>(3, 0), rve.removed, rve.bonds,
                                 classes, h.topology, h.solution),
                  std::invalid_argument);
}

TEST_CASE("VTK bond forces are those of BondOperator::bond_forces in input order", "[core][vtk]") {
  dem::PackingSpec spec;
  spec.particles = 400;
  spec.seed = 7;
  const dem::Packing p = dem::generate_packing(spec);
  const dem::BondMaterial glass{1e11, 5.7, 1.0};
  std::vector<dem::Bond> bonds =
      dem::build_bonds(p, std::vector<int>(p.x.size(), 0), {glass}, dem::BondingOptions{});
  // Cut the first bond's spheres from the rest: an unloaded dimer, whose force must be zero.
  const dem::Bond dimer = bonds.front();
  auto touches_dimer = [&](const dem::Bond& b) {
    return b.i == dimer.i || b.i == dimer.j || b.j == dimer.i || b.j == dimer.j;
  };
  bonds.erase(std::remove_if(bonds.begin() + 1, bonds.end(), touches_dimer), bonds.end());
  dem::Sample sample;
  sample.packing = p;
  sample.phase.assign(p.x.size(), 0);
  sample.materials = {glass};
  const dem::Homogenization h = dem::homogenize(sample, bonds, dem::StaticSolverOptions{});
  REQUIRE(h.topology.component[dimer.i] < 0);
  const std::string dir = (std::filesystem::temp_directory_path() / "dempc_test_vtk").string();
  std::filesystem::create_directories(dir);
  dem::VtkExportOptions options;
  options.load_case = 3;
  options.strain = 2e-3;
  const std::vector<std::string> files = dem::write_vtk(dir + "/forces", p, sample.phase, {}, bonds,
                                                        {}, h.topology, h.solution, options);
  const std::vector<double> written = values_in(slurp(files[1]), "force");
  REQUIRE(written.size() == 3 * bonds.size());

  const dem::BondOperator op(p.cell, p.x, p.radius, bonds, h.topology);
  std::vector<Eigen::Vector3d> w, theta, f, m;
  for (const Eigen::Vector3d& v : h.solution.w[options.load_case]) w.push_back(options.strain * v);
  for (const Eigen::Vector3d& v : h.solution.theta[options.load_case])
    theta.push_back(options.strain * v);
  op.bond_forces(options.strain * dem::voigt_unit_strain(options.load_case), w, theta, f, m);
  std::vector<Eigen::Vector3d> expected(bonds.size(), Eigen::Vector3d::Zero());
  for (std::size_t b = 0; b < op.bond_count(); ++b) {
    const dem::BondOperator::InputBond input = op.input_bond(b);
    expected[input.index] = input.reversed ? Eigen::Vector3d(-f[b]) : f[b];
  }
  // The file holds 9 significant digits; the dimer's (unloaded) force must be exactly zero.
  for (std::size_t k = 0; k < bonds.size(); ++k)
    for (int a = 0; a < 3; ++a)
      CHECK(std::abs(written[3 * k + a] - expected[k][a]) <= 1e-8 * std::abs(expected[k][a]));
}
