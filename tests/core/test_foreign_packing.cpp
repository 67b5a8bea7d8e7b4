// Foreign packing files (Yade, LAMMPS, PFC, CSV): the bundled examples, round trips bit for bit,
// recognition by content, and malformed files refused naming the line and the column.
// SPDX-License-Identifier: MIT
#include <unistd.h>

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"

namespace {

using Catch::Matchers::Contains;
using dem::PackingFileFormat;

const std::string kPackings = std::string(DEM_SOURCE_DIR) + "/data/packings/";

bool same_data(const dem::Packing& a, const dem::Packing& b) {
  return a.x.size() == b.x.size() && a.radius.size() == b.radius.size() && !a.x.empty() &&
         std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Eigen::Vector3d)) == 0 &&
         std::memcmp(a.radius.data(), b.radius.data(), a.radius.size() * sizeof(double)) == 0 &&
         std::memcmp(a.cell.h().data(), b.cell.h().data(), 9 * sizeof(double)) == 0;
}

const dem::Packing& generated_300() {
  static const dem::Packing p = [] {
    dem::PackingSpec spec;
    spec.particles = 300;
    spec.seed = 7;
    return dem::generate_packing(spec);
  }();
  return p;
}

// A few spheres well apart in a triclinic (sheared, upper-triangular) cell.
dem::Packing triclinic_packing() {
  dem::Packing p;
  Eigen::Matrix3d h;
  h << 1.0e-3, 0.3e-3, 0.1e-3, 0.0, 1.1e-3, -0.2e-3, 0.0, 0.0, 0.9e-3;
  p.cell = dem::Cell(h);
  const double s[4][3] = {{0.1, 0.1, 0.1}, {0.6, 0.2, 0.3}, {0.3, 0.7, 0.55}, {0.8, 0.8, 0.85}};
  for (const auto& f : s) {
    p.x.push_back(h * Eigen::Vector3d(f[0], f[1], f[2]));
    p.radius.push_back(0.9e-4 + 1e-6 * static_cast<double>(p.x.size()));
  }
  return p;
}

dem::PackingReadReport parse(const std::string& text, PackingFileFormat format,
                             const dem::PackingReadOptions& base = {}) {
  dem::PackingReadOptions options = base;
  options.format = format;
  return dem::parse_packing_file(text, "f.txt", options);
}

dem::PackingReadOptions with_cell(double edge) {
  dem::PackingReadOptions o;
  o.cell = Eigen::Matrix3d(Eigen::Vector3d::Constant(edge).asDiagonal());
  return o;
}

}  // namespace

TEST_CASE("The bundled Yade and LAMMPS files hold the same 2k packing", "[core][io][foreign]") {
  const dem::PackingReadReport yade = dem::read_packing_file(kPackings + "yade_2k.txt", {});
  const dem::PackingReadReport lammps = dem::read_packing_file(kPackings + "lammps_2k.data", {});
  CHECK(yade.format == PackingFileFormat::yade);
  CHECK(lammps.format == PackingFileFormat::lammps);
  REQUIRE(yade.packing.x.size() == 2000);
  REQUIRE(lammps.packing.x.size() == 2000);
  // The LAMMPS file carries the generated packing at full precision: its fraction is the
  // generator's 0.62; Yade's SpherePack.save wrote 6 significant digits, so the two agree to
  // about 1e-6 relative, centre by centre.
  CHECK(std::abs(lammps.packing.spec.packing_fraction - 0.62) < 1e-12);
  const double edge = lammps.packing.cell.h()(0, 0);
  CHECK(std::abs(yade.packing.cell.h()(0, 0) - edge) <= 5e-6 * edge);
  double worst = 0.0;
  for (std::size_t p = 0; p < 2000; ++p) {
    worst = std::max(worst, (yade.packing.x[p] - lammps.packing.x[p]).norm() / edge);
    worst = std::max(worst, std::abs(yade.packing.radius[p] / lammps.packing.radius[p] - 1.0));
  }
  CHECK(worst < 5e-6);
  CHECK(worst > 0.0);  // the 6-digit file is not the full-precision one
  CHECK(lammps.overlapping_pairs == 0);
  CHECK(lammps.warning.empty());
}

TEST_CASE("The bundled PFC export is read with its overlaps reported and its domain shifted",
          "[core][io][foreign]") {
  const dem::PackingReadReport pfc = dem::read_packing_file(kPackings + "pfc_500.csv", {});
  CHECK(pfc.format == PackingFileFormat::pfc);
  REQUIRE(pfc.packing.x.size() == 500);
  // The radii were grown 0.4 % over a contact-free packing: touching balls now overlap by up to
  // about 2 x 0.004 of a radius, well below the 0.1 limit; the reader warns.
  CHECK(pfc.overlapping_pairs > 100);
  CHECK(pfc.max_overlap > 0.004);
  CHECK(pfc.max_overlap < 0.02);
  CHECK_THAT(pfc.warning, Contains("pfc_500.csv") && Contains("lines"));
  // The domain was centred on the origin; dempc's cell starts at 0, so every centre moved inside.
  for (const Eigen::Vector3d& x : pfc.packing.x) {
    const Eigen::Vector3d s = pfc.packing.cell.fractional(x);
    CHECK((s.minCoeff() >= 0.0 && s.maxCoeff() <= 1.0));
  }
}

TEST_CASE("The bundled plain CSV in mm takes its cell and scale from the caller",
          "[core][io][foreign]") {
  dem::PackingReadOptions o = with_cell(1.5);
  o.scale = 1e-3;
  const dem::PackingReadReport csv = dem::read_packing_file(kPackings + "plain_500_mm.csv", o);
  CHECK(csv.format == PackingFileFormat::csv);
  REQUIRE(csv.packing.x.size() == 500);
  CHECK(csv.packing.cell.h()(0, 0) == 1.5 * 1e-3);
  CHECK(std::abs(csv.packing.spec.packing_fraction - 0.62) < 1e-12);  // scaling keeps it
  CHECK(csv.packing.spec.mean_radius > 9e-5);
  CHECK(csv.packing.spec.mean_radius < 1.1e-4);  // metres, not millimetres
  CHECK_THROWS_WITH(dem::read_packing_file(kPackings + "plain_500_mm.csv", {}),
                    Contains("states no periodic cell") && Contains("--cell"));
}

TEST_CASE("dempc -> Yade, LAMMPS, PFC, CSV -> dempc is bit-identical", "[core][io][foreign]") {
  const dem::Packing& p = generated_300();
  for (PackingFileFormat f : {PackingFileFormat::yade, PackingFileFormat::lammps,
                              PackingFileFormat::pfc, PackingFileFormat::csv}) {
    CAPTURE(dem::to_string(f));
    const std::string text = dem::foreign_packing_text(p, f);
    CHECK(dem::recognise_packing_format(text, "t") == f);
    const dem::PackingReadReport back = parse(text, PackingFileFormat::automatic);
    CHECK(back.format == f);
    CHECK(same_data(back.packing, p));
    CHECK(back.packing.spec.particles == p.x.size());
    // Through files too, and into the JSON form and back.
    const std::string path =
        (std::filesystem::temp_directory_path() /
         ("dempc_foreign_" + std::to_string(::getpid()) + "_" + dem::to_string(f)))
            .string();
    dem::write_foreign_packing(p, path, f);
    dem::save_packing(dem::read_packing_file(path, {}).packing, path + ".json");
    CHECK(same_data(dem::load_packing(path + ".json"), p));
    std::filesystem::remove(path);
    std::filesystem::remove(path + ".json");
  }
}

TEST_CASE("A triclinic LAMMPS box is read as dempc's edge matrix and written back",
          "[core][io][foreign]") {
  const std::string text =
      "title\n\n4 atoms\n2 atom types\n\n"
      "-1.0 1.0 xlo xhi\n0.0 2.0 ylo yhi\n0.5 1.5 zlo zhi\n0.5 -0.25 0.3 xy xz yz\n\n"
      "Atoms # sphere\n\n"
      "10 1 0.2 2500 -0.5 0.4 0.8 0 0 0\n"
      "20 2 0.2 2500 0.8 1.0 1.0 0 1 0\n"
      "30 1 0.2 2500 0.3 1.6 0.7 0 0 0\n"
      "40 2 0.2 2500 0.0 0.5 1.3 0 0 -1\n\n"
      "Velocities\n\n10 0 0 0 0 0 0\n";
  const dem::PackingReadReport r = parse(text, PackingFileFormat::automatic);
  CHECK(r.format == PackingFileFormat::lammps);
  // LAMMPS: a = (xhi - xlo, 0, 0), b = (xy, yhi - ylo, 0), c = (xz, yz, zhi - zlo) = columns of h.
  Eigen::Matrix3d h;
  h << 2.0, 0.5, -0.25, 0.0, 2.0, 0.3, 0.0, 0.0, 1.0;
  CHECK(r.packing.cell.h() == h);
  CHECK((r.packing.x[0] - Eigen::Vector3d(0.5, 0.4, 0.3)).norm() < 1e-15);  // x - (xlo, ylo, zlo)
  CHECK(r.packing.radius[3] == 0.1);
  const dem::Packing tri = triclinic_packing();
  const std::string written = dem::foreign_packing_text(tri, PackingFileFormat::lammps);
  CHECK_THAT(written, Contains("xy xz yz"));
  CHECK(same_data(parse(written, PackingFileFormat::lammps).packing, tri));
  CHECK(same_data(
      parse(dem::foreign_packing_text(tri, PackingFileFormat::csv), PackingFileFormat::csv).packing,
      tri));
}

TEST_CASE("Writers refuse cells their format cannot hold", "[core][io][foreign][errors]") {
  const dem::Packing tri = triclinic_packing();
  CHECK_THROWS_WITH(dem::foreign_packing_text(tri, PackingFileFormat::yade),
                    Contains("axis-aligned") && Contains("--to lammps"));
  CHECK_THROWS_WITH(dem::foreign_packing_text(tri, PackingFileFormat::pfc),
                    Contains("axis-aligned"));
  dem::Packing rotated = tri;
  Eigen::Matrix3d h = tri.cell.h();
  h(1, 0) = 1e-4;  // the first edge leaves the x axis
  rotated.cell = dem::Cell(h);
  CHECK_THROWS_AS(dem::foreign_packing_text(rotated, PackingFileFormat::lammps), dem::InputError);
  CHECK_THROWS_WITH(dem::foreign_packing_text(rotated, PackingFileFormat::lammps),
                    Contains("upper triangular"));
}

TEST_CASE("Centres outside the primary cell are wrapped on writing", "[core][io][foreign]") {
  dem::Packing p = generated_300();
  const Eigen::Vector3d inside = p.x[5];
  p.x[5] += p.cell.h().col(1);  // the same sphere, one image over
  const dem::Packing back =
      parse(dem::foreign_packing_text(p, PackingFileFormat::yade), PackingFileFormat::yade).packing;
  CHECK((back.x[5] - inside).norm() < 1e-15);
  CHECK(back.x[6] == p.x[6]);
}

TEST_CASE("A scale converts every length of a foreign file", "[core][io][foreign]") {
  const std::string metres = dem::foreign_packing_text(generated_300(), PackingFileFormat::pfc);
  dem::PackingReadOptions mm;
  mm.scale = 1e-3;
  const dem::Packing a = parse(metres, PackingFileFormat::pfc).packing;
  const dem::Packing b = parse(metres, PackingFileFormat::pfc, mm).packing;
  CHECK(b.cell.h()(2, 2) == a.cell.h()(2, 2) * 1e-3);
  CHECK(b.x[17] == a.x[17] * 1e-3);
  CHECK(b.radius[17] == a.radius[17] * 1e-3);
  CHECK(std::abs(b.spec.packing_fraction / a.spec.packing_fraction - 1.0) < 1e-12);
}

TEST_CASE("Malformed foreign packing files are refused naming the line and the column",
          "[core][io][foreign][errors]") {
  struct Case {
    const char* name;
    PackingFileFormat format;
    std::string text;
    std::vector<std::string> parts;  // all in the message
    double cell = 0.0;               // > 0: --cell of that edge
  };
  const std::string yade_head = "##PERIODIC:: 1 1 1\n";
  const std::string lammps_head =
      "t\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n";
  const std::string pfc_head = "# domain extent -1 1 -1 1 -1 1\nid,x,y,z,radius\n";
  const std::vector<Case> cases = {
      {"yade nan",
       PackingFileFormat::yade,
       yade_head + "0.5 nan 0.5 0.1\n",
       {"line 2", "column 2 (y)", "finite"}},
      {"yade negative radius",
       PackingFileFormat::yade,
       yade_head + "0.5 0.5 0.5 -0.1\n",
       {"line 2", "column 4 (r)", "> 0"}},
      {"yade zero radius",
       PackingFileFormat::yade,
       yade_head + "0.2 0.2 0.2 0.1\n0.5 0.5 0.5 0\n",
       {"line 3", "column 4 (r)"}},
      {"yade missing column",
       PackingFileFormat::yade,
       yade_head + "0.5 0.5 0.5\n",
       {"line 2", "column 4 (r) is missing"}},
      {"yade extra columns",
       PackingFileFormat::yade,
       yade_head + "0.5 0.5 0.5 0.1 -1 7\n",
       {"line 2", "column 6 is extra"}},
      {"yade clump member",
       PackingFileFormat::yade,
       yade_head + "0.5 0.5 0.5 0.1 3\n",
       {"line 2", "column 5 (clumpId)", "clump 3"}},
      {"yade outside the cell",
       PackingFileFormat::yade,
       yade_head + "1.5 0.5 0.5 0.1\n",
       {"line 2", "column 1 (x)", "outside the periodic cell"}},
      {"yade malformed cell line",
       PackingFileFormat::yade,
       "##PERIODIC:: 1 1\n0.5 0.5 0.5 0.1\n",
       {"line 1", "##PERIODIC::", "3 edge lengths"}},
      {"yade negative cell edge",
       PackingFileFormat::yade,
       "##PERIODIC:: 1 -1 1\n0 0 0 0.1\n",
       {"line 1", "column 3 (b)"}},
      {"yade decimal comma",
       PackingFileFormat::yade,
       yade_head + "0.5 0.5 0,5 0.1\n",
       {"line 2", "column 3 (z)", "\"0,5\""}},
      {"yade overflow",
       PackingFileFormat::yade,
       yade_head + "0.5 1e400 0.5 0.1\n",
       {"line 2", "column 2 (y)"}},
      {"lammps fewer rows than atoms",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 1 0.5 0.5 0.5\n",
       {"line 12", "1 rows", "(line 3) states 2 atoms"}},
      {"lammps more rows than atoms",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 1 0.2 0.2 0.2\n2 1 0.2 1 0.5 0.5 0.5\n3 1 0.2 1 0.8 0.8 0.8\n",
       {"line 14", "more rows than the 2 atoms"}},
      {"lammps missing column",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 1 0.5 0.5\n",
       {"line 12", "column 7 (z) is missing"}},
      {"lammps extra column",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 1 0.5 0.5 0.5 0 0 0 9\n",
       {"line 12", "column 11 is extra"}},
      {"lammps zero diameter",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0 1 0.5 0.5 0.5\n",
       {"line 12", "column 3 (diameter)"}},
      {"lammps negative density",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 -5 0.5 0.5 0.5\n",
       {"line 12", "column 4 (density)"}},
      {"lammps infinite z",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 1 0.5 0.5 inf\n",
       {"line 12", "column 7 (z)", "finite"}},
      {"lammps duplicate id",
       PackingFileFormat::lammps,
       lammps_head + "4 1 0.2 1 0.2 0.2 0.2\n4 1 0.2 1 0.7 0.7 0.7\n",
       {"line 13", "column 1 (id)", "already used on line 12"}},
      {"lammps type beyond atom types",
       PackingFileFormat::lammps,
       lammps_head + "1 2 0.2 1 0.2 0.2 0.2\n2 1 0.2 1 0.7 0.7 0.7\n",
       {"line 12", "column 2 (type)", "[1, 1]"}},
      {"lammps other atom style",
       PackingFileFormat::lammps,
       "t\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # full\n\n1 1 1 0 .5 .5 .5\n",
       {"line 8", "# full", "atom_style sphere"}},
      {"lammps inverted box",
       PackingFileFormat::lammps,
       "t\n1 atoms\n1 0 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\nAtoms\n1 1 0.2 1 0.5 0.5 0.5\n",
       {"line 3", "column 2 (xhi)", "greater than xlo"}},
      {"lammps atom outside the box",
       PackingFileFormat::lammps,
       lammps_head + "1 1 0.2 1 0.2 0.2 0.2\n2 1 0.2 1 -0.1 0.7 0.7\n",
       {"line 13", "column 5 (x)", "outside the periodic cell"}},
      {"lammps no z box line",
       PackingFileFormat::lammps,
       "t\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\nAtoms\n1 1 0.2 1 0.5 0.5 0.5\n",
       {"line 5", "zlo zhi"}},
      {"lammps unknown header",
       PackingFileFormat::lammps,
       "t\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n3 widgets\nAtoms\n1 1 .2 1 .5 .5 .5\n",
       {"line 6", "header line"}},
      {"lammps outside the tilted cell",
       PackingFileFormat::lammps,
       "t\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n0.5 0 0 xy xz yz\nAtoms\n"
       "1 1 0.2 1 0.05 0.9 0.5\n",
       {"line 8", "fractional coordinate along edge 0"}},
      {"pfc wrong column header",
       PackingFileFormat::pfc,
       "id,x,y,z,diameter\n1,0.5,0.5,0.5,0.1\n",
       {"line 1", "column 5 (radius)", "diameter"}},
      {"pfc missing radius",
       PackingFileFormat::pfc,
       pfc_head + "1,0.5,0.5,0.5\n",
       {"line 3", "column 5 (radius) is missing"}},
      {"pfc fractional id",
       PackingFileFormat::pfc,
       pfc_head + "1.5,0.5,0.5,0.5,0.1\n",
       {"line 3", "column 1 (id)", "whole number"}},
      {"pfc short domain line",
       PackingFileFormat::pfc,
       "# domain extent -1 1 -1 1 -1\n1,0,0,0,0.1\n",
       {"line 1", "6 numbers, got 5"}},
      {"pfc ball outside the domain",
       PackingFileFormat::pfc,
       pfc_head + "1,0.5,0.5,0.5,0.1\n2,-0.5,-1.2,0.5,0.1\n",
       {"line 4", "column 3 (y)", "not in [-1, 1]"}},
      {"csv empty field",
       PackingFileFormat::csv,
       "x,y,z,r\n0.5,0.5,,0.1\n",
       {"line 2", "column 3 (z)", "got \"\""},
       1.0},
      {"csv radius not a number",
       PackingFileFormat::csv,
       "0.5,0.5,0.5,abc\n",
       {"line 1", "column 4 (r)", "\"abc\""},
       1.0},
      {"csv short cell line",
       PackingFileFormat::csv,
       "# cell: 1 0 0 0 1 0 0 0\n0.5,0.5,0.5,0.1\n",
       {"line 1", "9 numbers, got 8"}},
      {"csv cell given twice",
       PackingFileFormat::csv,
       "# cell: 1 0 0 0 1 0 0 0 1\n0.5,0.5,0.5,0.1\n",
       {"line 1", "do not give one"},
       1.0},
      {"csv overlap beyond the limit",
       PackingFileFormat::csv,
       "0.2,0.2,0.2,0.1\n0.5,0.5,0.5,0.1\n0.65,0.5,0.5,0.1\n",
       {"lines 2 and 3", "overlap by 0.4", "at most 0.1"},
       1.0},
      {"csv sphere larger than the cell",
       PackingFileFormat::csv,
       "0.5,0.5,0.5,0.1\n0,0,0,2\n",
       {"line 2", "column 4 (r)", "larger than the cell"},
       1.0},
      {"csv no spheres", PackingFileFormat::csv, "x,y,z,r\n", {"holds no spheres"}, 1.0},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const dem::PackingReadOptions options =
        c.cell > 0.0 ? with_cell(c.cell) : dem::PackingReadOptions{};
    CHECK_THROWS_AS(parse(c.text, c.format, options), dem::InputError);
    try {
      parse(c.text, c.format, options);
    } catch (const dem::InputError& e) {
      CAPTURE(e.what());
      CHECK_THAT(e.what(), Contains("f.txt"));
      for (const std::string& part : c.parts) CHECK_THAT(e.what(), Contains(part));
    }
  }
  CHECK(cases.size() >= 30);
}

TEST_CASE("Formats are recognised from the content, or refused", "[core][io][foreign]") {
  using F = PackingFileFormat;
  CHECK(dem::recognise_packing_format("  {\"format\": 1}", "t") == F::json);
  CHECK(dem::recognise_packing_format("0.1 0.2 0.3 0.01\n", "t") == F::yade);  // plain XYZ
  CHECK(dem::recognise_packing_format("##USER-DATA:: x\n0 0 0 1\n", "t") == F::yade);
  CHECK(dem::recognise_packing_format("LAMMPS\n\n5 atoms\n", "t") == F::lammps);
  CHECK(dem::recognise_packing_format("1, 0.1, 0.2, 0.3, 0.01\n", "t") == F::pfc);
  CHECK(dem::recognise_packing_format("ID,X,Y,Z,RADIUS\n", "t") == F::pfc);
  CHECK(dem::recognise_packing_format("# made by hand\n0.1,0.2,0.3,0.01\n", "t") == F::csv);
  CHECK_THROWS_WITH(dem::recognise_packing_format("hello world\n", "t"),
                    Contains("cannot be told") && Contains("--from"));
  CHECK_THROWS_WITH(dem::packing_file_format("xyz", "--from"),
                    Contains("--from") && Contains("lammps") && Contains("\"xyz\""));
  // A dempc JSON file named as another format is refused as that format, not misread.
  const std::string json_text = "{\"format\": \"dempc-packing\"}";
  CHECK_THROWS_AS(parse(json_text, F::binary), dem::InputError);
  CHECK_THROWS_WITH(parse(json_text, F::yade, with_cell(1.0)), Contains("line 1"));
}

TEST_CASE("load_packing takes foreign files that state their cell", "[core][io][foreign]") {
  // Every command reads packings through load_packing (calibrate --packing, bench, Python).
  const dem::Packing lammps = dem::load_packing(kPackings + "lammps_2k.data");
  CHECK(same_data(lammps, dem::read_packing_file(kPackings + "lammps_2k.data", {}).packing));
  CHECK(lammps.x.size() == 2000);
  CHECK(dem::load_packing(kPackings + "pfc_500.csv").x.size() == 500);
  // A file without its cell is refused saying what is missing, not as broken JSON.
  CHECK_THROWS_WITH(dem::load_packing(kPackings + "plain_500_mm.csv"),
                    Contains("states no periodic cell"));
  CHECK_THROWS_WITH(dem::parse_packing("][", "t"), Contains("not valid JSON"));
}
